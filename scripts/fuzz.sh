#!/usr/bin/env bash
# Builds (if needed) and runs the libFuzzer targets of fuzz/, each for SECONDS (30), as many at once
# as there are cores, and fails on any crash, leak, timeout or sanitizer report. Prints the
# executions per target.
#   protocol record demo urdf_import safetensors: build-asan/ (clang-14, ASan + UBSan, no libtorch;
#     scripts/sanitize.sh configures it), run by default and in CI;
#   demo_image: the demo reader on raw HDF5 bytes (build-asan/), only when named: it finds
#     libhdf5 1.10's own out-of-bounds reads within seconds (fuzz/demo_image_fuzz.cc);
#   checkpoint: needs libtorch, whose headers clang-14 cannot compile in C++20, so it has its own
#     build, build-fuzz-torch/ (GCC with libtorch, ASan + UBSan, comparisons instrumented for
#     libFuzzer's value profile), made and run only when named.
# Inputs found go to build-asan/fuzz-runs/corpus/TARGET (kept between runs; the committed seeds are in
# fuzz/corpus/TARGET), a crashing input to build-asan/fuzz-runs/TARGET-crash-*, each run's log to
# build-asan/fuzz-runs/TARGET.log.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(protocol record demo urdf_import safetensors)

asan_targets=()
torch_targets=()
for t in "${targets[@]}"; do
  case "$t" in
    protocol | record | demo | demo_image | urdf_import | safetensors) asan_targets+=("fuzz_$t") ;;
    checkpoint) torch_targets+=("fuzz_$t") ;;
    *) echo "fuzz: unknown target '$t'; targets: protocol record demo urdf_import safetensors demo_image checkpoint" >&2; exit 2 ;;
  esac
done

if ((${#asan_targets[@]})); then
  grep -qs '^MJBENCH_FUZZ:BOOL=ON' build-asan/CMakeCache.txt || scripts/sanitize.sh --configure-only
  cmake --build build-asan -j "$(nproc)" --target "${asan_targets[@]}" > build-asan/fuzz-build.log 2>&1 ||
    { tail -50 build-asan/fuzz-build.log; exit 1; }
fi
if ((${#torch_targets[@]})); then
  flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
  cmake -S . -B build-fuzz-torch -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DMJBENCH_WITH_TORCH=ON -DMJBENCH_FUZZ=ON -DBUILD_TESTING=OFF \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    > build-fuzz-torch.log 2>&1 || { cat build-fuzz-torch.log; exit 1; }
  cmake --build build-fuzz-torch -j "$(nproc)" --target "${torch_targets[@]}" >> build-fuzz-torch.log 2>&1 ||
    { tail -50 build-fuzz-torch.log; exit 1; }
fi

# Leaks count here (nothing of MuJoCo or OSMesa runs in a target), but for urdfdom's own
# (fuzz/lsan.supp).
asan_options="detect_leaks=1:abort_on_error=0:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0"
out=build-asan/fuzz-runs
mkdir -p "$out"
# One target per core at a time: a libFuzzer run uses one core, so on 2 cores two run side by side
# and the whole run takes half as long, each target still getting its SECONDS.
fuzz_one() {
  local t=$1 build=build-asan extra=()
  export ASAN_OPTIONS="$asan_options"
  if [ "$t" = checkpoint ]; then
    build=build-fuzz-torch
    # libtorch is not instrumented: the containers it fills carry no ASan annotations.
    export ASAN_OPTIONS="$asan_options:detect_container_overflow=0"
    extra=(-use_value_profile=1)
  fi
  mkdir -p "$out/corpus/$t"
  touch "$out/$t.started"  # the inputs this run writes are the newer ones
  # -timeout: an input that takes 20 s is a hang; -rss_limit_mb: one that needs 2 GB is a failure.
  if "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 "${extra[@]}" \
    -artifact_prefix="$out/$t-" "$out/corpus/$t" "fuzz/corpus/$t" > "$out/$t.log" 2>&1; then
    echo ok > "$out/$t.status"
  else
    echo FAILED > "$out/$t.status"
  fi
}
jobs_max=$(nproc)
running=0
for t in "${targets[@]}"; do
  rm -f "$out/$t.status"
  if ((running >= jobs_max)); then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait
failed=()
for t in "${targets[@]}"; do
  log="$out/$t.log"
  status=$(cat "$out/$t.status" 2>/dev/null || echo FAILED)
  [ "$status" = ok ] || failed+=("$t")
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  corpus="$(find "$out/corpus/$t" -type f | wc -l) inputs in $out/corpus/$t"
  if [ "$status" = ok ]; then
    echo "fuzz: $t: ${runs:-?} executions in $seconds s ($corpus): ok"
  else
    echo "fuzz: $t: FAILED after ${runs:-?} executions ($corpus)"
    # The report from its first line on (the stack is what says where), then the input itself, so a
    # failure seen only in CI's log can be reproduced: in base64 (`base64 -d`), whole up to 8 KiB.
    sed -n '/ERROR: \(AddressSanitizer\|LeakSanitizer\|libFuzzer\)\|runtime error:/,$p' "$log" | grep -v '^  0x' | head -60
    find "$out" -maxdepth 1 -type f -name "$t-*-*" -newer "$out/$t.started" | while read -r crash; do
      size=$(stat -c %s "$crash")
      echo "fuzz: $t: input $crash ($size bytes$( ((size > 8192)) && echo ', the first 8 KiB')), in base64:"
      head -c 8192 "$crash" | base64
    done
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: failed: ${failed[*]} (logs and crashing inputs in $out/)" >&2
  exit 1
fi
