#!/usr/bin/env bash
# Soak test: one oracle sweep of EPISODES (default 1000) episodes spread over every registered
# task, with 2 workers, watching for leaks (the oracle takes no images, so this soaks scenes,
# resets, IK, planning, control and records, not the renderer). Every 100 recorded episodes it
# prints the resident memory (VmRSS) and the open file descriptors of the sweep's main process and
# of each worker; at the end, the first sample and the last. A leak shows as a series that keeps
# climbing; a flat one levels off after the first tasks' scenes are compiled.
#
# Usage: scripts/soak.sh [EPISODES] [OUT]   (OUT default /tmp/mjbench_soak, replaced)
# Needs a build (scripts/setup.sh). Takes about 20 minutes on 2 cores for 1000 episodes.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes=${1:-1000}
out=${2:-/tmp/mjbench_soak}
bin=build/cli/mjbench
[ -x "$bin" ] || { echo "soak: $bin not built (run scripts/setup.sh)" >&2; exit 1; }
case "$episodes" in '' | *[!0-9]*) echo "soak: EPISODES '$episodes': expected a positive integer" >&2; exit 2 ;; esac

mapfile -t tasks < <("$bin" tasks | awk 'NR > 1 { print $1 }')
per_task=$(((episodes + ${#tasks[@]} - 1) / ${#tasks[@]}))
rm -rf "$out"
mkdir -p "$out"
task_list=$(printf '"%s",' "${tasks[@]}")
cat > "$out/soak.json" <<JSON
{"name": "soak", "description": "scripts/soak.sh", "tasks": [${task_list%,}], "cameras": ["front"],
 "image_size": 64, "eval_episodes": $per_task, "episode_length": 25}
JSON
echo "soak: ${#tasks[@]} tasks x $per_task episodes = $((per_task * ${#tasks[@]})) oracle episodes, 2 workers"

"$bin" sweep --protocol "$out/soak.json" --policy oracle --workers 2 --out "$out/records" > "$out/sweep.log" 2>&1 &
sweep=$!
trap 'kill $sweep 2>/dev/null || true' EXIT

# "RSS_KiB/FDS" of a process, or "-" once it is gone.
sample() {
  local rss fds
  rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$1/status" 2>/dev/null) || { echo "-"; return; }
  fds=$( (ls "/proc/$1/fd" 2>/dev/null || true) | wc -l)
  echo "${rss}/${fds}"
}

printf '%-9s %-16s %s\n' episodes "main RSS/fds" "workers RSS_KiB/fds"
next=100
first="" last=""
while kill -0 "$sweep" 2>/dev/null; do
  recorded=$( (cat "$out"/records/records-*.jsonl 2>/dev/null || true) | wc -l)
  if ((recorded >= next)); then
    line=$(printf '%-9s %-16s' "$recorded" "$(sample "$sweep")")
    workers=""
    for w in $(pgrep -P "$sweep" | sort -n || true); do workers+=" $(sample "$w")"; done
    echo "$line$workers"
    [ -n "$first" ] || first="$(sample "$sweep")$workers"
    last="$(sample "$sweep")$workers"
    next=$((next + 100))
  fi
  sleep 1
done
trap - EXIT
status=0
wait "$sweep" || status=$?
tail -n 3 "$out/sweep.log"
recorded=$(cat "$out"/records/records-*.jsonl | wc -l)
echo "soak: sweep exit $status, $recorded records; first sample: $first; last: $last"
exit "$status"
