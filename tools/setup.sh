#!/usr/bin/env bash
# Installs stride's build and run dependencies on Debian 12 (only Debian packages,
# only those that are missing). Safe to run again.
set -euo pipefail
packages=(cmake g++ make pkg-config libmujoco-dev libeigen3-dev coinor-libipopt-dev libopencv-dev
          libosmesa6-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev googletest libgtest-dev libbenchmark-dev
          # the fuzz preset (tools/fuzz.sh): clang, libFuzzer + sanitizer runtimes, llvm-symbolizer
          clang-14 libclang-rt-14-dev llvm-14
          # tools/lint.sh (format and static checks, run by CI)
          clang-format clang-tidy
          # stride report (tools/report): plots, the browser copy of the video, the browser test
          python3 python3-matplotlib python3-numpy python3-yaml ffmpeg chromium)
# the Slurm test cluster (tests/slurm) only on request: the packages start system daemons
if [ "${STRIDE_SETUP_SLURM:-0}" = 1 ]; then packages+=(slurmctld slurmd slurm-client munge); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; fi
  echo "stride setup: installing ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
