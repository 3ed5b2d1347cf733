#!/usr/bin/env bash
# Builds the harness with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/ (clang-14)
# and runs its tests, then every fuzz target for MJBENCH_FUZZ_SECONDS (30) seconds (scripts/fuzz.sh;
# 0 skips them). It is the configuration without libtorch (-DMJBENCH_WITH_TORCH=OFF): libtorch is
# not built with ASan and its allocator trips it, and Flow2Act's tests are the long training ones.
# So this is also the test run of the harness without Torch. The fuzz targets (fuzz/, libFuzzer)
# are built in the same build (-DMJBENCH_FUZZ=ON); the rest of the build does not change for them.
# The Python module is left out (-DMJBENCH_WITH_PYTHON=OFF): an ASan-built extension loads only in
# an interpreter started with the ASan runtime preloaded; its tests run in build/.
# Any sanitizer report fails the run.
# Usage: scripts/sanitize.sh [ctest arguments...]   scripts/sanitize.sh --configure-only
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --no-build
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# -O1 with line tables only: reports keep file:line, and the build takes far less than -O2 -g
# (16 minutes on 2 cores at RelWithDebInfo's defaults).
cmake -S . -B build-asan -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DMJBENCH_WITH_TORCH=OFF -DMJBENCH_WITH_PYTHON=OFF -DMJBENCH_FUZZ=ON \
  -DMJBENCH_WERROR="${MJBENCH_WERROR:-ON}" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > build-asan.log 2>&1 || { cat build-asan.log; exit 1; }
[ "${1:-}" = "--configure-only" ] && exit 0
cmake --build build-asan -j "$(nproc)" >> build-asan.log 2>&1 || { tail -50 build-asan.log; exit 1; }
# MuJoCo and OSMesa are not instrumented; leaks in their one-time GL set-up are theirs, not ours.
# (The fuzz targets render nothing: scripts/fuzz.sh turns leak detection back on for them.)
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=0:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir build-asan --output-on-failure -j "$(nproc)" "$@"
seconds="${MJBENCH_FUZZ_SECONDS:-30}"
if [ "$seconds" != 0 ]; then
  scripts/fuzz.sh "$seconds"
fi
