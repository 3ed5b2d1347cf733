// The one source of mjbench_pch_test, which owns the tests' precompiled headers
// (cmake/precompiled_headers.cmake): an executable, so that it is compiled as the tests are.
int main() { return 0; }
