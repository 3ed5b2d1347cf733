#!/usr/bin/env bash
# Sets mjbench up (packages + build, warnings as errors) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
MJBENCH_WERROR=ON scripts/setup.sh
ctest --test-dir build --output-on-failure -j 2
