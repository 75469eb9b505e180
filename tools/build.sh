#!/usr/bin/env bash
# Configures and builds the Release preset (build/release, executables in build/release/bin).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release
cmake --build --preset release
