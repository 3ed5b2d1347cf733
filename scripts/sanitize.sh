#!/usr/bin/env bash
# Builds the harness with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/ and runs
# its tests. It is the configuration without libtorch (-DMJBENCH_WITH_TORCH=OFF): libtorch is not
# built with ASan and its allocator trips it, and Flow2Act's tests are the long training ones. So
# this is also the test run of the harness without Torch. Any sanitizer report fails the run.
# Usage: scripts/sanitize.sh [ctest arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --no-build
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# -O1 with line tables only: reports keep file:line, and the build takes far less than -O2 -g
# (16 minutes on 2 cores at RelWithDebInfo's defaults).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DMJBENCH_WITH_TORCH=OFF \
  -DMJBENCH_WERROR="${MJBENCH_WERROR:-ON}" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > build-asan.log 2>&1 || { cat build-asan.log; exit 1; }
cmake --build build-asan -j "$(nproc)" >> build-asan.log 2>&1 || { tail -50 build-asan.log; exit 1; }
# MuJoCo and OSMesa are not instrumented; leaks in their one-time GL set-up are theirs, not ours.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=0:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir build-asan --output-on-failure -j "$(nproc)" "$@"
