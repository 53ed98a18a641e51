#!/usr/bin/env bash
# WaveletSplat: one idempotent set-up on Debian 12.
# Installs what is missing from Debian's packages, configures (Release, Ninja) and builds.
# Usage: scripts/setup.sh [--main | --asan]
#   --main  only what the main job (scripts/demo.sh: wsplat demo) needs: the packages of the
#           library and the wsplat application, and the wsplat target (a tree configured before
#           keeps its options)
#   (none)  everything the tests need: the test packages, the whole tree, the ParaView plugin
#   --asan  as (none), and also configures and builds build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
MODE="${1:-}"
MAIN_PKGS="cmake ninja-build g++ libvtk9-dev libglm-dev zlib1g-dev"
TEST_PKGS="python3-vtk9 python3-numpy openmpi-bin libopenmpi-dev libopenvdb-dev libboost-iostreams-dev
      libgtest-dev libbenchmark-dev xvfb xauth libgl1-mesa-dri"
PKGS="$MAIN_PKGS"
[ "$MODE" = "--main" ] || PKGS="$MAIN_PKGS $TEST_PKGS"
# The packages of a list that are not installed.
missing_of() {
  local out=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || out="$out $p"
  done
  echo "$out"
}
missing=$(missing_of $PKGS)
if [ -n "$missing" ]; then
  echo "[setup] installing:$missing"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi
JOBS=$(nproc)
if [ "$MODE" = "--main" ]; then
  if [ ! -f build/build.ninja ]; then
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DWSPLAT_BUILD_TESTING=OFF \
      -DWSPLAT_BUILD_BENCHMARKS=OFF -DWSPLAT_OPENVDB=OFF -DWSPLAT_WRAP_PYTHON=OFF
  fi
  cmake --build build -j "$JOBS" --target wsplat
  exit 0
fi
# The tests' configuration (also over a tree that scripts/demo.sh configured for the main job).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DWSPLAT_BUILD_TESTING=ON \
  -DWSPLAT_BUILD_BENCHMARKS=ON -DWSPLAT_OPENVDB=ON -DWSPLAT_WRAP_PYTHON=ON >/dev/null
cmake --build build -j "$JOBS"
# The ParaView plugin (ParaView/, against Debian's ParaView 5.11 and its own VTK). Optional: when a
# step fails the plugin's test reports itself skipped and everything else goes on.
PV_PKGS="paraview paraview-dev qtbase5-dev qttools5-dev libqt5svg5-dev libqt5opengl5-dev qtxmlpatterns5-dev-tools"
pv_missing=$(missing_of $PV_PKGS)
if [ -n "$pv_missing" ]; then
  echo "[setup] installing (ParaView plugin):$pv_missing"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq || true
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $pv_missing ||
    echo "[setup] ParaView packages not installed: the plugin is skipped"
fi
if [ -d /usr/lib/x86_64-linux-gnu/cmake/paraview-5.11 ]; then
  # pvbatch's Python (python3-paraview conflicts with python3-vtk9): unpacked into the build tree.
  if [ ! -d build/paraview/python/usr/lib/python3/dist-packages/paraview ]; then
    mkdir -p build/paraview/python
    (cd build/paraview/python && apt-get download python3-paraview >/dev/null 2>&1 &&
      dpkg -x python3-paraview_*.deb . && rm -f python3-paraview_*.deb) ||
      echo "[setup] python3-paraview could not be unpacked: the plugin test is skipped"
  fi
  if [ ! -f build/paraview/build.ninja ]; then
    cmake -S ParaView -B build/paraview -G Ninja -DCMAKE_BUILD_TYPE=Release >build/paraview-configure.log 2>&1 ||
      { echo "[setup] ParaView plugin: configure failed (build/paraview-configure.log)"; rm -f build/paraview/build.ninja; }
  fi
  if [ -f build/paraview/build.ninja ]; then
    cmake --build build/paraview -j "$JOBS" || echo "[setup] ParaView plugin: build failed"
  fi
fi
if [ "$MODE" = "--asan" ]; then
  if [ ! -f build-asan/build.ninja ]; then
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DWSPLAT_SANITIZE=ON -DWSPLAT_KERNEL_TESTS_ONLY=ON
  fi
  cmake --build build-asan -j "$JOBS"
fi
