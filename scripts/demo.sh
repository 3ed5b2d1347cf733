#!/usr/bin/env bash
# Sets mjbench up and runs the main job on its embedded default: renders the example scene
# from all five RLBench cameras and says where the images went.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/cli/mjbench render --out out/render --seed 0
