#!/usr/bin/env bash
# README command 2: set up (if needed), build the Release, minimal and ASan+UBSan trees, run all tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --asan
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
echo "== Release build: unit, filter, CLI and regression-image tests (under Xvfb) =="
(cd build && xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" ctest --output-on-failure -j2 --timeout 600)
echo "== Minimal configuration: WSPLAT_MPI, WSPLAT_OPENVDB, WSPLAT_WRAP_PYTHON off (their tests reported as skipped) =="
if [ ! -f build-min/build.ninja ]; then
  cmake -S . -B build-min -G Ninja -DCMAKE_BUILD_TYPE=Release -DWSPLAT_MPI=OFF -DWSPLAT_OPENVDB=OFF \
    -DWSPLAT_WRAP_PYTHON=OFF -DWSPLAT_BUILD_BENCHMARKS=OFF
fi
cmake --build build-min -j "$(nproc)"
(cd build-min && xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" ctest --output-on-failure -j2 --timeout 600)
echo "== ASan+UBSan build: kernel unit tests =="
(cd build-asan && ctest --output-on-failure -j2 --timeout 900)
