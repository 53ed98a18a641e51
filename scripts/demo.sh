#!/usr/bin/env bash
# README command 1: set up (if needed), build the wsplat application, and run the main job on the
# MNI template shipped in Testing/Data (out/demo/levels.png and the table). Installs only what the main job needs (scripts/setup.sh --main).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --main
build/bin/wsplat demo --output out/demo
