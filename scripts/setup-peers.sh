#!/usr/bin/env bash
# Optional benchmark peers for `wsplat bench` (not needed to build or test): Debian's plastimatch
# (plastimatch drr) and RTK's CPU Joseph forward projector from PyPI (itk-rtk) in the virtual
# environment .venv-peers, which the benchmark finds by itself (or set WSPLAT_RTK_PYTHON to another
# Python with itk-rtk).
# Usage: scripts/setup-peers.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
if ! command -v plastimatch >/dev/null 2>&1; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends plastimatch
fi
if [ ! -x .venv-peers/bin/python ]; then
  if ! python3 -m venv .venv-peers 2>/dev/null; then
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends python3-venv
    rm -rf .venv-peers
    python3 -m venv .venv-peers
  fi
fi
.venv-peers/bin/python -m pip install -q --upgrade pip
.venv-peers/bin/python -m pip install -q "itk-rtk==2.7.0.post1"
.venv-peers/bin/python -c "from itk import RTK; print('[setup-peers] itk-rtk ready in .venv-peers')"
