#!/usr/bin/env bash
# Screening what keeps CPU-scale Flow2Act from generalising (experiments/flow2act_cpu_levers/README.md):
# each lever trained on its own at flow2act_cpu's budget, judged offline by the first-action error on
# the test scenes against the blind guess (flow2act_action_error). Run from the repository root after
# scripts/setup.sh; every stage skips what exists, so an interrupted run continues.
#   experiments/flow2act_cpu_levers/run.sh [WORK_DIR]     (demos and checkpoints, default out/flow2act_cpu_levers)
# Environment: LEVERS="baseline b_table_128 ..." trains and measures only those (default: all);
# MJBENCH and ACTION_ERROR name other binaries (say, copies, so a rebuild cannot swap one mid-training).
set -euo pipefail
cd "$(dirname "$0")/../.."
mjbench=${MJBENCH:-build/cli/mjbench}
errors=${ACTION_ERROR:-build/tools/flow2act_action_error}
here=experiments/flow2act_cpu_levers
work=${1:-out/flow2act_cpu_levers}
tasks=(open_drawer turn_tap slide_block_to_color_target)
steps=2400
source experiments/experiment.sh

demos            # 20 training demos per task (the few-shot count)
demos test 25    # the sweeps' 25 test scenes per task (split test, base seed 0), as expert demos
work=$work/hundred demos train 100  # lever a: multi_task_18's count

# Lever name -> config; every config is the CPU config the levers started from
# (experiments/flow2act_cpu/configs/flow2act_cpu.json, the paper's model) with one change (configs/).
base=experiments/flow2act_cpu/configs/flow2act_cpu.json
declare -A config=(
  [baseline]=$base
  [a_100_demos]=$base
  [b_table_128]=$here/configs/lever_b_table_128.json
  [c_relative]=$here/configs/lever_c_relative.json
  [d_no_images]=$here/configs/lever_d_no_images.json
  [e_pointer]=$here/configs/lever_e_pointer.json
  [f_pointer_residual]=$here/configs/lever_f_pointer_residual.json
  [g_pointer_query]=$here/configs/lever_g_pointer_query.json
  [f_pointer_residual_flowmatch]=$here/configs/lever_f_pointer_residual_flowmatch.json
)
levers=${LEVERS:-baseline b_table_128 c_relative d_no_images a_100_demos e_pointer f_pointer_residual g_pointer_query
  f_pointer_residual_flowmatch}

# Two trainings side by side (one torch thread each), then the next two.
running=0
for lever in $levers; do
  if [ "$lever" = a_100_demos ]; then
    train_demos=$work/hundred/demos train "$lever" "${config[$lever]}" &
  else
    train "$lever" "${config[$lever]}" &
  fi
  running=$((running + 1))
  if [ $running -eq 2 ]; then wait; running=0; fi
done
wait

mkdir -p "$here/action_errors"
for lever in $levers; do
  keep_runs "$lever"
  for split in train test; do
    demos_dir=$work/demos
    [ "$lever" = a_100_demos ] && [ "$split" = train ] && demos_dir=$work/hundred/demos
    "$errors" "$work/runs/$lever/checkpoint.pt" "$demos_dir" "$split" 1 "${tasks[@]}" \
      > "$here/action_errors/${lever}_nfe1_$split.txt"
  done
done

# The pointer levers' episodes: few_shot_3's 25 test scenes per task (one training seed), at 1, 2, 4 and
# 16 NFE, then their table beside flow2act_cpu's random and oracle records.
protocol=experiments/flow2act_cpu/few_shot_3.json
for lever in $levers; do
  case $lever in
    f_pointer_residual | g_pointer_query) policy=flow2act method="Flow2Act + pointer (${lever%%_*})" ;;
    f_pointer_residual_flowmatch) policy=flowmatch method="Flow matching + pointer (f)" ;;
    *) continue ;;
  esac
  for k in 1 2 4 16; do
    sweep "${lever}_nfe$k" --policy "$policy" --method "$method" --checkpoint "$work/runs/$lever/checkpoint.pt" --nfe "$k"
  done
done
if [ -d "$here/records" ]; then
  "$mjbench" tables "$here"/records/* experiments/flow2act_cpu/records/{random,oracle} --out "$here/tables.md"
fi
