#!/usr/bin/env bash
# ParaView.parallel: `mpirun -np K pvbatch` (K = 2, 3) renders the "Wavelet Splat X-ray" of a NIfTI
# volume (the MNI template, through the plugin's NIfTI Image Reader), of an OpenVDB fog and of a thin
# .vti whose rank 0 owns no slice, and of the fog's image blocks (OpenVDBSparseReader: every rank
# reads them, the lowest renders them, the others add zero), equal to
# `-np 1`: screenshots within 1 gray level on average with rank correlation >= 0.999, float X-rays
# within 1e-5 of the maximum (float rounding of the partial images through the grid filters), for a
# still render (level 0) and an interactive one (InteractiveRender: level 2 on every rank, else the
# sum would mix levels); at ParaView's default interactive image reduction (2) the half-resolution
# screenshot stays within 1 gray level (rank correlation >= 0.9; the misplaced image of a wrong
# projection scored -0.85). Each run has a time limit, so a
# hang is a failure. A client of `mpirun -np 2 pvserver` gets the same images. SplineWaveletPyramid
# in parallel gives the one-rank pyramid (on piece 0), and no run logs an error.
# Exits 77 (skipped) without the plugin or mpirun.
# Usage: test_parallel.sh BUILD_DIR SOURCE_DIR
set -u
B="$1"
S="$2"
PLUGIN=$(ls "$B"/paraview/lib/paraview-*/plugins/WaveletSplatPlugin/WaveletSplatPlugin.so 2>/dev/null | head -1)
PVPY="$B/paraview/python/usr/lib/python3/dist-packages"
if [ -z "$PLUGIN" ] || ! command -v pvbatch >/dev/null || [ ! -d "$PVPY/paraview" ] || ! command -v mpirun >/dev/null; then
  echo "skipped: the ParaView plugin or mpirun is missing (scripts/setup.sh builds the plugin when ParaView installs)"
  exit 77
fi
if [ -z "${DISPLAY:-}" ]; then
  command -v xvfb-run >/dev/null || { echo "skipped: no X display and no xvfb-run"; exit 77; }
  exec xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" bash "$0" "$@"
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$B/bin/MakeTestVDB" "$T/fog.vdb" --blobs 12 --box 80 >/dev/null || exit 1
cp "$T/fog.vdb" "$T/fog_sparse.vdb" # the same fog through OpenVDBSparseReader (image blocks)
# A thin volume (6 slices, the faces not zero): its slabs align to 4 slices, so rank 0 owns none
# at 2 and 3 ranks: an empty piece that adds zero, while rank 0 still draws the sum, and splats
# that reach past the samples, which the bounds given to IceT must keep.
/usr/bin/python3 - "$T/thin.vti" <<'PYEOF' || exit 1
import math, sys
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
from vtkmodules.util.vtkConstants import VTK_FLOAT
img = vtkImageData()
img.SetDimensions(48, 40, 6)
img.SetSpacing(1, 1, 3)
img.AllocateScalars(VTK_FLOAT, 1)
a = img.GetPointData().GetScalars()
a.SetName("density")
i = 0
for z in range(6):
    for y in range(40):
        for x in range(48):
            a.SetValue(i, math.exp(-((x - 20) ** 2 + (y - 22) ** 2) / 60.0 - (3 * z - 7.0) ** 2 / 30.0))
            i += 1
w = vtkXMLImageDataWriter()
w.SetInputData(img)
w.SetFileName(sys.argv[1])
w.Write()
PYEOF
pass=0
fail=0
check() { # what reference other max_gray min_rank_correlation [max_relative of the float X-ray, - for none]
  if /usr/bin/python3 "$S/Testing/paraview/compare_screens.py" "$2" "$3" "$4" "$5" "${6:-1e-5}" >"$T/cmp.txt"; then
    echo "ok: $1: $(cat "$T/cmp.txt")"
    pass=$((pass + 1))
  else
    echo "FAILED: $1: $(cat "$T/cmp.txt")"
    fail=$((fail + 1))
  fi
}
for input in "$S/Testing/Data/mni152_t1_1mm.nii.gz" "$T/fog.vdb" "$T/thin.vti" "$T/fog_sparse.vdb"; do
  name=$(basename "$input" | cut -d. -f1)
  for np in 1 2 3; do
    if ! PYTHONPATH="$PVPY" timeout 120 mpirun --allow-run-as-root --oversubscribe -np "$np" \
      pvbatch "$S/Testing/paraview/parallel_render.py" "$PLUGIN" "$input" "$T/${name}_$np" >"$T/${name}_$np.log" 2>&1; then
      echo "FAILED: $name, $np ranks (exit or time limit of 120 s)"
      tail -5 "$T/${name}_$np.log"
      fail=$((fail + 1))
      continue
    fi
    grep "^ranks" "$T/${name}_$np.log"
    if grep -q "ERR|" "$T/${name}_$np.log"; then
      echo "FAILED: $name, $np ranks: errors in ParaView's output"; grep "ERR|" "$T/${name}_$np.log" | head -3
      fail=$((fail + 1))
    fi
    [ "$np" -eq 1 ] && continue
    # SplineWaveletPyramid: the whole pyramid once (on piece 0), as with one rank.
    if [ "$name" = fog_sparse ]; then
      :
    elif /usr/bin/python3 -c "
