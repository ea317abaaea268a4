#!/usr/bin/env bash
# Configures (once) and builds maskctl in build/ with both cores. Extra args go to cmake.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${MASKCTL_BUILD_DIR:-build}
if [ ! -f "$BUILD/build.ninja" ]; then
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
fi
cmake --build "$BUILD" -j "$(nproc)"
