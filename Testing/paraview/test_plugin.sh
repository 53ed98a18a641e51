#!/usr/bin/env bash
# ParaView.plugin: the WaveletSplat plugin in Debian's ParaView 5.11 (pvbatch under Xvfb): the
# OpenVDB reader's output equals the VTK 9.1 module's reader (waveletsplat Python), and the
# "Wavelet Splat X-ray" screenshot follows `wsplat render` of the same parallel view (Spearman
# rank correlation over the pixels the volume covers). Exits 77 (skipped) without the plugin.
# Usage: test_plugin.sh BUILD_DIR SOURCE_DIR
set -u
B="$1"
S="$2"
PLUGIN=$(ls "$B"/paraview/lib/paraview-*/plugins/WaveletSplatPlugin/WaveletSplatPlugin.so 2>/dev/null | head -1)
PVPY="$B/paraview/python/usr/lib/python3/dist-packages"
if [ -z "$PLUGIN" ] || ! command -v pvbatch >/dev/null || [ ! -d "$PVPY/paraview" ]; then
  echo "skipped: the ParaView plugin was not built (scripts/setup.sh builds it when ParaView installs)"
  exit 77
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$B/bin/MakeTestVDB" "$T/cloud.vdb" --blobs 3 --box 60 >/dev/null || exit 1
"$B/bin/MakeTestVDB" "$T/sparse.vdb" --blobs 3 --box 300 >/dev/null || exit 1
PYTHONPATH="$PVPY" timeout 300 pvbatch "$S/Testing/paraview/plugin_render.py" "$PLUGIN" "$T/cloud.vdb" "$T" "$T/sparse.vdb" >"$T/pv.log" 2>&1 ||
  { tail -20 "$T/pv.log"; exit 1; }
read -r DIR UP PIXEL < <(/usr/bin/python3 -c "
import json; d = json.load(open('$T/paraview.json'))
print(','.join('%.17g' % x for x in d['direction']), ','.join('%.17g' % x for x in d['up']), '%.17g' % (2 * d['parallel_scale'] / d['size']))")
"$B/bin/wsplat" render "$T/cloud.vdb" --size 200 --direction "$DIR" --up "$UP" --pixel "$PIXEL" --output "$T/wsplat.vti" >/dev/null || exit 1
read -r PDIR PUP PDIST PANGLE < <(/usr/bin/python3 -c "
import json, math; d = json.load(open('$T/perspective.json'))
print(','.join('%.17g' % x for x in d['direction']), ','.join('%.17g' % x for x in d['up']),
      '%.17g' % math.dist(d['position'], d['focal_point']), '%.17g' % d['view_angle'])")
"$B/bin/wsplat" render "$T/cloud.vdb" --size 200 --direction "$PDIR" --up "$PUP" --camera-distance "$PDIST" --view-angle "$PANGLE" --output "$T/wsplat_perspective.vti" >/dev/null || exit 1
PYTHONPATH="$B/python" /usr/bin/python3 - "$T" "$S/Testing/cli" <<'PYEOF'
import json, sys
import vtk
import waveletsplat
t = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from rankcorr import spearman
info = json.load(open(t + "/paraview.json"))
assert info["representation"] == "Wavelet Splat X-ray" and "Wavelet Splat X-ray" in info["representations"], info
assert info["pyramid_points"] > 0, info
# Interactive renders draw the interactive level (level 2 here): another image; still renders
# level 0 again: the same image.
assert info["interactive_diff"] > 2 and info["still_diff"] == 0, info
print("interactive render differs from the still one by %d gray levels, still renders by %d" % (info["interactive_diff"], info["still_diff"]))
# The sparse reader: the blocks around the active voxels, far fewer points than their box.
assert info["sparse_type"] == "vtkPartitionedDataSet" and 0 < info["sparse_points"] < 0.5 * info["box_points"], info
print("sparse reader: %d points in blocks, box %d" % (info["sparse_points"], info["box_points"]))
def scalars(reader, path):
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()
# The reader in ParaView against the module's reader in VTK 9.1: same grid, same values.
pv = scalars(vtk.vtkXMLImageDataReader(), t + "/reader.vti")
ref = waveletsplat.vtkOpenVDBReader()
ref.SetFileName(t + "/cloud.vdb")
ref.Update()
ref = ref.GetOutput()
assert pv.GetDimensions() == ref.GetDimensions(), (pv.GetDimensions(), ref.GetDimensions())
a, b = pv.GetPointData().GetScalars(), ref.GetPointData().GetScalars()
diff = max(abs(a.GetValue(i) - b.GetValue(i)) for i in range(a.GetNumberOfTuples()))
print("reader: %s points, max difference %.3g" % (a.GetNumberOfTuples(), diff))
assert diff <= 1e-6 * max(abs(b.GetValue(i)) for i in range(b.GetNumberOfTuples()))
# The screenshot against wsplat render of the same view.
png = vtk.vtkPNGReader()
png.SetFileName(t + "/paraview.png")
png.Update()
s = png.GetOutput().GetPointData().GetScalars()
gray = [sum(s.GetComponent(i, k) for k in range(3)) for i in range(s.GetNumberOfTuples())]
x = scalars(vtk.vtkXMLImageDataReader(), t + "/wsplat.vti").GetPointData().GetScalars()
x = [x.GetValue(i) for i in range(x.GetNumberOfTuples())]
keep = [i for i in range(len(x)) if x[i] > 0.02 * max(x)]
n = len(keep)
rho = spearman([gray[i] for i in keep], [x[i] for i in keep])
print("ParaView X-ray against wsplat render: Spearman %.4f over %d pixels" % (rho, n))
assert n > 200 and rho > 0.98, (n, rho)
# The perspective screenshot against wsplat's cone beam of that camera (and not its parallel view).
def gray_of(path):
    png.SetFileName(path)
    png.Modified()
    png.Update()
    s = png.GetOutput().GetPointData().GetScalars()
    return [sum(s.GetComponent(i, k) for k in range(3)) for i in range(s.GetNumberOfTuples())]
pgray = gray_of(t + "/paraview_perspective.png")
y = scalars(vtk.vtkXMLImageDataReader(), t + "/wsplat_perspective.vti").GetPointData().GetScalars()
y = [y.GetValue(i) for i in range(y.GetNumberOfTuples())]
keep = [i for i in range(len(y)) if y[i] > 0.02 * max(y)]
rho_p = spearman([pgray[i] for i in keep], [y[i] for i in keep])
print("ParaView perspective X-ray against wsplat render --camera-distance: Spearman %.4f over %d pixels" % (rho_p, len(keep)))
assert len(keep) > 200 and rho_p > 0.98, (len(keep), rho_p)
print("1 passed")
PYEOF
