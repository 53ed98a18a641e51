#!/usr/bin/env bash
# Command-line contract of wsplat: help, version, errors and exit codes, the render JSON keys,
# output files, the pyramid files, table1 JSON, the --angles convention, and bad input files.
# Usage: test_wsplat.sh path/to/wsplat
set -u
W="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
PY=/usr/bin/python3
pass=0
fail=0
check() { # name, command...
  local name="$1"
  shift
  if "$@" >"$T/out" 2>"$T/err"; then
    pass=$((pass + 1))
    echo "ok: $name"
  else
    fail=$((fail + 1))
    echo "FAILED: $name"
    sed 's/^/    /' "$T/out" "$T/err" | head -20
  fi
}
exits() { # expected-code, command...: true when the command exits with that code
  local code="$1"
  shift
  "$@" >"$T/o2" 2>"$T/e2"
  [ $? -eq "$code" ]
}
stderr_has() { grep -q "$1" "$T/e2"; }
fails_with() { # expected-code, pattern, command...: exit code and a message matching pattern
  local code="$1" pattern="$2"
  shift 2
  "$@" >"$T/o3" 2>&1
  local rc=$?
  [ "$rc" -eq "$code" ] && grep -q -- "$pattern" "$T/o3"
}

check "--help lists the commands" bash -c "'$W' --help | grep -q 'render'"
check "--version" bash -c "'$W' --version | grep -q '^wsplat [0-9]'"
check "per-subcommand help" bash -c "'$W' render --help | grep -q -- '--grid-degree' && '$W' pyramid --help | grep -q approx_"
check "no command: usage, exit 2" exits 2 "$W"
check "unknown command: exit 2" bash -c "! '$W' frobnicate 2>/dev/null; [ \$('$W' frobnicate >/dev/null 2>&1; echo \$?) -eq 2 ]"
check "unknown flag: exit 2 with its name" fails_with 2 --bogus "$W" render phantom:blobs:16 --bogus 1 --output "$T/x.png"
check "missing file: clear error, exit 1" fails_with 1 'no such file' "$W" render /nonexistent.nii --output "$T/x.png"
check "unsupported type: clear error" bash -c "echo hi > '$T/a.txt'; ! '$W' render '$T/a.txt' --output '$T/x.png' 2>'$T/e'; grep -q 'unsupported file type' '$T/e'"
check "bad number: exit 2" exits 2 "$W" render phantom:blobs:16 --size abc --output "$T/x.png"
check "level out of range: exit 1" exits 1 "$W" render phantom:blobs:16 --level 30 --output "$T/x.png"

# render --json: keys and accuracy against the closed form.
"$W" render phantom:blobs:64 --size 64 --direction 0.48,-0.36,0.8 --json --reference --output "$T/r.vti" >"$T/r.json" 2>"$T/r.err"
check "render --json has the contract keys" "$PY" - "$T/r.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
for k in ["level", "step", "grid_degree", "predicted_error"]:
    assert k in d, k
for k in ["pyramid", "tables", "splat", "filters", "total"]:
    assert k in d["time_s"], k
assert d["level"] == 0 and d["step"] == 1 and d["grid_degree"] == 3
assert d["reference_error"] < 2e-4, d["reference_error"]
assert 0 < d["predicted_error"] < 1e-3, d["predicted_error"]
PYEOF
check "render --json reports the slice grid and its projected mass" "$PY" - "$T/r.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["kernel"] == "slices", d
assert d["slice_axis"] in (0, 1, 2) and d["grid_steps"] == [1, 1], d
assert d["projected_mass"] > 0, d
PYEOF
"$W" render phantom:blobs:64 --size 64 --direction 0.48,-0.36,0.8 --json --reference --kernel table --output "$T/t.vti" >"$T/t.json" 2>&1
check "render --kernel table: the screen-aligned grid, the same projected mass" "$PY" - "$T/r.json" "$T/t.json" <<'PYEOF'
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert b["kernel"] == "table" and "slice_axis" not in b, b
assert abs(a["projected_mass"] - b["projected_mass"]) < 1e-5 * a["projected_mass"], (a["projected_mass"], b["projected_mass"])
assert b["reference_error"] < 2e-4, b
PYEOF
# The default automatic skip: one small blob in air (phantom:blob) splats a small part of its box,
# moves the image by at most its reported L2 bound, and stays near the closed form; the dense noise
# phantom skips nothing; --skip-fraction 0 turns it off.
"$W" render phantom:blob:96 --size 96 --direction 0.48,-0.36,0.8 --json --reference --output "$T/b.vti" >"$T/b.json" 2>&1
"$W" render phantom:blob:96 --size 96 --direction 0.48,-0.36,0.8 --json --reference --skip-fraction 0 --output "$T/b0.vti" >"$T/b0.json" 2>&1
"$W" render phantom:noise:32 --size 32 --json --output "$T/n.vti" >"$T/n.json" 2>&1
check "render skips by default within its bound" "$PY" - "$T/b.json" "$T/b0.json" "$T/n.json" "$T/b.vti" "$T/b0.vti" <<'PYEOF'
import json, sys, re, struct, base64, math
a, b, n = (json.load(open(f)) for f in sys.argv[1:4])
for k in ["skip_fraction", "skip_threshold", "skip_budget", "skip_l2_bound"]:
    assert k in a and k in b, k
