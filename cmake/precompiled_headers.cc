// The one source of mjbench_pch_library, which owns the libraries' precompiled headers
// (cmake/precompiled_headers.cmake): it compiles them and holds nothing else.
