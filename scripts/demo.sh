#!/usr/bin/env bash
# Sets mjbench up and runs the main job: the oracle (the task experts through the planner) on
# GNFactor's few-shot suite, 2 test episodes per task and seed index on 2 worker processes, then
# prints the result table. Re-running resumes from the records in out/sweep (nothing is redone).
# Until all ten few_shot_10 tasks are registered it renders the example scene instead.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mjbench=build/cli/mjbench

# The tasks of benchmark/protocols/few_shot_10.json.
few_shot=(close_jar open_drawer sweep_to_dustpan_of_size meat_off_grill turn_tap
          slide_block_to_color_target put_item_in_drawer reach_and_drag push_buttons stack_blocks)
registered=$("$mjbench" tasks | awk 'NR > 1 {print $1}')
missing=()
for t in "${few_shot[@]}"; do
  grep -qx "$t" <<<"$registered" || missing+=("$t")
done

if ((${#missing[@]} == 0)); then
  "$mjbench" sweep --protocol few_shot_10 --policy oracle --episodes 2 --workers 2 --out out/sweep
  "$mjbench" tables out/sweep
else
  echo "demo: few_shot_10 tasks not registered yet (${missing[*]}): rendering the example scene instead"
  "$mjbench" render --out out/render --seed 0
fi
