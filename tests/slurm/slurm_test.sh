#!/usr/bin/env bash
# slurm_test.sh BIN_DIR SOURCE_DIR OUT_DIR: the Slurm backend on a single-node cluster
# that this test starts itself (as root: munged, slurmctld, slurmd with a private config,
# key, sockets, ports and state under OUT_DIR/cluster; proctrack/linuxproc, task/none)
# and stops again on exit. It checks that
#   - a sweep on Slurm passes with exit 0 and gives the same logs (sim_log.csv byte for
#     byte) and the same summary (but for the real-time factor) as the same sweep locally;
#   - a batch on Slurm puts its run where a local batch does, with --report its reports;
#   - a cancelled task is reported by name as cancelled, and the sweep exits 1.
# Exit 77 (skip) with a message without root or without slurm-wlm / munge.
set -euo pipefail
bin=$1 src=$2 out=$3
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; for f in "$state"/log/*.log; do echo "== $f"; tail -20 "$f"; done; exit 1; }
. "$src/tests/slurm/test_cluster.sh"
missing=$(test_cluster_missing)
[ -z "$missing" ] || skip "$missing"

rm -rf "$out" && mkdir -p "$out"
state=$(cd "$out" && pwd)/cluster
start_test_cluster "$state" || fail "the test cluster did not start"

results="$out/results"
sweep="$src/tests/slurm/stand_sweep.yaml"
# the same sweep locally and on Slurm (one task at a time: the machine may be shared)
"$bin/stride" sweep "$sweep" --results "$results" --name local > "$out/local.txt" || fail "local sweep: $(tail "$out/local.txt")"
start=$(date +%s%N)
"$bin/stride" sweep "$sweep" --results "$results" --name slurm --slurm --partition stride --time 00:10:00 \
  --max-tasks 1 > "$out/slurm.txt" || fail "Slurm sweep exited $?: $(tail "$out/slurm.txt")"
echo "Slurm sweep: $((($(date +%s%N) - start) / 1000000)) ms wall (3 tasks)"
grep -q "slurm: job array" "$out/slurm.txt" || fail "the Slurm sweep did not submit a job array"
grep -q "3/3 runs done, 0 failed" "$out/slurm.txt" || fail "no final progress line: $(cat "$out/slurm.txt")"
local_dir="$results/sweeps/stand_sweep/local" slurm_dir="$results/sweeps/stand_sweep/slurm"
for v in v00 v01 v02; do
  cmp "$local_dir/stand/$v/sim_log.csv" "$slurm_dir/stand/$v/sim_log.csv" || fail "$v: local and Slurm logs differ"
done
diff <(grep -v real_time_factor "$local_dir/summary.json") <(grep -v real_time_factor "$slurm_dir/summary.json") ||
  fail "local and Slurm summaries differ"

# a batch on Slurm: its run folder where a local batch puts it, the batch's report
"$bin/stride" batch "$src/scenarios/stand.yaml" --results "$results" --name slurm --slurm --report > "$out/batch.txt" ||
  fail "Slurm batch exited $?: $(tail "$out/batch.txt")"
[ -f "$results/batch/slurm/stand/run/metrics.json" ] || fail "the Slurm batch left no stand/run/metrics.json"
grep -q '"passed": 1' "$results/batch/slurm/summary.json" || fail "the Slurm batch summary does not count the pass"
[ -f "$results/batch/slurm/report.html" ] && [ -f "$results/batch/slurm/stand/run/report.html" ] ||
  fail "stride batch --slurm --report wrote no reports"

# a cancelled task is reported by name and fails the sweep
"$bin/stride" sweep "$sweep" --results "$results" --name cancel --slurm --max-tasks 1 > "$out/cancel.txt" &
stride_pid=$!
job=""
for _ in $(seq 100); do
  job=$(sed -n 's/^slurm: job array \([0-9]*\),.*/\1/p' "$out/cancel.txt")
  [ -n "$job" ] && break
  sleep 0.1
done
[ -n "$job" ] || fail "no job array submitted for the cancel test"
scancel "${job}_2"
set +e
wait $stride_pid
code=$?
set -e
[ $code -eq 1 ] || fail "a sweep with a cancelled task exited $code, not 1"
grep -q "v02 pitch_scale=0.5 .*FAILED.*Slurm task 2 was cancelled" "$out/cancel.txt" ||
  fail "the cancelled task is not reported by name: $(cat "$out/cancel.txt")"
grep -q "Slurm task 2 was cancelled" "$results/sweeps/stand_sweep/cancel/summary.md" ||
  fail "the summary does not name the cancelled task"
echo "ok: Slurm sweep = local sweep (logs byte for byte); a cancelled task is reported by name"
