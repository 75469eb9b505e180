#!/usr/bin/env bash
# tools/package.sh builds a self-contained .deb of stride-controller: its contents, its
# control fields, the systemd unit (verified, no restart into motion, exactly the
# intended capabilities) and the installed binary reading its installed config.
set -euo pipefail
src="$1"; build="$2"
scratch="$build/test_scratch/package"
rm -rf "$scratch"
mkdir -p "$scratch"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

deb="$("$src/tools/package.sh" --build-dir "$build" --out "$scratch/out" | tail -n 1)"
[ -f "$deb" ] || { echo "FAIL: tools/package.sh made no package (last line: '$deb')"; exit 1; }
arch="$(dpkg --print-architecture)"
case "$(basename "$deb")" in
  stride-controller_*_"$arch".deb) ;;
  *) fail "package name $(basename "$deb") is not stride-controller_<version>_$arch.deb" ;;
esac

# contents
listing="$(dpkg-deb -c "$deb")"
for path in ./opt/stride/bin/stride-controller \
            ./opt/stride/share/stride/models/anymal/anymal.xml \
            ./opt/stride/share/stride/config/controller/default.yaml \
            ./opt/stride/share/stride/config/ethercat/anymal_bus.yaml \
            ./lib/systemd/system/stride-controller.service \
            ./etc/default/stride-controller; do
  echo "$listing" | grep -q " $path\$" || fail "the package does not contain $path"
done
echo "$listing" | grep -q -- "-rwxr-xr-x root/root .* ./opt/stride/bin/stride-controller\$" ||
  fail "the binary is not root-owned mode 0755: $(echo "$listing" | grep bin/stride-controller)"

# control fields
info="$(dpkg-deb -I "$deb")"
echo "$info" | grep -q "^ Package: stride-controller$" || fail "control has no 'Package: stride-controller'"
echo "$info" | grep -q "^ Architecture: $arch$" || fail "control Architecture is not $arch"
depends="$(dpkg-deb -f "$deb" Depends)"
[ -n "$depends" ] || fail "control has no Depends"
for lib in libc6 libmujoco libyaml-cpp; do
  echo "$depends" | grep -q "$lib" || fail "Depends lacks $lib (the binary links it): '$depends'"
done
[ "$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles)" = /etc/default/stride-controller ] ||
  fail "/etc/default/stride-controller is not the package's conffile"

