#!/usr/bin/env bash
# Builds the fuzz preset (clang 14, ASan + UBSan, build/fuzz) and runs every libFuzzer
# target of tests/fuzz/ for a bounded time (default 60 s each), seeded from
# tests/fuzz/corpus/<target>/. New inputs go to build/fuzz/corpus/<target>/ (the repository's
# corpus is only read). Fails on the first crash, hang (one input slower than 10 s), leak or
# sanitizer report; the input that found it is build/fuzz/artifacts/<target>/crash-* (or
# timeout-*, leak-*, oom-*): reproduce with build/fuzz/bin/<target> <that file>.
# Usage: tools/fuzz.sh [seconds per target] [target ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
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
  build/fuzz/bin/"$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" "tests/fuzz/corpus/$t" >"$log" 2>&1 &
  pid=$!
  wait "$pid" || rc=$?
  # the HAL target's segment (removed at a normal exit, left behind by a crash)
  rm -f "/dev/shm/stride-fuzz-$pid"
  pid=""
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -n 1)
  if ((rc == 0)); then
    echo "fuzz: $t ok, ${runs:-?} runs in $seconds s, ${cov:-no coverage line}"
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
