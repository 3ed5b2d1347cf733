#!/usr/bin/env bash
# Sets mjbench up and runs the main job: a short version of the whole loop on one task of the
# few-shot suite (front camera, 128x128). It records 20 expert demos of turn_tap, trains Flow2Act
# (policy/configs/flow2act_cpu.json) for 600 steps, evaluates it at 1 network evaluation per action
# beside the oracle on 10 test episodes each, and prints the table. About a quarter of an hour on
# 2 cores after the build (README). Each stage is skipped when its output exists (delete out/demo to start over).
# The experiment at the real CPU scale, with its commands: experiments/flow2act_cpu/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mjbench=build/cli/mjbench
task=turn_tap
out=out/demo

[ -d "$out/demos/$task/train" ] ||
  "$mjbench" demos --task "$task" --episodes 20 --cameras front --out "$out/demos"
[ -f "$out/run/checkpoint.pt" ] ||
  "$mjbench" train --task "$task" --demos "$out/demos" --config policy/configs/flow2act_cpu.json \
    --out "$out/run" --steps 600
# eval resumes from its records, so a finished evaluation is not redone.
"$mjbench" eval --task "$task" --policy flow2act --checkpoint "$out/run/checkpoint.pt" --nfe 1 \
  --cameras front --episodes 10 --out "$out/records/flow2act"
"$mjbench" eval --task "$task" --policy oracle --cameras front --episodes 10 --out "$out/records/oracle"
"$mjbench" tables "$out"/records/*