# install into a scratch root: the installed binary reads the installed model and config
root="$scratch/root"
dpkg-deb -x "$deb" "$root"
bin="$root/opt/stride/bin/stride-controller"
share="$root/opt/stride/share/stride"
for config in "$share"/config/controller/*.yaml; do
  out="$(cd / && "$bin" --check-config --config "$config" --hal ethercat \
         --bus-config "$share/config/ethercat/anymal_bus.yaml" 2>&1)" ||
    fail "installed --check-config of $(basename "$config") exits non-zero: $out"
  echo "$out" | grep -q "configuration $config is valid" || fail "installed $(basename "$config") does not load: $out"
  echo "$out" | grep -q "bus configuration .* is valid" || fail "installed bus config does not load: $out"
done
# --hold-damped without the socket whose `recover` would end it is refused
set +e
out="$("$bin" --config "$share/config/controller/default.yaml" --hal ethercat --interface nosuch0 \
       --bus-config "$share/config/ethercat/anymal_bus.yaml" --hold-damped 2>&1)"; code=$?
set -e
if [ "$code" -ne 2 ] || ! echo "$out" | grep -q -- "--hold-damped needs --command-socket"; then
  fail "--hold-damped without --command-socket: exit $code, '$out' (expected exit 2 naming --command-socket)"
fi
# the env file names files the package installs
# shellcheck disable=SC1091
. "$root/etc/default/stride-controller"
for file in "$STRIDE_BUS_CONFIG" "$STRIDE_CONFIG"; do
  [ -f "$root$file" ] || fail "/etc/default/stride-controller names $file, which the package does not install"
done
[ -n "${STRIDE_INTERFACE:-}" ] || fail "/etc/default/stride-controller sets no STRIDE_INTERFACE"
case "${STRIDE_RT_PRIORITY:-}" in
  '' | *[!0-9]*) fail "/etc/default/stride-controller sets no numeric STRIDE_RT_PRIORITY" ;;
esac
case "${STRIDE_CPU:-}" in
  '' | *[!0-9]*) fail "/etc/default/stride-controller sets no numeric STRIDE_CPU" ;;
esac

# the unit
unit="$root/lib/systemd/system/stride-controller.service"
value() { sed -n "s/^$1=//p" "$unit"; }
restart="$(value Restart)"
[ "$restart" = no ] || fail "the unit has Restart='$restart', not exactly one Restart=no"
for key in RestartSec RestartForceExitStatus; do
  [ -z "$(value $key)" ] || fail "the unit sets $key"
done
words() { tr ' ' '\n' | grep -v '^$' | sort | tr '\n' ' '; }
# the bus's raw socket only: real time comes from limits (LimitRTPRIO, LimitMEMLOCK), not CAP_SYS_NICE
intended="CAP_NET_RAW "
for key in AmbientCapabilities CapabilityBoundingSet; do
  [ "$(value $key | wc -l)" -eq 1 ] || fail "the unit must set $key exactly once"
  got="$(value $key | words)"
  [ "$got" = "$intended" ] || fail "$key is '$got', expected exactly '$intended'"
done
[ "$(value LimitMEMLOCK)" = infinity ] || fail "LimitMEMLOCK is '$(value LimitMEMLOCK)', not infinity (--lock-memory)"
rtprio="$(value LimitRTPRIO)"
case "$rtprio" in
  '' | *[!0-9]*) fail "LimitRTPRIO is '$rtprio', not a number (--rt-priority needs RLIMIT_RTPRIO >= its priority)" ;;
esac
[ "${STRIDE_RT_PRIORITY:-0}" -le "${rtprio:-0}" ] 2> /dev/null ||
  fail "STRIDE_RT_PRIORITY ${STRIDE_RT_PRIORITY:-} is above the unit's LimitRTPRIO $rtprio: the controller would refuse to start"
for key in StandardOutput StandardError; do
  [ "$(value $key)" = journal ] || fail "the unit's $key is '$(value $key)', not journal"
done
[ "$(value EnvironmentFile)" = /etc/default/stride-controller ] || fail "EnvironmentFile is not /etc/default/stride-controller"
exec_start="$(value ExecStart)"
# shellcheck disable=SC2016
for word in "--hal ethercat" '--interface ${STRIDE_INTERFACE}' "--lock-memory" "--command-socket" "--hold-damped" \
            '--rt-priority ${STRIDE_RT_PRIORITY}' '--cpu ${STRIDE_CPU}'; do
  echo "$exec_start" | grep -qF -- "$word" || fail "ExecStart lacks '$word': $exec_start"
done
# no command timeline, drives damped until the operator's recover: never walks on its own
if echo "$exec_start" | grep -qF -- "--commands"; then fail "ExecStart passes a command timeline (--commands)"; fi
value ExecStartPre | grep -qF -- "--check-bus" || fail "ExecStartPre does not check the bus (--check-bus)"
if grep -q -i "^User=root" "$unit"; then fail "the unit runs as root"; fi
# the package enables nothing at install
if dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./postinst | grep -v '^[[:space:]]*#' |
   grep -q -e "systemctl enable" -e "systemctl start" -e "deb-systemd-helper enable"; then
  fail "postinst enables or starts the unit"
fi

if command -v systemd-analyze > /dev/null; then
  # the unit with its /opt/stride paths moved into the scratch root (verify checks that
  # the commands exist and are executable; --root would need a whole systemd tree)
  verify_dir="$scratch/verify"
  mkdir -p "$verify_dir"
  sed "s|/opt/stride/|$root/opt/stride/|g" "$unit" > "$verify_dir/stride-controller.service"
  out="$(SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no "$verify_dir/stride-controller.service" 2>&1)" ||
    fail "systemd-analyze verify rejects the unit: $out"
  [ -z "$out" ] || fail "systemd-analyze verify warns about the unit: $out"
else
  echo "skipped: systemd-analyze verify (systemd-analyze not installed)"
fi

# the unit's own command lines, run from the scratch root against the emulated bus on a
# veth pair in a private network namespace, as an unprivileged user with only the unit's
# ambient capabilities and its LimitMEMLOCK and LimitRTPRIO (setpriv, prlimit):
# ExecStartPre (--check-bus) passes, ExecStart comes up on the bus with its memory locked
# and its control thread SCHED_FIFO (on this machine's last CPU instead of STRIDE_CPU,
# which names one of the robot's), serves `status` with the safety layer latched (held
# damped), and stops on SIGTERM (the summary says sigterm)
emulator="$build/bin/stride-ethercat-emulator"
if [ "$(id -u)" -ne 0 ]; then
  echo "skipped: the unit on the emulated bus (needs root: unshare -n, a veth pair, raw sockets)"
elif [ ! -x "$emulator" ]; then
  echo "skipped: the unit on the emulated bus ($emulator not built: cmake --build $build --target stride-ethercat-emulator)"
else
  # the unit runs as nobody (uid 65534), which must reach its files: the scratch may lie in
  # a directory it cannot traverse (a `mktemp -d` clone is 0700), so the installed root and
  # the run directory go to a temporary directory it can
  unit_dir="$(mktemp -d /tmp/stride-package-unit.XXXXXX)"
  trap 'rm -rf "$unit_dir"' EXIT
  chmod 755 "$unit_dir"
  cp -a "$root" "$unit_dir/root"
  root="$unit_dir/root"
  run="$unit_dir/run"
  mkdir -p "$run"
  chown 65534:65534 "$run"
  control_cpu=$(($(nproc) - 1))
  caps="$(value AmbientCapabilities | tr ' ' '\n' | grep -v '^$' | sed 's/^CAP_/+/' | tr '[:upper:]' '[:lower:]' | paste -sd,)"
  # systemd sets the unit's limits as root; here prlimit does, and raising a hard limit
  # needs CAP_SYS_RESOURCE: without it the capability that stands in for the limit is
  # granted instead (CAP_IPC_LOCK for LimitMEMLOCK, CAP_SYS_NICE for LimitRTPRIO), so the
  # real-time start-up still runs, and the limit itself is not what is tested
  memlock=unlimited
  if ! prlimit --memlock=unlimited true 2> /dev/null; then
    memlock="$(ulimit -Hl)"
    caps="$caps,+ipc_lock"
    echo "note: LimitMEMLOCK=infinity not tested (this machine's hard RLIMIT_MEMLOCK is $memlock KiB and it may not raise it: no CAP_SYS_RESOURCE): CAP_IPC_LOCK granted in its place"
  fi
  rtlimit="$rtprio"
  if ! prlimit --rtprio="$rtprio" true 2> /dev/null; then
    rtlimit="$(ulimit -Hr)"
    caps="$caps,+sys_nice"
    echo "note: LimitRTPRIO=$rtprio not tested (this machine's hard RLIMIT_RTPRIO is $rtlimit and it may not raise it: no CAP_SYS_RESOURCE): CAP_SYS_NICE granted in its place"
  fi
  as_unit="prlimit --memlock=$memlock --rtprio=$rtlimit setpriv --reuid=65534 --regid=65534 --clear-groups --no-new-privs \
--inh-caps=-all,$caps --ambient-caps=-all,$caps --bounding-set=-all,$caps"
  # the installed bus config with the miss limit at the drives' watchdog (40 cycles,
  # 100 ms): this checks the unit's wiring (bus check, memory lock, SCHED_FIFO, the damped
  # hold, SIGTERM), not the link's timing, which the ethercat tests cover; the shipped 3
  # misses (7.5 ms) failed here once in five runs on a shared, non-real-time machine (3
  # frames late, the link error latched at 2.5 s)
  bus_config="$run/bus_config.yaml"
  sed 's/^max_consecutive_misses: .*/max_consecutive_misses: 40/' "$root$STRIDE_BUS_CONFIG" > "$bus_config"
  grep -q '^max_consecutive_misses: 40$' "$bus_config" || fail "the bus config has no max_consecutive_misses line"
  unit_line() {
    value "$1" | sed -e "s|\${STRIDE_INTERFACE}|ecm0|g" -e "s|\${STRIDE_BUS_CONFIG}|$bus_config|g" \
      -e "s|\${STRIDE_CONFIG}|$root$STRIDE_CONFIG|g" -e "s|\${STRIDE_RT_PRIORITY}|$STRIDE_RT_PRIORITY|g" \
      -e "s|\${STRIDE_CPU}|$control_cpu|g" -e "s| /opt/stride/| $root/opt/stride/|g" \
      -e "s|^/opt/stride/|$root/opt/stride/|" -e "s|/run/stride-controller/|$run/|g" -e "s|/var/lib/stride-controller|$run/out|g"
  }
  # the emulated slaves stand in for ESC hardware, which answers within microseconds: at a
  # real-time priority (below the controller's) a loaded machine does not make them late
  emulator_priority=""
  if chrt -f 70 true 2> /dev/null; then emulator_priority="chrt -f 70"; fi
  cat > "$run/bus.sh" <<BUS
