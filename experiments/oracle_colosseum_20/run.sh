#!/usr/bin/env bash
# The expert (oracle policy) on colosseum_20 under every COLOSSEUM setting of the protocol (no
# perturbation, All, each factor on its own, RLBench's variations), tabled in Table IV's layout:
# its drop under a factor says how often that perturbation makes a task infeasible
# (experiments/oracle_colosseum_20/README.md). Run from the repository root after scripts/setup.sh.
# EPISODES test episodes per task and setting (default 25, the protocol's; about 53 min on the
# busy 2-core VM, the README says more), one seed index, two workers. The sweep resumes from its
# records; delete records/ to time a full run. MJBENCH names another binary (default build/cli/mjbench).
#   experiments/oracle_colosseum_20/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=${MJBENCH:-build/cli/mjbench}
here=experiments/oracle_colosseum_20
start=$(date +%s)
"$mjbench" sweep --protocol colosseum_20 --policy oracle --seeds 1 --episodes "${EPISODES:-25}" \
  --workers 2 --out "$here/records" "$@"
echo "sweep wall time: $(($(date +%s) - start)) s"
"$mjbench" tables "$here/records" --layout colosseum --out "$here/tables.md"
"$mjbench" tables "$here/records" --out "$here/tables_per_task.md"