assert a["skip_fraction"] == 0.1 and b["skip_fraction"] == 0, (a, b)
assert a["skip_threshold"] > 0 and a["skip_budget"] == a["predicted_error"], a
assert a["predicted_error_source"] == "model" and a["model_error"] == a["predicted_error"], a  # the default (issue 38)
assert a["splats"] < 0.05 * 96 ** 3 and b["splats"] > 0.3 * 96 ** 3, (a["splats"], b["splats"])
assert 0 < a["skip_l2_bound"] <= 0.1 * a["skip_budget"] * (1 + 1e-9), a
assert a["reference_error"] < 1e-3 and abs(a["reference_error"] - b["reference_error"]) <= a["skip_l2_bound"] + 1e-7, (a, b)
assert n["skipped"] == 0 and n["skip_l2_bound"] == 0, n
PYEOF
# With the error model built for a fixed level, the skip's budget is the model's error, the one
# predicted_error reports.
"$W" render phantom:blob:96 --size 96 --direction 0.48,-0.36,0.8 --json --model-error --output "$T/bm.vti" >"$T/bm.json" 2>&1
check "render --model-error: one predicted error, also the skip's budget" "$PY" - "$T/bm.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["predicted_error_source"] == "model" and d["model_error"] == d["predicted_error"], d
assert d["skip_budget"] == d["predicted_error"] and d["skip_l2_bound"] <= 0.1 * d["skip_budget"] * (1 + 1e-9), d
PYEOF
# The default predicted_error is the error model's at every level (issue 38), checked against the
# closed-form X-ray of the blobs: within 3x at levels 0-3, parallel and cone beam (measured
# 0.66-1.33x; the per-level estimate it replaced was 5-85x above).
for cam in parallel cone; do
  for l in 0 1 2 3; do
    extra=""
    [ "$cam" = cone ] && extra="--camera-distance 250"
    "$W" render phantom:blobs:96 --size 128 --direction 0.48,-0.36,0.8 $extra --level $l --reference --json --output "$T/pe_${cam}_$l.vti" >"$T/pe_${cam}_$l.json" 2>&1
  done
done
check "render: the default predicted_error within 3x of the closed-form error, levels 0-3, parallel and cone beam" "$PY" - "$T" <<'PYEOF'
import json, sys
for cam in ["parallel", "cone"]:
    for l in range(4):
        d = json.load(open("%s/pe_%s_%d.json" % (sys.argv[1], cam, l)))
        ratio = d["predicted_error"] / d["reference_error"]
        print(cam, l, d["predicted_error_source"], "%.3g / %.3g = %.2f" % (d["predicted_error"], d["reference_error"], ratio))
        assert d["predicted_error_source"] == "model" and d["level"] == l, d
        assert 1 / 3 <= ratio <= 3, (cam, l, ratio)
