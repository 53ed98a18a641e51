#!/usr/bin/env bash
# README command 1: set up (if needed), build, and run the main job on the built-in phantom.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/bin/wsplat demo --output out/demo