set -u
ip link add ecm0 type veth peer name ecs0 && ip link set ecm0 up && ip link set ecs0 up || exit 78
$emulator_priority "$emulator" --interface ecs0 2> "$run/emulator.log" & emulator_pid=\$!
sleep 0.3
$as_unit $(unit_line ExecStartPre) > "$run/check_bus.log" 2>&1 || { echo "ExecStartPre (--check-bus) exits \$?: \$(cat "$run/check_bus.log")"; kill \$emulator_pid; exit 1; }
$as_unit $(unit_line ExecStart) > "$run/controller.log" 2>&1 & controller_pid=\$!
sleep 3
python3 -c '
import socket, sys
s = socket.socket(socket.AF_UNIX); s.connect(sys.argv[1]); s.sendall(b"status\\n")
print(s.makefile().readline().strip())' "$run/command.sock" > "$run/status.txt" 2>&1
kill -TERM \$controller_pid; wait \$controller_pid
kill -TERM \$emulator_pid; wait \$emulator_pid
exit 0
BUS
  set +e
  out="$(unshare -n bash "$run/bus.sh" 2>&1)"; code=$?
  set -e
  if [ "$code" -eq 78 ]; then
    echo "skipped: the unit on the emulated bus (ip link add ... type veth failed)"
  elif [ "$code" -ne 0 ]; then
    fail "the unit on the emulated bus: $out"
  else
    grep -q "bus check passed" "$run/check_bus.log" || fail "ExecStartPre --check-bus did not pass: $(cat "$run/check_bus.log")"
    grep -q "safety=latched" "$run/status.txt" ||
      fail "ExecStart's controller is not held in the safe state (status: $(cat "$run/status.txt"); log: $(cat "$run/controller.log"))"
    if grep -q "stage=locomotion" "$run/status.txt"; then fail "ExecStart's controller walks on its own: $(cat "$run/status.txt")"; fi
    grep -q '"locked_memory_kib": *[1-9]' "$run/out/controller_summary.json" ||
      fail "ExecStart's --lock-memory locked nothing: $(cat "$run/controller.log")"
    grep -q "sched=SCHED_FIFO:$STRIDE_RT_PRIORITY cpus=$control_cpu" "$run/status.txt" ||
      fail "ExecStart's control thread is not SCHED_FIFO $STRIDE_RT_PRIORITY on CPU $control_cpu (status: $(cat "$run/status.txt"); log: $(cat "$run/controller.log"))"
    grep -q '"exit_reason": *"sigterm"' "$run/out/controller_summary.json" ||
      fail "ExecStart's controller did not stop on SIGTERM: $(cat "$run/controller.log")"
  fi
