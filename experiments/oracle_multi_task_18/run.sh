#!/usr/bin/env bash
# The expert (oracle policy) on every test episode of PerAct's multi_task_18 protocol: 25 episodes
# per task, one seed, two workers; records, the per-task table and the wall time
# (experiments/oracle_multi_task_18/README.md). Run from the repository root after scripts/setup.sh.
# Tasks of the protocol that are not registered yet are listed as skipped. The sweep resumes from
# its records, so delete records/ to time a full run.
#   experiments/oracle_multi_task_18/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=build/cli/mjbench
here=experiments/oracle_multi_task_18
start=$(date +%s)
"$mjbench" sweep --protocol multi_task_18 --policy oracle --seeds 1 --episodes 25 --workers 2 --registered-only \
  --out "$here/records"
echo "sweep wall time: $(($(date +%s) - start)) s"
"$mjbench" tables "$here/records" --out "$here/tables.md"
