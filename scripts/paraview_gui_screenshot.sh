#!/usr/bin/env bash
# The ParaView GUI with the WaveletSplat plugin showing the MNI template as an X-ray, captured
# under Xvfb: docs/paraview_gui.png (needs x11-apps for xwd; after scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
zcat Testing/Data/mni152_t1_1mm.nii.gz > "$T/mni152_t1_1mm.nii"
export WSPLAT_SOURCE_DIR="$PWD" WSPLAT_NII="$T/mni152_t1_1mm.nii"
export PYTHONPATH="$PWD/build/paraview/python/usr/lib/python3/dist-packages"
xvfb-run -a -s "-screen 0 1280x900x24" bash -c "paraview --script=Examples/ParaView/gui_screenshot.py >'$T/gui.log' 2>&1 &
  sleep 30; xwd -root -silent > '$T/gui.xwd'; kill %1 2>/dev/null || true"
/usr/bin/python3 scripts/xwd_to_png.py "$T/gui.xwd" "${1:-docs/paraview_gui.png}"
echo "wrote ${1:-docs/paraview_gui.png}"