PYEOF
check "render --skip-fraction out of range: exit 2" fails_with 2 'skip-fraction' "$W" render phantom:blobs:16 --skip-fraction 1 --output "$T/x.png"
check "render --kernel with a bad value: exit 2" fails_with 2 'slices or table' "$W" render phantom:blobs:16 --kernel exact --output "$T/x.png"
# Cone beam (issue 18): the geometry of the contract, checked pixel by pixel against the closed
# form computed here from that contract (not by wsplat's own reference), and the refusals.
"$W" render phantom:blobs:64 --size 96 --direction 0.48,-0.36,0.8 --up 0,1,0 --camera-distance 102.4 --view-angle 30 --json --reference --output "$T/cb.vti" >"$T/cb.json" 2>"$T/cb.err"
"$W" render phantom:blobs:64 --size 96 --direction 0.48,-0.36,0.8 --up 0,1,0 --camera-distance 102.4 --view-angle 30 --kernel table --json --output "$T/cbt.vti" >"$T/cbt.json" 2>"$T/cbt.err"
check "render --camera-distance: the cone beam of the contract, against the closed form" "$PY" - "$T/cb.json" "$T/cb.vti" "$T/r.json" "$T/cbt.vti" "$T/cbt.json" <<'PYEOF'
import json, math, sys
import vtk
from vtk.util.numpy_support import vtk_to_numpy
import numpy as np
d, par = json.load(open(sys.argv[1])), json.load(open(sys.argv[3]))
g = d["geometry"]
assert par["geometry"]["projection"] == "parallel" and "camera" not in par["geometry"], par["geometry"]
assert g["projection"] == "cone_beam" and g["camera_distance"] == 102.4 and g["view_angle"] == 30, g
M, N, D = 64, 96, 102.4
c = np.array([0.5 * (M - 1)] * 3)
t = np.array([0.48, -0.36, 0.8]); t /= np.linalg.norm(t)
y = np.array([0.0, 1.0, 0.0]); y -= y.dot(t) * t; y /= np.linalg.norm(y)
x = np.cross(t, y)
P = 2 * D * math.tan(math.radians(15)) / N
assert np.allclose(g["center"], c) and np.allclose(g["direction"], t) and np.allclose(g["screen_x"], x), g
assert np.allclose(g["camera"], c - D * t, atol=1e-8) and abs(g["pixel"] - P) < 1e-9 * P, g
# Issue 23: cone beams render on the perspective slice grid (the table with --kernel table).
assert d["pixel"] == g["pixel"] and d["kernel"] == "slices" and d["slice_axis"] == 2, d
mmin, mmax = g["magnification"]
assert 0.5 < mmin < 1 < mmax < 2.5, g
r = vtk.vtkXMLImageDataReader(); r.SetFileName(sys.argv[2]); r.Update()
img = vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).reshape(N, N)
s = M / 16.0
blobs = [(c + s * np.array([-0.5, 0.3, 0.0]), 1.0 * s, 1.0), (c + s * np.array([0.7, -0.4, 0.5]), 0.8 * s, 0.7),
         (c + s * np.array([0.1, 0.9, -0.8]), 0.6 * s, 1.3)]
cam = c - D * t
ref = np.zeros((N, N))
for j in range(N):
    for i in range(N):
        p = c + (i - (N - 1) / 2) * P * x + (j - (N - 1) / 2) * P * y
        u = (p - cam) / np.linalg.norm(p - cam)
        for mu, sig, a in blobs:
            q = p - mu; q -= q.dot(u) * u
            ref[j, i] += a * math.sqrt(2 * math.pi) * sig * math.exp(-q.dot(q) / (2 * sig * sig))
