#!/usr/bin/env bash
# The expert (oracle policy) on every test episode of the high_precision_7 protocol (the paper's
# Table II): 25 episodes per task, one seed, two workers; records, the per-task table and the wall time
# (experiments/oracle_high_precision_7/README.md). Run from the repository root after scripts/setup.sh.
# The sweep resumes from its records, so delete records/ to time a full run. MJBENCH names
# another binary (default build/cli/mjbench).
#   experiments/oracle_high_precision_7/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=${MJBENCH:-build/cli/mjbench}
here=experiments/oracle_high_precision_7
start=$(date +%s)
"$mjbench" sweep --protocol high_precision_7 --policy oracle --seeds 1 --episodes 25 --workers 2 \
  --out "$here/records"
echo "sweep wall time: $(($(date +%s) - start)) s"
"$mjbench" tables "$here/records" --out "$here/tables.md"
