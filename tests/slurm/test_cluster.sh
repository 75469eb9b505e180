# test_cluster.sh (sourced): start_test_cluster STATE_DIR starts a private single-node
# Slurm cluster as root (munged with its own key and socket, slurmctld and slurmd with a
# private slurm.conf, ports and state under STATE_DIR; proctrack/linuxproc, task/none,
# one partition `stride`), exports SLURM_CONF, and stops the daemons on the caller's
# exit. Before it: test_cluster_missing prints what is missing (nothing: all there).
# Used by tests/slurm/slurm_test.sh and bench/runner/sweep_backends_bench.sh.

test_cluster_missing() {
  local tool
  for tool in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo; do
    command -v $tool >/dev/null || { echo "$tool is missing (apt-get install slurm-wlm munge)"; return; }
  done
  [ "$(id -u)" -eq 0 ] || echo "the test cluster's daemons need root"
}

test_cluster_pids=()
test_cluster_teardown() {
  local pid
  for pid in "${test_cluster_pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${test_cluster_pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}

# start_test_cluster STATE_DIR: returns 1 with a message (and the daemons' logs in
# STATE_DIR/log) when a daemon did not come up
start_test_cluster() {
  local state=$1
  mkdir -p "$state"/{munge,ctld,spool,log}
  chmod 700 "$state" "$state/munge"
  trap test_cluster_teardown EXIT
  # munge with its own key and socket
  mungekey --create --keyfile="$state/munge/munge.key"
  munged -F -f --key-file="$state/munge/munge.key" --socket="$state/munge/munge.socket" \
    --pid-file="$state/munge/munged.pid" --log-file="$state/log/munged.log" --seed-file="$state/munge/munged.seed" \
    > "$state/log/munged.out" 2>&1 &
  test_cluster_pids+=($!)
  for _ in $(seq 50); do [ -S "$state/munge/munge.socket" ] && break; sleep 0.1; done
  [ -S "$state/munge/munge.socket" ] || { echo "munged did not start: $(cat "$state/log/munged.out")"; return 1; }

  # slurm.conf for this node only, on ports of this process
  local host port node
  host=$(hostname -s)
  port=$((20000 + ($$ % 20000) * 2))
  node=$(slurmd -C | head -1 | sed 's/ RealMemory=[0-9]*//')
  cat > "$state/slurm.conf" <<CONF
ClusterName=stridetest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$state/munge/munge.socket
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=30
KillWait=5
$node NodeAddr=127.0.0.1 RealMemory=1000 State=UNKNOWN
PartitionName=stride Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$state/slurm.conf"
  slurmctld -D -i -f "$SLURM_CONF" > "$state/log/slurmctld.out" 2>&1 &
  test_cluster_pids+=($!)
  slurmd -D -f "$SLURM_CONF" > "$state/log/slurmd.out" 2>&1 &
  test_cluster_pids+=($!)
  for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 0.2; done
  sinfo -h -o %T | grep -q idle || { echo "the node did not come up: $(sinfo 2>&1)"; return 1; }
}