err = np.linalg.norm(img - ref) / np.linalg.norm(ref)
assert err < 1e-4 and abs(err - d["reference_error"]) < 1e-6, (err, d["reference_error"])
# The kernel table's cone beam (--kernel table) renders the same contract.
rt = vtk.vtkXMLImageDataReader(); rt.SetFileName(sys.argv[4]); rt.Update()
tab = vtk_to_numpy(rt.GetOutput().GetPointData().GetScalars()).reshape(N, N)
assert json.load(open(sys.argv[5]))["kernel"] == "table"
errt = np.linalg.norm(tab - ref) / np.linalg.norm(ref)
assert errt < 2e-4, errt
PYEOF
check "render --camera-distance with --pixel: exit 2 naming both" fails_with 2 "camera-distance excludes --pixel" "$W" render phantom:blobs:16 --camera-distance 40 --pixel 1 --output "$T/x.png"
check "render --view-angle without --camera-distance: exit 2" fails_with 2 "view-angle needs --camera-distance" "$W" render phantom:blobs:16 --view-angle 20 --output "$T/x.png"
check "render --view-angle out of range: exit 2" fails_with 2 "view-angle must be in" "$W" render phantom:blobs:16 --camera-distance 40 --view-angle 180 --output "$T/x.png"
check "render --camera-distance inside the volume's box: exit 1, clear error" fails_with 1 "inside the volume's box" "$W" render phantom:blobs:32 --camera-distance 10 --output "$T/x.png"
check "render --camera-distance with --method full: exit 2" fails_with 2 "Method 2" "$W" render phantom:blobs:16 --camera-distance 40 --method full --output "$T/x.png"
"$W" render phantom:blobs:64 --size 96 --direction 0.48,-0.36,0.8 --camera-distance 102.4 --level auto --error-budget 0.005 --json --reference --output "$T/cba.vti" >"$T/cba.json" 2>&1
check "render --camera-distance --level auto meets its budget, measured" "$PY" - "$T/cba.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["geometry"]["projection"] == "cone_beam" and d["level"] >= 1, d
assert d["reference_error"] <= 0.005, d
PYEOF
# --json through a JSON library: a file name with a quote, a backslash and non-ASCII round-trips.
odd="$T/we\"ird\\näme.vti"
check "render --json escapes the output name" bash -c "'$W' render phantom:blobs:16 --size 16 --json --output '$odd' > '$T/odd.json' && '$PY' -c \"import json,sys; d=json.load(open(sys.argv[1], encoding='utf-8')); assert d['output'] == sys.argv[2], (d['output'], sys.argv[2])\" '$T/odd.json' '$odd'"
check "--name=value and --name value parse alike" bash -c "'$W' render phantom:blobs:16 --size=16 --level=1 --output='$T/eq.vti' >/dev/null && '$W' render phantom:blobs:16 --size 16 --level 1 --output '$T/sp.vti' >/dev/null && cmp -s '$T/eq.vti' '$T/sp.vti'"
check "a flag given a value: exit 2 naming it" fails_with 2 "'--json' takes no value" "$W" render phantom:blobs:16 --json=1 --output "$T/x.png"
check "an option without its value: exit 2 naming it" fails_with 2 "'--size' needs a value" "$W" render phantom:blobs:16 --output "$T/x.png" --size
check "--reference without a closed form: exit 2" fails_with 2 "closed-form" "$W" render phantom:noise:16 --reference --output "$T/x.png"
check "render --help lists every option the parser takes" bash -c "for o in direction angles up size pixel camera-distance view-angle level error-budget step grid-degree method degree kernel oversampling output json reference grid skip-below model-error skip-fraction sparse; do '$W' render --help | grep -q -- \"--\$o \\|--\$o\$\" || { echo missing \$o; exit 1; }; done"
check "render .vti holds an N x N float image" grep -q 'WholeExtent="0 63 0 63 0 0"' "$T/r.vti"
check "render .png" bash -c "'$W' render phantom:ellipsoid:24 --size 40 --level 1 --output '$T/e.png' >/dev/null && head -c 8 '$T/e.png' | od -c | grep -q 'P   N   G'"
check "level auto within the budget" bash -c "'$W' render phantom:blobs:64 --size 64 --level auto --error-budget 0.01 --json --reference --output '$T/auto.vti' > '$T/auto.json' && '$W' render phantom:blobs:64 --size 64 --level auto --error-budget 0.001 --json --reference --output '$T/auto3.vti' > '$T/auto3.json'"
# The choice against the measured error (closed form), not against the model that made it.
check "level auto picks a coarser level for a looser budget and meets each budget, measured" "$PY" - "$T/auto.json" "$T/auto3.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["reference_error"] <= 0.01 and b["reference_error"] <= 0.001, (a, b)
assert a["level"] >= 1 and a["level"] > b["level"], (a["level"], b["level"])
assert "model_error" in a and a["step"] > 0, a
PYEOF
# --angles 0,0: t = e_t = (-1,0,0), x = e_u = (0,0,-1), y = e_v = (0,1,0): the same screen as
# --direction -1,0,0 --up 0,1,0 in VTK's convention (x = t x y).
"$W" render phantom:blobs:24 --size 32 --angles 0,0 --output "$T/ang.vti" >/dev/null 2>&1
"$W" render phantom:blobs:24 --size 32 --direction -1,0,0 --up 0,1,0 --output "$T/dir.vti" >/dev/null 2>&1
check "--angles follows eq. (2) with e_u, e_v as screen axes" cmp -s "$T/ang.vti" "$T/dir.vti"
check "--angles with --direction is refused" exits 2 "$W" render phantom:blobs:16 --angles 0,0 --direction 1,0,0 --output "$T/x.png"

