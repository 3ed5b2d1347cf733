#!/usr/bin/env bash
# Sets mjbench up (packages + build; warnings are errors unless MJBENCH_WERROR=OFF) and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure -j 2
