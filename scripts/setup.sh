#!/usr/bin/env bash
# WaveletSplat: one idempotent set-up on Debian 12.
# Installs what is missing from Debian's packages, configures (Release, Ninja) and builds.
# Usage: scripts/setup.sh [--asan]   (--asan also configures and builds build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS="cmake ninja-build g++ libvtk9-dev python3-vtk9 openmpi-bin libopenmpi-dev libopenvdb-dev libboost-iostreams-dev libglm-dev
      libgtest-dev libbenchmark-dev xvfb xauth libgl1-mesa-dri"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "[setup] installing:$missing"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi
JOBS=$(nproc)
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build -j "$JOBS"
if [ "${1:-}" = "--asan" ]; then
  if [ ! -f build-asan/build.ninja ]; then
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DWSPLAT_SANITIZE=ON -DWSPLAT_KERNEL_TESTS_ONLY=ON
  fi
  cmake --build build-asan -j "$JOBS"
fi