# pyramid files
check "pyramid writes approx_<j>.vti and detail_<j>.vti" bash -c "'$W' pyramid phantom:blobs:17 --levels 2 --output '$T/p' >/dev/null && test -f '$T/p/approx_0.vti' -a -f '$T/p/approx_2.vti' -a -f '$T/p/detail_0.vti' -a -f '$T/p/detail_1.vti' && ! test -f '$T/p/detail_2.vti'"
# Level 1 holds the basis functions of twice the spacing that meet the object's domain (-2, 18):
# l = -2..10, so 13 per axis, the first at -4 (wsplatPyramid.h).
check "pyramid level 1: 13 coefficients at spacing 2 from -4" bash -c "grep -q 'WholeExtent=\"0 12 0 12 0 12\"' '$T/p/approx_1.vti' && grep -q 'Spacing=\"2 2 2\"' '$T/p/approx_1.vti' && grep -q 'Origin=\"-4 -4 -4\"' '$T/p/approx_1.vti'"
check "pyramid without --levels: exit 2" exits 2 "$W" pyramid phantom:blobs:8 --output "$T/q"

# table1 JSON
"$W" table1 --json >"$T/t1.json" 2>/dev/null
check "table1 --json" "$PY" - "$T/t1.json" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["h"] == [1, 0.75, 0.5, 0.25] and d["degrees"] == [0, 1, 3, 5]
e = d["error_percent"]
assert len(e) == 4 and all(len(r) == 4 for r in e)
for r in range(4):
    assert all(e[r][c] > e[r][c + 1] for c in range(3)), e[r]
for c in range(4):
    assert all(e[r][c] > e[r + 1][c] for r in range(3))
assert abs(e[2][2] - 0.34) < 0.01  # the paper's 0.34 % for h = 0.5, cubic
PYEOF
check "table1 --alpha without --beta: exit 2" exits 2 "$W" table1 --alpha 0.3

# Bad volume files: NaN, two components, empty; a 2D image renders as a single slice.
"$PY" - "$T" <<'PYEOF'
import struct, sys, math
t = sys.argv[1]
def mha(name, dims, comps, values, ndims=3):
    hdr = "ObjectType = Image\nNDims = %d\nDimSize = %s\nElementNumberOfChannels = %d\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" % (ndims, " ".join(map(str, dims)), comps)
    with open(t + "/" + name, "wb") as f:
        f.write(hdr.encode())
        f.write(struct.pack("<%df" % len(values), *values))
n = 4 * 4 * 4
vals = [1.0] * n
vals[5] = float("nan")
mha("nan.mha", (4, 4, 4), 1, vals)
mha("two.mha", (4, 4, 4), 2, [1.0] * (2 * n))
mha("flat.mha", (6, 5), 1, [float(i) for i in range(30)], ndims=2)
# The same int16 volume little- and big-endian (MetaImage's BinaryDataByteOrderMSB).
vals16 = [(i * 37) % 200 - 100 for i in range(5 * 6 * 7)]
for name, msb, fmt in (("le.mha", "False", "<"), ("be.mha", "True", ">")):
    hdr = ("ObjectType = Image\nNDims = 3\nDimSize = 5 6 7\nBinaryDataByteOrderMSB = %s\n"
           "ElementType = MET_SHORT\nElementDataFile = LOCAL\n" % msb)
    with open(t + "/" + name, "wb") as f:
        f.write(hdr.encode())
        f.write(struct.pack(fmt + "%dh" % len(vals16), *vals16))
PYEOF
check "NaN input: error naming NaN, exit 1" fails_with 1 NaN "$W" render "$T/nan.mha" --output "$T/x.png"
check "two-component input: clear error" bash -c "! '$W' render '$T/two.mha' --output '$T/x.png' 2>'$T/e'; grep -q 'components' '$T/e'"
"$W" render "$T/le.mha" --size 24 --output "$T/le.vti" >/dev/null 2>&1
"$W" render "$T/be.mha" --size 24 --output "$T/be.vti" >/dev/null 2>&1
check "big-endian int16 file renders like the little-endian one" cmp -s "$T/le.vti" "$T/be.vti"
check "2D image renders as a single slice" "$W" render "$T/flat.mha" --size 16 --output "$T/flat.vti"

check "--sparse needs a .vdb INPUT: exit 2" fails_with 2 "needs a .vdb" "$W" render phantom:blobs:16 --sparse --output "$T/x.png"
check "--sparse renders levels 0 to 6: exit 2" fails_with 2 "levels 0 to 6" "$W" render "$T/none.vdb" --sparse --level 7 --output "$T/x.png"
echo nope > "$T/bad.vdb"
if [ "${WSPLAT_HAVE_OPENVDB:-1}" = 1 ]; then
  check "a .vdb that is not OpenVDB: clear error, exit 1" fails_with 1 'not an OpenVDB file' "$W" render "$T/bad.vdb" --output "$T/x.png"
  check "--sparse on a .vdb that is not OpenVDB: clear error, exit 1" fails_with 1 'not an OpenVDB file' "$W" render "$T/bad.vdb" --sparse --output "$T/x.png"
