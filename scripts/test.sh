#!/usr/bin/env bash
# Sets mjbench up (packages + build; warnings are errors unless MJBENCH_WERROR=OFF) and runs the
# test suite; then builds the harness without libtorch under AddressSanitizer + UBSan with clang
# and runs its tests and every fuzz target for 30 s there (scripts/sanitize.sh, scripts/fuzz.sh),
# and checks the C++ layout (scripts/check_format.sh). MJBENCH_SANITIZE=0 skips the second build.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/check_format.sh
ctest --test-dir build --output-on-failure -j 2
if [ "${MJBENCH_SANITIZE:-1}" != 0 ]; then
  scripts/sanitize.sh
fi