import json, sys
a = json.load(open('$T/${name}_1.json')); b = json.load(open('$T/${name}_$np.json'))
sys.exit(0 if a['pyramid_points'] == b['pyramid_points'] > 0 else 1)"; then
      echo "ok: $name SplineWaveletPyramid on $np ranks: the one-rank pyramid's points, no error"
      pass=$((pass + 1))
    else
      echo "FAILED: $name SplineWaveletPyramid on $np ranks"
      fail=$((fail + 1))
    fi
    for frame in still moving; do
      check "$name $frame, $np ranks against 1" "$T/${name}_1_$frame" "$T/${name}_${np}_$frame" 1.0 0.999
    done
    # At ParaView's default reduction (half resolution while interacting): same place, blurrier
    # (the screenshots only: the float X-ray is the full-resolution one, compared above).
    check "$name interactive at image reduction 2, $np ranks against 1" "$T/${name}_1_moving" "$T/${name}_${np}_reduced" 1.0 0.9 -
  done
  # The interactive frame is another level (not the still image again); image blocks too (their
  # bricks reduced to level 2).
  moving=2
  if /usr/bin/python3 -c "
import json, sys
a = json.load(open('$T/${name}_1.json')); b = json.load(open('$T/${name}_3.json'))
sys.exit(0 if a['still_level'] == b['still_level'] == 0 and a['moving_level'] == b['moving_level'] == $moving and b['moving_interactive'] == 1 else 1)" &&
    { [ "$moving" -eq 0 ] ||
      ! /usr/bin/python3 "$S/Testing/paraview/compare_screens.py" "$T/${name}_1_still" "$T/${name}_1_moving" 1.0 0.9999 1e-5 >/dev/null; }; then
    echo "ok: $name interactive renders draw level $moving, still renders level 0"
    pass=$((pass + 1))
  else
    echo "FAILED: $name interactive level"
    fail=$((fail + 1))
  fi
done
# Client-server: `mpirun -np 2 pvserver` on localhost and a Python client (ParaView's modules on
# /usr/bin/python3; Debian ships no pvpython): the server ranks render and composite, the client
# shows the delivered image, equal to pvbatch -np 1's.
PORT=$((20000 + $$ % 20000))
mpirun --allow-run-as-root --oversubscribe -np 2 pvserver --server-port="$PORT" >"$T/server.log" 2>&1 &
SERVER=$!
for _ in $(seq 60); do grep -q "Accepting connection" "$T/server.log" && break; sleep 0.5; done
if ! grep -q "Accepting connection" "$T/server.log"; then
  echo "FAILED: pvserver -np 2 did not start"; tail -5 "$T/server.log"; fail=$((fail + 1))
elif PYTHONPATH="$PVPY" timeout 120 /usr/bin/python3 "$S/Testing/paraview/parallel_render.py" "$PLUGIN" "$T/fog.vdb" \
  "$T/client" "$PORT" >"$T/client.log" 2>&1; then
  grep "^ranks" "$T/client.log"
  check "fog still, client of pvserver -np 2 against pvbatch -np 1" "$T/fog_1_still" "$T/client_still" 1.0 0.999
  # ParaView sends interactive frames to the client with lossy compression.
  check "fog moving, client of pvserver -np 2 against pvbatch -np 1" "$T/fog_1_moving" "$T/client_moving" 1.0 0.95
else
  echo "FAILED: the client of pvserver -np 2 (exit or time limit of 120 s)"; tail -5 "$T/client.log"; fail=$((fail + 1))
fi
kill "$SERVER" 2>/dev/null
wait "$SERVER" 2>/dev/null
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