else
  check "built without OpenVDB: a .vdb is refused naming the option, exit 1" fails_with 1 'WSPLAT_OPENVDB=OFF' "$W" render "$T/bad.vdb" --output "$T/x.png"
  check "built without OpenVDB: --sparse refused, exit 2" fails_with 2 'WSPLAT_OPENVDB=OFF' "$W" render "$T/bad.vdb" --sparse --output "$T/x.png"
fi

same() { "$PY" "$(dirname "$0")/../compare_vti.py" "$1" "$2" 1e-5 >/dev/null; }
# Medical formats through VTK's readers: NIfTI sform/qform -> direction and rescale slope, NRRD,
# a 4D NIfTI refused with a clear message (files written by VTK's writers).
if "$PY" "$(dirname "$0")/make_medical.py" "$T" >/dev/null 2>&1; then
  for f in ct.nii.gz ct.vti vol.nrrd vol.vti; do
    "$W" render "$T/$f" --size 40 --direction 0.3,0.4,0.8 --output "$T/$f.out.vti" >/dev/null 2>&1
  done
  check "NIfTI int16 with rotated sform and rescale slope = the physical .vti with its direction" same "$T/ct.vti.out.vti" "$T/ct.nii.gz.out.vti"
  check "NRRD = the same volume as .vti" same "$T/vol.vti.out.vti" "$T/vol.nrrd.out.vti"
  check "4D NIfTI: clear message, exit 1" fails_with 1 "4D" "$W" render "$T/fmri.nii" --output "$T/x.png"
else
  check "VTK's Python writers for the medical-format checks" false
fi

