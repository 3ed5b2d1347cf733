#!/usr/bin/env bash
# Installs mjbench's Debian 12 packages (idempotent) and builds it into build/.
# Usage: scripts/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config clang-14 libclang-rt-14-dev
  libmujoco-dev libosmesa6-dev
  libeigen3-dev liburdfdom-dev libassimp-dev libpng-dev
  libompl-dev libfcl-dev libboost-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev
  libhdf5-dev libtorch-dev libgloo-dev libopenblas0-pthread
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  chromium
  pybind11-dev python3-dev python3-numpy python3-pytest python3-h5py python3-torch
  python3-pil
  slurm-wlm munge  # tests/slurm_cluster_test.py starts a one-node Slurm cluster (sweep --slurm)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "${1:-}" = "--no-build" ] && exit 0
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMJBENCH_WERROR="${MJBENCH_WERROR:-ON}" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j "$(nproc)" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "setup: built into build/ (log: build.log)"
