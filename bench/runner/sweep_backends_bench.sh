#!/usr/bin/env bash
# sweep_backends_bench.sh BIN_DIR SOURCE_DIR OUT_DIR: the 9-variant stand sweep
# (stand_sweep9.yaml) locally and on the single-node Slurm test cluster
# (tests/slurm/test_cluster.sh, as root), one run at a time on both (--jobs 1,
# --max-tasks 1), and the Slurm overhead per task = (Slurm wall - local wall) / 9.
# Checks that both give the same sim_log.csv per variant. Prints the numbers; results in
# OUT_DIR/results. Exit 77 without root or slurm-wlm / munge.
set -euo pipefail
bin=$1 src=$2 out=$3
. "$src/tests/slurm/test_cluster.sh"
missing=$(test_cluster_missing)
[ -z "$missing" ] || { echo "SKIP: $missing"; exit 77; }
rm -rf "$out" && mkdir -p "$out"
out=$(cd "$out" && pwd)
start_test_cluster "$out/cluster" || { tail -20 "$out"/cluster/log/*; exit 1; }
sweep="$src/bench/runner/stand_sweep9.yaml"
results="$out/results"
ms() { echo $(($(date +%s%N) / 1000000)); }
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
t0=$(ms)
"$bin/stride" sweep "$sweep" --results "$results" --name local --jobs 1 > "$out/local.txt"
t1=$(ms)
"$bin/stride" sweep "$sweep" --results "$results" --name slurm --slurm --partition stride --time 00:10:00 \
  --max-tasks 1 > "$out/slurm.txt"
t2=$(ms)
for v in "$results"/sweeps/stand_sweep9/local/stand/v*; do
  cmp "$v/sim_log.csv" "$results/sweeps/stand_sweep9/slurm/stand/$(basename "$v")/sim_log.csv"
done
local_ms=$((t1 - t0)) slurm_ms=$((t2 - t1))
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "9-variant stand sweep: local $((local_ms / 1000)).$(((local_ms % 1000) / 100)) s," \
  "Slurm $((slurm_ms / 1000)).$(((slurm_ms % 1000) / 100)) s," \
  "overhead $(((slurm_ms - local_ms) / 9)) ms per task; logs identical"