# DICOM series directories (files written by make_dicom.py): slices sorted by position, rescale
# slope/intercept applied, PixelSpacing read as row \ column, geometry from the header.
D="$(dirname "$0")/make_dicom.py"
if "$PY" "$D" "$T/dcm" --reference "$T/dcm.vti" && "$PY" "$D" "$T/dcm_rev" --reverse &&
  "$PY" "$D" "$T/dcm_obl" --oblique --slope 0.5 --intercept -100.25 --reference "$T/dcm_obl.vti"; then
  for f in dcm dcm.vti dcm_rev dcm_obl dcm_obl.vti; do
    "$W" render "$T/$f" --size 40 --direction 0.3,0.4,0.8 --output "$T/$f.out.vti" >/dev/null 2>&1
  done
  check "DICOM CT series (int16, slope 2, intercept -1024) = the physical .vti" same "$T/dcm.vti.out.vti" "$T/dcm.out.vti"
  check "DICOM series stored in reverse slice order = the same volume" same "$T/dcm.vti.out.vti" "$T/dcm_rev.out.vti"
  check "DICOM tilted coronal series, fractional slope = the .vti with its direction" same "$T/dcm_obl.vti.out.vti" "$T/dcm_obl.out.vti"
  mkdir -p "$T/dcm_gap" "$T/dcm_mixed" "$T/dcm_none"
  cp "$T"/dcm/*.dcm "$T/dcm_gap/" && rm "$T/dcm_gap/IM0005.dcm"
  cp "$T"/dcm/*.dcm "$T/dcm_mixed/" && cp "$T/dcm_obl/IM0001.dcm" "$T/dcm_mixed/other.dcm"
  echo "not dicom" >"$T/dcm_none/readme.txt"
  check "DICOM series with a missing slice: clear error, exit 1" fails_with 1 "not evenly spaced" "$W" render "$T/dcm_gap" --output "$T/x.png"
  check "DICOM directory mixing two orientations: clear error, exit 1" fails_with 1 "different orientations" "$W" render "$T/dcm_mixed" --output "$T/x.png"
  check "directory without DICOM files: clear error, exit 1" fails_with 1 "no DICOM files" "$W" render "$T/dcm_none" --output "$T/x.png"
else
  check "make_dicom.py writes the DICOM test series" false
fi

# Bad files (issue "promises kept"): exit 1, the first stderr line "wsplat: error: FILE: ...",
# within seconds, no output written; VTK's own log only with --verbose.
refuses() { # name-pattern, input, [extra args]: exit 1, one first line naming the file, no output
  local input="$1"
  shift
  rm -f "$T/bad_out.png"
  timeout 20 "$W" render "$input" --size 32 --output "$T/bad_out.png" "$@" >"$T/o4" 2>"$T/e4"
  local rc=$?
  [ "$rc" -eq 1 ] && [ ! -e "$T/bad_out.png" ] && head -1 "$T/e4" | grep -qF "wsplat: error: $input: " &&
    [ "$(wc -l <"$T/e4")" -eq 1 ]
}
if "$PY" - "$T" <<'PY'
import sys, os, struct
t = sys.argv[1]
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkMetaImageWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
from vtkmodules.util.vtkConstants import VTK_FLOAT
import math
n = 12
v = vtkImageData(); v.SetDimensions(n, n, n); v.SetSpacing(1, 0.5, 2); v.AllocateScalars(VTK_FLOAT, 1)
for i in range(n ** 3):
    x, y, z = i % n, (i // n) % n, i // (n * n)
    v.GetPointData().GetScalars().SetValue(i, math.exp(-((x - 4.0) ** 2 + (y - 6.5) ** 2 + (z - 7.0) ** 2) / 6.0))
w = vtkMetaImageWriter(); w.SetFileName(t + "/good.mha"); w.SetInputData(v); w.SetCompression(False); w.Write()
w = vtkMetaImageWriter(); w.SetFileName(t + "/good.mhd"); w.SetRAWFileName(t + "/good.raw"); w.SetInputData(v); w.SetCompression(False); w.Write()
good = open(t + "/good.mha", "rb").read()
open(t + "/trunc.mha", "wb").write(good[: len(good) // 2])
open(t + "/empty.mha", "wb").write(b"")
open(t + "/empty.nrrd", "wb").write(b"")
open(t + "/missing.mhd", "w").write(open(t + "/good.mhd").read().replace("good.raw", "gone.raw"))
hdr = good[: good.index(b"ElementDataFile")]
open(t + "/huge.mha", "wb").write(hdr.replace(b"DimSize = 12 12 12", b"DimSize = 1000 1000 1000") + b"ElementDataFile = LOCAL\n" + b"\0" * 100)
open(t + "/negdim.mha", "wb").write(hdr.replace(b"DimSize = 12 12 12", b"DimSize = 12 -12 12") + b"ElementDataFile = LOCAL\n" + good[len(hdr) + 24:])
open(t + "/bigdim.mha", "wb").write(hdr.replace(b"DimSize = 12 12 12", b"DimSize = 4000000000 12 12") + b"ElementDataFile = LOCAL\n" + good[len(hdr) + 24:])
# negative spacing along y: the same samples as the .vti whose direction flips y
open(t + "/negsp.mha", "wb").write(good.replace(b"ElementSpacing = 1 0.5 2", b"ElementSpacing = 1 -0.5 2"))
f = vtkImageData(); f.DeepCopy(v); f.SetDirectionMatrix(1, 0, 0, 0, -1, 0, 0, 0, 1)
x = vtkXMLImageDataWriter(); x.SetFileName(t + "/flipped.vti"); x.SetInputData(f); x.Write()
# a rotated MetaImage (TransformMatrix: axis 0 along y, axis 1 along -x) = the .vti with that direction
open(t + "/rot.mha", "wb").write(good.replace(b"TransformMatrix = 1 0 0 0 1 0 0 0 1", b"TransformMatrix = 0 1 0 -1 0 0 0 0 1"))
r = vtkImageData(); r.DeepCopy(v); r.SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1)
x = vtkXMLImageDataWriter(); x.SetFileName(t + "/rot.vti"); x.SetInputData(r); x.Write()
big = vtkImageData(); big.DeepCopy(v); big.GetPointData().GetScalars().SetValue(100, 3e38)
x = vtkXMLImageDataWriter(); x.SetFileName(t + "/float_limit.vti"); x.SetInputData(big); x.Write()
nrrd = open(t + "/good.raw", "rb").read()
open(t + "/trunc.nrrd", "wb").write(b"NRRD0004\ntype: float\ndimension: 3\nsizes: 12 12 12\nencoding: raw\nendian: little\n\n" + nrrd[:3000])
PY
then
  for f in trunc.mha empty.mha empty.nrrd trunc.nrrd missing.mhd huge.mha negdim.mha bigdim.mha float_limit.vti; do
    check "bad file $f: exit 1, one line naming it, no output" refuses "$T/$f"
  done
  head -c 700 "$T/ct.vti" >"$T/trunc.vti" 2>/dev/null
  check "truncated .vti: one line, then VTK's log with --verbose" bash -c "'$W' render '$T/trunc.vti' --output '$T/x.png' 2>&1 | wc -l | grep -qx 1 && '$W' render '$T/trunc.vti' --verbose --output '$T/x.png' 2>&1 | { read -r first; rest=\$(cat); echo \"\$first\" | grep -q 'wsplat: error: $T/trunc.vti: ' && echo \"\$rest\" | grep -q 'vtkXMLImageDataReader'; }"
  check "1000^3 header with 100 bytes: refused as truncated within seconds" fails_with 1 "truncated" timeout 10 "$W" render "$T/huge.mha" --output "$T/x.png"
  "$W" render "$T/negsp.mha" --size 32 --direction 0.3,0.4,0.8 --output "$T/negsp.vti" >/dev/null 2>&1
  "$W" render "$T/flipped.vti" --size 32 --direction 0.3,0.4,0.8 --output "$T/flipped.out.vti" >/dev/null 2>&1
  check "negative spacing in .mha flips the axis (= the .vti whose direction flips it)" same "$T/flipped.out.vti" "$T/negsp.vti"
  "$W" render "$T/rot.mha" --size 32 --direction 0.3,0.4,0.8 --output "$T/rot.mha.vti" >/dev/null 2>&1
  "$W" render "$T/rot.vti" --size 32 --direction 0.3,0.4,0.8 --output "$T/rot.out.vti" >/dev/null 2>&1
  check "MetaImage TransformMatrix = the .vti with that direction matrix" same "$T/rot.out.vti" "$T/rot.mha.vti"
  check "unwritable --output: refused before reading" fails_with 1 "/nonexistent_dir/x.png: cannot be created" "$W" render "$T/huge.mha" --output /nonexistent_dir/x.png
  if [ -d "$T/dcm" ]; then
    mkdir -p "$T/dcm_half" && cp "$T"/dcm/*.dcm "$T/dcm_half/"
    f="$T/dcm_half/IM0007.dcm"; head -c $(($(stat -c %s "$f") - 300)) "$f" >"$T/cut" && mv "$T/cut" "$f"
    check "DICOM series with a half-truncated slice: exit 1 naming the slice" bash -c "'$W' render '$T/dcm_half' --output '$T/x.png' 2>&1 | grep -q 'wsplat: error: $T/dcm_half/IM0007.dcm: truncated'"
  fi
else
  check "the bad-file writers (VTK's Python)" false
fi

# The one budget decision: pixels of 2 voxels (the footprint would say level 1) and a budget only
# level 0 meets: --level auto meets it, measured against level 0 at h 1/8 on the same pixels; an
# unmeetable budget renders the most accurate frame with a warning and "budget_met": false.
"$W" render phantom:noise:48 --pixel 2 --size 48 --level 0 --step 0.125 --output "$T/budget_ref.vti" >/dev/null 2>&1
"$W" render phantom:noise:48 --pixel 2 --size 48 --level auto --error-budget 1e-4 --json --output "$T/budget_auto.vti" >"$T/budget.json" 2>/dev/null
check "--level auto at pixel 2 voxels meets 1e-4 against a fine level-0 render" "$PY" -c "
import json, sys
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
def load(p):
    r = vtkXMLImageDataReader(); r.SetFileName(p); r.Update(); s = r.GetOutput().GetPointData().GetScalars()
    return [s.GetValue(i) for i in range(s.GetNumberOfTuples())]
a, b = load('$T/budget_ref.vti'), load('$T/budget_auto.vti')
e = (sum((x - y) ** 2 for x, y in zip(a, b)) / sum(x * x for x in a)) ** 0.5
d = json.load(open('$T/budget.json'))
assert d['budget_met'] is True and d['predicted_error'] <= 1e-4 and d['model_error'] == d['predicted_error'], d
assert d['predicted_error_source'] == 'model' and 1 <= d['sampling_margin'] <= 2, d
assert e <= 1e-4, (e, d['level'], d['step'])
"
check "unmeetable budget: the most accurate frame, a warning, budget_met false" bash -c "'$W' render phantom:noise:32 --level auto --error-budget 1e-12 --json --output '$T/x.vti' 2>'$T/warn.txt' | '$PY' -c \"import json,sys; d=json.load(sys.stdin); assert d['budget_met'] is False and d['level'] == 0, d\" && grep -q 'wsplat: warning: no level and grid step meets --error-budget' '$T/warn.txt'"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
