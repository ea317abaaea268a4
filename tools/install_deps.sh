#!/usr/bin/env bash
# Installs every build and test dependency of maskctl from Debian 12 packages.
# Idempotent: packages already present are left alone; safe to run again.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config git xz-utils python3
  libtorch-dev
  libembree-dev libcgal-dev libtbb-dev libopenmesh-dev libeigen3-dev libceres-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libcairo2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenblas0-openmp libopenblas-dev
  wordnet-base
  clang libclang-rt-14-dev clang-tidy
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
if [ ${#missing[@]} -gt 0 ]; then
  echo "install_deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# libceres-dev pulls in ATLAS; libtorch's GEMMs run ~3x slower on it. Make OpenBLAS (OpenMP) the
# provider of libblas.so.3 and liblapack.so.3.
for lib in libblas.so.3 liblapack.so.3 libopenblas.so.0; do
  alt=$(update-alternatives --list "${lib}-x86_64-linux-gnu" 2>/dev/null | grep openblas-openmp | head -1 || true)
  if [ -n "$alt" ]; then
    $SUDO update-alternatives --set "${lib}-x86_64-linux-gnu" "$alt" >/dev/null
  fi
done
echo "install_deps: all dependencies present"
