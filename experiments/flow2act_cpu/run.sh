#!/usr/bin/env bash
# The CPU-scale Flow2Act experiment (experiments/flow2act_cpu/README.md): demos -> three trainings ->
# sweeps -> tables and plots. Run from the repository root after scripts/setup.sh. Each stage skips
# what exists (sweeps resume from their records), so an interrupted run continues.
#   experiments/flow2act_cpu/run.sh [WORK_DIR]     (demos and checkpoints go to WORK_DIR, default out/flow2act_cpu)
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=build/cli/mjbench
here=experiments/flow2act_cpu
work=${1:-out/flow2act_cpu}
protocol=$here/few_shot_3.json
tasks=(open_drawer turn_tap slide_block_to_color_target)
steps=2400
source experiments/experiment.sh
demos

# The three trainings run side by side (one torch thread each); same steps, batch and seed.
configs=$here/configs  # the CPU configs as they were before the target pointer (README)
train flow2act $configs/flow2act_cpu.json & train flowmatch $configs/flow2act_cpu_wo_meanflow.json &
train wo_drs $configs/flow2act_cpu_wo_drs.json &
wait
# Training seeds 1 and 2 of Flow2Act and flow matching (four side by side); seed 0 is the run above.
for s in 1 2; do
  train "flow2act_seed$s" $configs/flow2act_cpu.json "$s" &
  train "flowmatch_seed$s" $configs/flow2act_cpu_wo_meanflow.json "$s" &
done
wait
ln -sfn flow2act "$work/runs/flow2act_seed0" && ln -sfn flowmatch "$work/runs/flowmatch_seed0"
# A diagnostic beyond the equal-budget comparison: Flow2Act with twice the steps, trained alone.
steps=4800 train flow2act_4800 $configs/flow2act_cpu.json
# A second Table V ablation, added later: w/o SSD (attention fusion), seeds 0-2.
train wo_ssd $configs/flow2act_cpu_wo_ssd.json
train wo_ssd_seed1 $configs/flow2act_cpu_wo_ssd.json 1 & train wo_ssd_seed2 $configs/flow2act_cpu_wo_ssd.json 2 &
wait
ln -sfn wo_ssd "$work/runs/wo_ssd_seed0"
keep_runs flow2act flowmatch wo_drs flow2act_4800 flow2act_seed1 flowmatch_seed1 flow2act_seed2 flowmatch_seed2 \
  wo_ssd wo_ssd_seed1 wo_ssd_seed2

# Three training seeds: seed index k evaluates runs/*_seed{k} (the scenes are the same for every k).
sweep oracle --policy oracle --seeds 3
sweep random --policy random --seeds 3
for k in 1 2 4; do  # MeanFlow can also take K steps of its average velocity
  sweep "flow2act_nfe$k" --policy flow2act --method Flow2Act \
    --checkpoint "$work/runs/flow2act_seed{seed}/checkpoint.pt" --nfe "$k" --seeds 3
done
for k in 1 2 4 8 16; do
  sweep "flowmatch_nfe$k" --policy flowmatch --method "Flow matching" \
    --checkpoint "$work/runs/flowmatch_seed{seed}/checkpoint.pt" --nfe "$k" --seeds 3
done
sweep flow2act_wo_ssd --policy flow2act --method "Flow2Act w/o SSD" \
  --checkpoint "$work/runs/wo_ssd_seed{seed}/checkpoint.pt" --nfe 1 --seeds 3
# One seed: the w/o DRS ablation and the 4800-step diagnostic.
sweep flow2act_4800 --policy flow2act --method "Flow2Act (4800 steps)" --checkpoint "$work/runs/flow2act_4800/checkpoint.pt" --nfe 1
sweep flow2act_wo_drs --policy flow2act --method "Flow2Act w/o DRS" --checkpoint "$work/runs/wo_drs/checkpoint.pt" --nfe 1

"$mjbench" tables "$here"/records/* --out "$here/tables.md" --plots "$here/plots"
"$mjbench" tables "$here"/records/* --layout ablation --out "$here/ablation.md"
