#!/usr/bin/env bash
# Deploys stride-controller to a robot:
#   tools/deploy.sh --stage DIR              install controller + models + config into DIR
#   tools/deploy.sh ROBOT_HOST [--prefix P]  stage, copy to ROBOT_HOST:P over ssh (rsync),
#                                            and check that the installed binary starts there
#   tools/deploy.sh ROBOT_HOST --deb         build the package (tools/package.sh), copy it to
#                                            ROBOT_HOST with scp, install it with sudo apt-get
#                                            (Depends from the robot's repositories), check it
#                                            starts; the unit is installed, not started
#   --build-dir DIR                          the build tree (default build/release)
# On the robot: P/bin/stride-controller --config P/share/stride/config/controller/default.yaml --hal ethercat
#   --interface IF --bus-config P/share/stride/config/ethercat/anymal_bus.yaml (--check-bus first)
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { sed -n '2,13p' "$0"; exit 2; }
[ $# -ge 1 ] || usage
stage="" host="" prefix="/opt/stride" deb="" build="build/release"
while [ $# -gt 0 ]; do
  case "$1" in
    --deb) deb=1; shift ;;
    --build-dir) build="$2"; shift 2 ;;
    --stage) stage="$2"; shift 2 ;;
    --prefix) prefix="$2"; shift 2 ;;
    -h|--help) usage ;;
    *) host="$1"; shift ;;
  esac
done
if [ -n "$deb" ]; then
  [ -n "$host" ] || { echo "deploy.sh: --deb needs ROBOT_HOST" >&2; usage; }
  [ "$prefix" = /opt/stride ] || { echo "deploy.sh: the package installs under /opt/stride (no --prefix)" >&2; exit 2; }
  package="$(tools/package.sh --build-dir "$build" | tail -n 1)"
  remote="/tmp/$(basename "$package")"
  scp "$package" "$host:$remote"
  ssh "$host" "sudo apt-get install -y --no-install-recommends --allow-downgrades $remote && rm -f $remote &&
    /opt/stride/bin/stride-controller --check-config --config /opt/stride/share/stride/config/controller/default.yaml"
  echo "installed $(basename "$package") on $host (edit /etc/default/stride-controller, then" \
       "check the bus and systemctl start stride-controller)"
  exit 0
fi
[ -n "$stage" ] || stage="$(mktemp -d)/stride"
[ -d "$build" ] || tools/build.sh
cmake --build "$build" --target stride-controller
cmake --install "$build" --prefix "$stage" --component Unspecified > /dev/null
# the staged binary must find its own model and every config file it reads (it does not
# read the source tree): --check-config loads them all, as a walking run would
for config in "$stage"/share/stride/config/controller/*.yaml; do
  "$stage/bin/stride-controller" --check-config --config "$config"
done
echo "staged stride-controller in $stage"
if [ -n "$host" ]; then
  rsync -a --delete "$stage/" "$host:$prefix/"
  ssh "$host" "$prefix/bin/stride-controller --check-config --config $prefix/share/stride/config/controller/default.yaml" &&
    echo "deployed to $host:$prefix"
fi
