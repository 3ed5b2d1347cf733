#!/usr/bin/env bash
# Renders the front view of tasks under every implemented COLOSSEUM factor that applies to them,
# and under all of them at once, into docs/perturbations/ with a page (gallery.md) that shows them side by side.
# Usage: scripts/perturbation_gallery.sh [TASK ...]   (default: reach_and_drag open_drawer)
set -euo pipefail
cd "$(dirname "$0")/.."
mjbench=build/cli/mjbench
[ -x "$mjbench" ] || { echo "build mjbench first (scripts/setup.sh)" >&2; exit 1; }
tasks=("$@")
((${#tasks[@]})) || tasks=(reach_and_drag open_drawer)
out=docs/perturbations
seed=1
size=256
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The factors `mjbench tasks show` lists as applying to a task and implemented.
factors_of() {
  "$mjbench" tasks show "$1" | sed -n 's/^ *perturbation factors: //p' | tr -d ' ' | tr ',' ' '
}

page="$out/gallery.md"
{
  echo "# What COLOSSEUM's factors do to a scene"
  echo
  echo "The front camera (${size}x${size}) of each task's variation 0, episode seed $seed, first unperturbed, then"
  echo "under each factor that applies to the task and is implemented, then under all of them at once."
  echo "Regenerate with \`scripts/perturbation_gallery.sh\`; \`mjbench render --task T --perturb F --seed $seed\`"
  echo "renders one of them and writes the values the factor drew to perturbations.json."
  echo "Object_Friction and Object_Mass change nothing visible."
} > "$page"

for task in "${tasks[@]}"; do
  read -r -a factors <<< "$(factors_of "$task")"
  settings=(none "${factors[@]}" "$(IFS=,; echo "${factors[*]}")")
  {
    echo
    echo "## $task"
    echo
  } >> "$page"
  header="|"
  rule="|"
  images="|"
  column=0
  for setting in "${settings[@]}"; do
    if [ "$setting" = none ]; then
      label="no perturbation"; name=none; flag=()
    elif [[ "$setting" == *,* ]]; then
      label="all of them"; name=all; flag=(--perturb "$setting")
    else
      label="$setting"; name=$(echo "$setting" | tr '[:upper:]' '[:lower:]'); flag=(--perturb "$setting")
    fi
    "$mjbench" render --task "$task" --seed "$seed" --cameras front --size "$size" --out "$tmp/$name" "${flag[@]}" > /dev/null
    cp "$tmp/$name/front_rgb.png" "$out/${task}_${name}.png"
    header+=" $label |"
    rule+=" --- |"
    images+=" ![$task, $label](${task}_${name}.png) |"
    column=$((column + 1))
    if ((column == 4)); then
      printf '%s\n%s\n%s\n\n' "$header" "$rule" "$images" >> "$page"
      header="|"; rule="|"; images="|"; column=0
    fi
  done
  ((column == 0)) || printf '%s\n%s\n%s\n\n' "$header" "$rule" "$images" >> "$page"
done
echo "wrote $page and its images"
