#!/usr/bin/env bash
# Fails when a C++ file of the repository differs from what .clang-format makes of it.
# Fix with: clang-format -i $(git ls-files '*.cc' '*.h')
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format > /dev/null; then
  echo "check_format: clang-format is not installed (apt-get install clang-format); skipped"
  exit 0
fi
# shellcheck disable=SC2046
clang-format --dry-run --Werror $(git ls-files '*.cc' '*.h')
echo "check_format: every C++ file is formatted"