fi

# tools/deploy.sh ROBOT_HOST --deb: scp the package, install it with apt over ssh (ssh and
# scp replaced by stubs that record their arguments)
stubs="$scratch/stubs"
mkdir -p "$stubs"
for tool in ssh scp; do
  printf '#!/bin/sh\necho "%s $*" | tr "\\n" " " >> "%s/calls"\necho >> "%s/calls"\n' "$tool" "$stubs" "$stubs" > "$stubs/$tool"
  chmod +x "$stubs/$tool"
done
out="$(PATH="$stubs:$PATH" "$src/tools/deploy.sh" robot.local --deb --build-dir "$build" 2>&1)" ||
  fail "tools/deploy.sh robot.local --deb failed: $out"
calls="$(cat "$stubs/calls" 2>/dev/null || true)"
echo "$calls" | grep -q "^scp .*/stride-controller_.*_$arch.deb robot.local:/tmp/stride-controller_.*_$arch.deb *$" ||
  fail "deploy.sh --deb did not scp the package to robot.local:/tmp: $calls"
echo "$calls" | grep -q "^ssh robot.local sudo apt-get install .*/tmp/stride-controller_.*_$arch.deb" ||
  fail "deploy.sh --deb did not install the package with apt-get over ssh: $calls"
echo "$calls" | grep -q "^ssh robot.local .*/opt/stride/bin/stride-controller --check-config" ||
  fail "deploy.sh --deb did not check the installed binary: $calls"

if [ "$failures" -ne 0 ]; then echo "$failures failed"; exit 1; fi
echo "1 passed, 0 failed"
