#!/usr/bin/env bash
# The behaviour-cloning example end to end (examples/behaviour_cloning/README.md): expert demos of
# reach_target -> train.py -> mjbench sweep with the trained policy and with the oracle -> table.
# Run from anywhere after scripts/setup.sh; each stage whose output exists is skipped, so delete
# OUT (default out/behaviour_cloning) to start again. DEMOS, STEPS and WORKERS change the scale;
# MJBENCH names another binary.
#   examples/behaviour_cloning/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=${MJBENCH:-build/cli/mjbench}
python=/usr/bin/python3  # Debian's, with python3-torch and python3-h5py (a pyenv python3 lacks them)
here=examples/behaviour_cloning
out=${OUT:-out/behaviour_cloning}
demos=${DEMOS:-100}
steps=${STEPS:-3000}
workers=${WORKERS:-2}
export PYTHONDONTWRITEBYTECODE=1  # the sweep's interpreters import bc_model.py from here

# The demos as the protocol renders its episodes: the front camera at 128x128.
[ -d "$out/demos/reach_target" ] ||
  "$mjbench" demos --task reach_target --episodes "$demos" --cameras front --size 128 --out "$out/demos"
[ -f "$out/model.pt" ] ||
  "$python" "$here/train.py" --demos "$out/demos" --out "$out/model.pt" --steps "$steps" | tee "$out/train.log"
MJBENCH_BC_CHECKPOINT=$out/model.pt "$mjbench" sweep --protocol "$here/reach_target_bc.json" \
  --policy "python:$here/policy.py:BehaviourCloningPolicy" --method "behaviour cloning ($demos demos)" \
  --workers "$workers" --out "$out/records/behaviour_cloning"
"$mjbench" sweep --protocol "$here/reach_target_bc.json" --policy oracle --workers "$workers" \
  --out "$out/records/oracle"
"$mjbench" tables "$out/records/behaviour_cloning" "$out/records/oracle" --out "$out/tables.md"
cat "$out/tables.md"
