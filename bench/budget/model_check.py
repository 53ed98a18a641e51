#!/usr/bin/python3
"""Error model and budget decision on data the model was not tuned on (issue "promises kept").

For each data set, pixel (1, 2, 4 voxels), level (0-2) and grid step (1, 1/2): the modelled error
(`predicted_error` of `wsplat render --json`) against the measured one, the relative L2 distance to
a fine level-0 render at the same pixels (h 1/8); then `--level auto` for budgets 1e-4 and 1e-3:
its measured error and time against the fastest measured configuration meeting the budget.

Usage: /usr/bin/python3 bench/budget/model_check.py WSPLAT OUTDIR [--quick] [--vdb FILE] [--repeat R]
(frame times: the least of R renders, default 1)
Data (written to OUTDIR): Gaussian-smoothed white noise 128^3 of sigma 1, 2, 4 voxels (numpy, seed
1), the MNI template (Testing/Data), an OpenVDB fog (MakeTestVDB, if given by --vdb FILE),
phantom:ellipsoid:128 (sharp edges).
"""
import json, math, os, subprocess, sys, time
import numpy as np
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy

W, OUT = sys.argv[1], sys.argv[2]
quick = "--quick" in sys.argv
vdb = sys.argv[sys.argv.index("--vdb") + 1] if "--vdb" in sys.argv else None
# Frame times are the least of R renders (a 10 ms frame varies by +-50 % from run to run here).
R_REPEAT = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 1
os.makedirs(OUT, exist_ok=True)
HERE = os.path.dirname(os.path.abspath(__file__))
DIRECTION = "0.48,-0.36,0.8"


def write_mha(path, a, spacing=(1, 1, 1)):
    nz, ny, nx = a.shape
    hdr = ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
           "ElementSpacing = %g %g %g\nDimSize = %d %d %d\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n"
           % (spacing + (nx, ny, nz)))
    with open(path, "wb") as f:
        f.write(hdr.encode() + a.astype("<f4").tobytes())


def noise(n, sigma):
    rng = np.random.default_rng(1)
    w = rng.standard_normal((n, n, n))
    k = np.fft.fftfreq(n) * 2 * np.pi
    kz, ky, kx = np.meshgrid(k, k, k, indexing="ij")
    g = np.exp(-0.5 * sigma ** 2 * (kx ** 2 + ky ** 2 + kz ** 2))
    f = np.real(np.fft.ifftn(np.fft.fftn(w) * g))
    return (f / f.std() + 4.0).astype(np.float32)  # positive mean, unit spread


def image(path):
    r = vtkXMLImageDataReader(); r.SetFileName(path); r.Update()
    return vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).astype(np.float64)


def render(inp, out, *args, repeat=1):
    best = None
    for _ in range(repeat):
        t = time.time()
        p = subprocess.run([W, "render", inp, "--json", "--direction", DIRECTION, "--output", out] + list(args),
                           capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(p.stderr)
        d = json.loads(p.stdout)
        d["wall"] = time.time() - t
        d["stderr"] = p.stderr
        if best is None or d["time_s"]["frame"] < best["time_s"]["frame"]:
            best = d
    return best


data = []
n = 96 if quick else 128
for s in (1, 2, 4):
    f = os.path.join(OUT, "noise_s%d.mha" % s)
    if not os.path.exists(f):
        write_mha(f, noise(n, s))
    data.append(("noise sigma %d" % s, f, 1.0, n))
data.append(("MNI template", os.path.join(HERE, "../../Testing/Data/mni152_t1_1mm.nii.gz"), 1.0, 218))
if vdb:
    data.append(("OpenVDB fog", vdb, 0.5, 100))
data.append(("ellipsoid (sharp)", "phantom:ellipsoid:%d" % n, 1.0, n))

rows, autos = [], []
pixels = (1, 2, 4)
for name, inp, voxel, extent in data:
    for px in pixels:
        size = max(32, int(1.5 * extent / px))
        common = ["--pixel", "%g" % (px * voxel), "--size", str(size)]
        ref = os.path.join(OUT, "ref.vti")
        render(inp, ref, "--level", "0", "--step", "0.125", *common)
        R = image(ref)
        norm = np.linalg.norm(R)
        measured = {}
        for j in (0, 1, 2):
            for h in (1.0, 0.5, 2.0, 0.25):
                if quick and h in (2.0, 0.25):
                    continue
                o = os.path.join(OUT, "x.vti")
                d = render(inp, o, "--level", str(j), "--step", "%g" % h, "--model-error", *common, repeat=R_REPEAT)
                e = np.linalg.norm(image(o) - R) / norm
                measured[(j, h)] = (e, d["time_s"]["frame"])
                rows.append(dict(data=name, pixel=px, level=j, h=h, measured=e, predicted=d["predicted_error"],
                                 model=d.get("model_error", -1), frame_s=d["time_s"]["frame"]))
                print("%-18s px %d  L%d h %-5g measured %.3g predicted %.3g model %.3g" %
                      (name, px, j, h, e, d["predicted_error"], d.get("model_error", -1)), flush=True)
        for E in (1e-4, 1e-3):
            o = os.path.join(OUT, "x.vti")
            d = render(inp, o, "--level", "auto", "--error-budget", "%g" % E, *common, repeat=R_REPEAT)
            e = np.linalg.norm(image(o) - R) / norm
            ok = [(t, k) for k, (m, t) in measured.items() if m <= E]
            fastest = min(ok) if ok else None
            autos.append(dict(data=name, pixel=px, budget=E, level=d["level"], h=d["step"], measured=e,
                              predicted=d["predicted_error"], budget_met=d.get("budget_met"), frame_s=d["time_s"]["frame"],
                              fastest_meeting=None if not fastest else dict(level=fastest[1][0], h=fastest[1][1],
                                                                           frame_s=fastest[0])))
            print("  auto E %g: L%d h %g measured %.3g (%s) predicted %.3g, frame %.4f s; fastest meeting: %s" %
                  (E, d["level"], d["step"], e, "meets" if e <= E else "MISSES", d["predicted_error"],
                   d["time_s"]["frame"], fastest), flush=True)
json.dump(dict(rows=rows, autos=autos), open(os.path.join(OUT, "model_check.json"), "w"), indent=1)
ratios = [max(r["predicted"], 1e-12) / max(r["measured"], 1e-12) for r in rows if r["h"] in (1.0, 0.5)]
print("predicted/measured at h 1 and 1/2: min %.3g max %.3g; within 3x: %d of %d" %
      (min(ratios), max(ratios), sum(1 / 3 <= x <= 3 for x in ratios), len(ratios)))
miss = [a for a in autos if a["measured"] > a["budget"]]
print("--level auto: %d of %d meet the budget" % (len(autos) - len(miss), len(autos)))
