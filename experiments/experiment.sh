# Shell helpers shared by the experiments' run.sh scripts (sourced, not run). The caller sets
# mjbench, work (demos and checkpoints), here (the experiment folder), protocol, steps and tasks.

# Front-camera demos per task in $work/demos, unless the task has them: 20 of the train split (the
# few-shot setting) by default, or SPLIT and EPISODES; sets task_flags.
demos() {  # [SPLIT EPISODES]
  local split=${1:-train} episodes=${2:-20}
  task_flags=()
  for t in "${tasks[@]}"; do
    [ -d "$work/demos/$t/$split" ] ||
      "$mjbench" demos --task "$t" --episodes "$episodes" --split "$split" --cameras front --out "$work/demos"
    task_flags+=(--task "$t")
  done
}

# Train RUN with CONFIG (a JSON path) and SEED (default 0) unless RUN already has a checkpoint, on
# the demos in $train_demos (default $work/demos).
train() {  # RUN CONFIG [SEED]
  [ -f "$work/runs/$1/checkpoint.pt" ] && return 0
  mkdir -p "$work/runs"
  "$mjbench" train "${task_flags[@]}" --demos "${train_demos:-$work/demos}" --config "$2" \
    --out "$work/runs/$1" --steps "$steps" --seed "${3:-0}" > "$work/runs/$1.log" 2>&1
}

# Keep each run's config, loss curve and terminal log beside the records.
keep_runs() {  # RUN...
  for r in "$@"; do
    mkdir -p "$here/runs/$r" && cp "$work/runs/$r/loss.csv" "$work/runs/$r/config.json" "$here/runs/$r/"
    cp "$work/runs/$r.log" "$here/runs/$r/train.log"
  done
}

# Evaluate on every test episode of the protocol into records/NAME (resumes what is recorded).
sweep() {  # NAME ARGS...
  local name=$1; shift
  "$mjbench" sweep --protocol "$protocol" --workers 2 --out "$here/records/$name" "$@"
}
