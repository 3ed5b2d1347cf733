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
  [h_pointer_residual_100_demos]=$here/configs/lever_f_pointer_residual.json
)
levers=${LEVERS:-baseline b_table_128 c_relative d_no_images a_100_demos e_pointer f_pointer_residual g_pointer_query
  f_pointer_residual_flowmatch h_pointer_residual_100_demos}
on_hundred() { [ "$1" = a_100_demos ] || [ "$1" = h_pointer_residual_100_demos ]; }  # levers a and h: 100 demos

# Two trainings side by side (one torch thread each), then the next two.
running=0
for lever in $levers; do
  if on_hundred "$lever"; then
    train_demos=$work/hundred/demos train "$lever" "${config[$lever]}" &
  else
    train "$lever" "${config[$lever]}" &
  fi
  running=$((running + 1))
  if [ $running -eq 2 ]; then wait; running=0; fi
done
wait
# Training seeds 1 and 2 of f and of its flow-matching twin (seed 0 is the lever's run).
if [ -z "${LEVERS:-}" ]; then
  for pair in "f_pointer_residual 1 2" "f_pointer_residual_flowmatch 1 2"; do
    set -- $pair
    lever=$1
    shift
    for s in "$@"; do train "${lever}_seed$s" "${config[$lever]}" "$s" & done
    wait
    ln -sfn "$lever" "$work/runs/${lever}_seed0"
    for s in "$@"; do keep_runs "${lever}_seed$s"; done
  done
fi

mkdir -p "$here/action_errors"
for lever in $levers; do
  keep_runs "$lever"
  for split in train test; do
    demos_dir=$work/demos
    on_hundred "$lever" && [ "$split" = train ] && demos_dir=$work/hundred/demos
    "$errors" "$work/runs/$lever/checkpoint.pt" "$demos_dir" "$split" 1 "${tasks[@]}" \
      > "$here/action_errors/${lever}_nfe1_$split.txt"
  done
done

if [ -z "${LEVERS:-}" ]; then
  for run in f_pointer_residual_seed1 f_pointer_residual_seed2 f_pointer_residual_flowmatch_seed1 \
    f_pointer_residual_flowmatch_seed2; do
    "$errors" "$work/runs/$run/checkpoint.pt" "$work/demos" test 1 "${tasks[@]}" > "$here/action_errors/${run}_nfe1_test.txt"
  done
  # Where turn_tap's first action goes: every sample's positions, then the midpoint measure.
  for run in f_pointer_residual f_pointer_residual_seed2 h_pointer_residual_100_demos f_pointer_residual_flowmatch_seed1 \
    f_pointer_residual_flowmatch_seed2; do
    "$errors" --samples "$here/action_errors/${run}_nfe1_test_turn_tap_samples.csv" "$work/runs/$run/checkpoint.pt" \
      "$work/demos" test 1 turn_tap > /dev/null
  done
  (cd "$here/action_errors" && python3 ../turn_tap_midpoint.py f_pointer_residual_nfe1_test_turn_tap_samples.csv \
    f_pointer_residual_seed2_nfe1_test_turn_tap_samples.csv h_pointer_residual_100_demos_nfe1_test_turn_tap_samples.csv \
    f_pointer_residual_flowmatch_seed1_nfe1_test_turn_tap_samples.csv \
    f_pointer_residual_flowmatch_seed2_nfe1_test_turn_tap_samples.csv > turn_tap_midpoint.txt)
fi

# The pointer levers' episodes on few_shot_3's 25 test scenes per task, at 1, 2, 4 and 16 NFE: f and
# its flow-matching twin over their training seeds (seed index k runs seed k's network on the same
# scenes), g on one seed, h at 1 NFE; then the table beside flow2act_cpu's random and oracle records.
protocol=experiments/flow2act_cpu/few_shot_3.json
for lever in $levers; do
  seeds=1
  case $lever in
    f_pointer_residual) policy=flow2act method="Flow2Act + pointer (f)" seeds=3 ;;
    g_pointer_query) policy=flow2act method="Flow2Act + pointer (g)" ;;
    f_pointer_residual_flowmatch) policy=flowmatch method="Flow matching + pointer (f)" seeds=3 ;;
    h_pointer_residual_100_demos) policy=flow2act method="Flow2Act + pointer, 100 demos (h)" ;;
    *) continue ;;
  esac
  for k in 1 2 4 16; do
    [ "$lever" = h_pointer_residual_100_demos ] && [ "$k" != 1 ] && continue
    if [ "$seeds" -gt 1 ] && [ -z "${LEVERS:-}" ]; then
      sweep "${lever}_seeds_nfe$k" --policy "$policy" --method "$method" --nfe "$k" --seeds "$seeds" \
        --checkpoint "$work/runs/${lever}_seed{seed}/checkpoint.pt"
    else
      sweep "${lever}_nfe$k" --policy "$policy" --method "$method" --checkpoint "$work/runs/$lever/checkpoint.pt" --nfe "$k"
    fi
  done
done
if [ -d "$here/records" ]; then
  "$mjbench" tables "$here"/records/* experiments/flow2act_cpu/records/{random,oracle} --out "$here/tables.md" \
    --plots "$here/plots"
fi
