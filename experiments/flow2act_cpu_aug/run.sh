#!/usr/bin/env bash
# The CPU-scale Flow2Act experiment with stronger rigid-motion augmentation
# (experiments/flow2act_cpu_aug/README.md): the same demos, protocol, budget and seed as
# experiments/flow2act_cpu, the configs in ./configs. Run from the repository root after
# scripts/setup.sh; every stage skips what exists, and sweeps resume from their records.
#   experiments/flow2act_cpu_aug/run.sh [WORK_DIR]   (demos and checkpoints, default out/flow2act_cpu_aug)
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=build/cli/mjbench
here=experiments/flow2act_cpu_aug
work=${1:-out/flow2act_cpu_aug}
protocol=experiments/flow2act_cpu/few_shot_3.json
tasks=(open_drawer turn_tap slide_block_to_color_target)
source experiments/experiment.sh
demos
steps=2400  # batch 16, seed 0, as experiments/flow2act_cpu
configs=$here/configs
train flow2act $configs/flow2act_cpu_aug.json & train flowmatch $configs/flow2act_cpu_aug_wo_meanflow.json &
train flow2act_strong $configs/flow2act_cpu_aug_strong.json &
wait
keep_runs flow2act flowmatch flow2act_strong

sweep oracle --policy oracle
sweep random --policy random
for k in 1 2; do
  sweep "flow2act_nfe$k" --policy flow2act --method Flow2Act --checkpoint "$work/runs/flow2act/checkpoint.pt" --nfe "$k"
done
for k in 1 2 4 8 16; do
  sweep "flowmatch_nfe$k" --policy flowmatch --method "Flow matching" \
    --checkpoint "$work/runs/flowmatch/checkpoint.pt" --nfe "$k"
done
sweep flow2act_strong --policy flow2act --method "Flow2Act (0.15 m / 45 deg augmentation)" \
  --checkpoint "$work/runs/flow2act_strong/checkpoint.pt" --nfe 1

"$mjbench" tables "$here"/records/* --out "$here/tables.md" --plots "$here/plots"
"$mjbench" tables "$here"/records/* --layout ablation --out "$here/ablation.md"
