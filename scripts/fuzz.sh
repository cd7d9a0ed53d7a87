#!/usr/bin/env bash
# Builds every libFuzzer target (tests/fuzz) with clang, AddressSanitizer and UBSan in build-fuzz/
# and runs each in turn for SECONDS (default 60) on its seed corpus. A crash, sanitizer report,
# timeout (> 10 s on one input) or allocation over 512 MB is a finding: the input is copied to
# tests/fuzz/regressions/<target>/ (replayed by ctest from then on) and the script exits 1.
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]
# Environment: GNSSRAY_FUZZ_BUILD_DIR (default build-fuzz); GNSSRAY_FUZZ_CONFIGURED=1 uses that
# directory as it is already configured (CI configures one clang build with the tests, apps and
# fuzz targets); GNSSRAY_FUZZ_SEED fixes libFuzzer's random seed, so that a short run is the
# first part of the same sequence of inputs as any longer run with that seed (CI uses 1: a finding
# there is reproducible, never luck of the draw). Without it every run explores afresh.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
seconds=${1:-60}
shift || true
build=${GNSSRAY_FUZZ_BUILD_DIR:-build-fuzz}
jobs=$(nproc 2>/dev/null || echo 2)
# -O1 with line tables only (as the CI sanitizer build): reports keep file:line, the build stays short.
if [[ ${GNSSRAY_FUZZ_CONFIGURED:-0} != 1 ]]; then
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DGNSSRAY_BUILD_FUZZ=ON -DGNSSRAY_BUILD_TESTS=OFF -DGNSSRAY_BUILD_APPS=OFF -DGNSSRAY_BUILD_BENCH=OFF \
  ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} >/dev/null
fi
list="$build/fuzz/targets.txt"
wanted=("$@")
targets=()
while IFS='|' read -r name binary corpus dict maxlen; do
  [[ $name == \#* || -z $name ]] && continue
  if ((${#wanted[@]} == 0)) || [[ " ${wanted[*]} " == *" $name "* ]]; then
    targets+=("$name|$binary|$corpus|$dict|$maxlen")
  fi
done <"$list"
cmake --build "$build" -j "$jobs" --target $(for t in "${targets[@]}"; do printf 'fuzz_%s ' "${t%%|*}"; done)

# One target: runs it, then writes its one-line result to $build/fuzz/$name.result (and copies a
# finding's inputs to tests/fuzz/regressions/<target>/). Targets run $jobs at a time, each on one
# core; the results are printed in the list's order once all are done.
run_target() {
  IFS='|' read -r name binary corpus dict maxlen <<<"$1"
  work="$build/fuzz/work/$name"
  artifacts="$build/fuzz/findings/$name"
  rm -rf "$artifacts"
  # A seeded run starts from the seed corpus alone, as on a fresh clone, so that it reproduces.
  [[ -n ${GNSSRAY_FUZZ_SEED:-} ]] && rm -rf "$work"
  mkdir -p "$work" "$artifacts"
  args=(-max_total_time="$seconds" -max_len="$maxlen" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512
    -print_final_stats=1 -artifact_prefix="$artifacts/")
  [[ -n $dict ]] && args+=(-dict="$dict")
  [[ -n ${GNSSRAY_FUZZ_SEED:-} ]] && args+=(-seed="$GNSSRAY_FUZZ_SEED")
  echo "== fuzz_$name: $seconds s (max_len $maxlen)"
  log="$build/fuzz/$name.log"
  set +e
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$binary" "${args[@]}" "$work" "$corpus" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  shopt -s nullglob
  found=("$artifacts"/*)
  shopt -u nullglob
  if ((rc != 0 || ${#found[@]} > 0)); then
    mkdir -p "tests/fuzz/regressions/$name"
    for f in "${found[@]}"; do cp "$f" "tests/fuzz/regressions/$name/"; done
    grep -m3 -E 'ERROR: |runtime error|SUMMARY' "$log" || true
    echo "FINDING fuzz_$name: FINDING (exit $rc, ${#found[@]} inputs -> tests/fuzz/regressions/$name/, log $log)" \
      >"$build/fuzz/$name.result"
  else
    echo "clean fuzz_$name: clean, $runs runs in $seconds s" >"$build/fuzz/$name.result"
  fi
}

running=0
for t in "${targets[@]}"; do
  rm -f "$build/fuzz/${t%%|*}.result"
  run_target "$t" &
  running=$((running + 1))
  if ((running >= jobs)); then
    wait -n || true
    running=$((running - 1))
  fi
done
wait
findings=0
for t in "${targets[@]}"; do
  result="$build/fuzz/${t%%|*}.result"
  if [[ ! -f $result ]]; then
    echo "fuzz_${t%%|*}: no result (the run itself failed)"
    findings=$((findings + 1))
    continue
  fi
  line=$(cat "$result")
  [[ $line == FINDING* ]] && findings=$((findings + 1))
  echo "${line#* }"
done
exit $((findings > 0))
