#!/usr/bin/env bash
# Builds and runs the whole test suite (ctest). Real-data tests read ../shared/data or
# $MASKCTL_DATA and skip (saying so) where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/check_deps.sh
bash tools/build.sh
ctest --test-dir "${MASKCTL_BUILD_DIR:-build}" -j "$(nproc)" --output-on-failure
