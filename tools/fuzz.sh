#!/usr/bin/env bash
# Builds the fuzz preset (clang 14, ASan + UBSan, build/fuzz) and runs every libFuzzer
# target of tests/fuzz/ for a bounded time (default 60 s each) or a number of executions
# (--runs N), one target at a time, seeded from
# tests/fuzz/corpus/<target>/. New inputs go to build/fuzz/corpus/<target>/ (the repository's
# corpus is only read). Fails on the first crash, hang (one input slower than 10 s), leak or
# sanitizer report; the input that found it is build/fuzz/artifacts/<target>/crash-* (or
# timeout-*, leak-*, oom-*): reproduce with build/fuzz/bin/<target> <that file>.
# Per target it prints executions, wall time, libFuzzer's last coverage line (cov: edges,
# ft: features) and the corpus size (inputs held in memory at the end, and files in
# build/fuzz/corpus/<target>/ after the run).
# Usage: tools/fuzz.sh [seconds per target | --runs N] [target ...]
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time=60)
if [[ ${1:-} == --runs ]]; then
  [[ ${2:-} =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: --runs needs a positive number of executions" >&2; exit 2; }
  limit=(-runs="$2")
  shift 2
elif (($#)); then
  [[ $1 =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: '$1' is not a number of seconds (usage: tools/fuzz.sh [seconds | --runs N] [target ...])" >&2; exit 2; }
  limit=(-max_total_time="$1")
  shift
fi
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(scenario_fuzzer controller_config_fuzzer command_protocol_fuzzer shm_segment_fuzzer)
fi

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz

pid=""
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; exit 130' INT TERM
failed=()
for t in "${targets[@]}"; do
  corpus=build/fuzz/corpus/$t
  artifacts=build/fuzz/artifacts/$t
  log=build/fuzz/logs/$t.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  rc=0
  start_ns=$(date +%s%N)
  build/fuzz/bin/"$t" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" "tests/fuzz/corpus/$t" >"$log" 2>&1 &
  pid=$!
  wait "$pid" || rc=$?
  wall_ms=$((($(date +%s%N) - start_ns) / 1000000))
  # the HAL target's segment (removed at a normal exit, left behind by a crash)
  rm -f "/dev/shm/stride-fuzz-$pid"
  pid=""
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -n 1)
  corp=$(grep -o 'corp: [0-9]*/[0-9]*[bKMG]*' "$log" | tail -n 1)
  files=$(find "$corpus" -type f | wc -l)
  if ((rc == 0)); then
    printf 'fuzz: %s ok, %s runs in %d.%01d s, %s, %s, %s files in %s\n' "$t" "${runs:-?}" $((wall_ms / 1000)) \
      $((wall_ms % 1000 / 100)) \
      "${cov:-no coverage line}" "${corp:-no corpus line}" "$files" "$corpus"
  else
    echo "fuzz: $t FAILED (exit $rc), see $log:"
    grep -E 'ERROR|runtime error|contract violated|Test unit written|SUMMARY' "$log" | head -n 20 || true
    failed+=("$t")
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]}"
  exit 1
fi
