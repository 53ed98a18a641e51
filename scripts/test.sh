#!/usr/bin/env bash
# README command 2: set up (if needed), build the Release and the ASan+UBSan trees, run all tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --asan
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
echo "== Release build: unit, filter, CLI and regression-image tests (under Xvfb) =="
(cd build && xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" ctest --output-on-failure -j2 --timeout 600)
echo "== ASan+UBSan build: kernel unit tests =="
(cd build-asan && ctest --output-on-failure -j2 --timeout 900)
