#!/usr/bin/env bash
# Why one-step Flow2Act fails slide_block_to_color_target (experiments/flow2act_cpu_diagnosis/README.md):
# offline action errors of the flow2act_cpu checkpoints on their training demos and on the test
# scenes' expert demos, and the plain squared-error MeanFlow loss (three seeds, swept). Run from the
# repository root after scripts/setup.sh and experiments/flow2act_cpu/run.sh; every stage skips what
# exists, and the sweep resumes from its records.
#   experiments/flow2act_cpu_diagnosis/run.sh [CPU_WORK_DIR] [WORK_DIR]
#     CPU_WORK_DIR: experiments/flow2act_cpu's demos and checkpoints (default out/flow2act_cpu)
#     WORK_DIR: this experiment's test demos and checkpoints (default out/flow2act_cpu_diagnosis)
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=build/cli/mjbench
errors=build/tools/flow2act_action_error
here=experiments/flow2act_cpu_diagnosis
cpu_work=${1:-out/flow2act_cpu}
work=${2:-out/flow2act_cpu_diagnosis}
protocol=experiments/flow2act_cpu/few_shot_3.json
tasks=(open_drawer turn_tap slide_block_to_color_target)
source experiments/experiment.sh

# The test episodes' scenes as expert demos: split test, base seed 0, all variations, as the sweeps.
demos test 25

# Plain squared error (the paper's Algorithm 1) instead of the adaptive weight: flow2act_cpu's
# training demos, budget and seeds, the three side by side.
train_demos=$cpu_work/demos
steps=2400
for s in 0 1 2; do train "mse_seed$s" $here/configs/flow2act_cpu_mse.json "$s" & done
wait
keep_runs mse_seed0 mse_seed1 mse_seed2
sweep flow2act_mse_nfe1 --policy flow2act --method "Flow2Act (MSE)" \
  --checkpoint "$work/runs/mse_seed{seed}/checkpoint.pt" --nfe 1 --seeds 3
"$mjbench" tables "$here"/records/* --out "$here/tables.md"

# Offline action errors: each checkpoint on the 60 training demos and on the 75 test scenes.
mkdir -p "$here/action_errors"
action_errors() {  # NAME CHECKPOINT NFE
  for split in train test; do
    local demos=$cpu_work/demos
    [ "$split" = test ] && demos=$work/demos
    "$errors" "$2" "$demos" "$split" "$3" "${tasks[@]}" > "$here/action_errors/$1_$split.txt"
  done
}
for s in 0 1 2; do
  action_errors "flow2act_seed${s}_nfe1" "$cpu_work/runs/flow2act_seed$s/checkpoint.pt" 1
  action_errors "mse_seed${s}_nfe1" "$work/runs/mse_seed$s/checkpoint.pt" 1
done
action_errors flow2act_4800_nfe1 "$cpu_work/runs/flow2act_4800/checkpoint.pt" 1
for k in 1 4 16; do action_errors "flowmatch_seed0_nfe$k" "$cpu_work/runs/flowmatch_seed0/checkpoint.pt" "$k"; done
action_errors flow2act_wo_ssd_nfe1 "$cpu_work/runs/wo_ssd/checkpoint.pt" 1
