#!/usr/bin/python3
"""CLI.view_snapshot: `wsplat view INPUT --snapshot OUT.png` exits 0, writes a PNG of the window's
size, and its pixels follow the X-ray of the same view rendered by `wsplat render` (Spearman rank
correlation over the pixels the volume covers; the display maps the line integral monotonically
to gray). Needs X (xvfb-run) and Debian's /usr/bin/python3 with VTK.

usage: check_snapshot.py path/to/wsplat OUTDIR
"""
import os, subprocess, sys

import vtk

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rankcorr import spearman  # noqa: E402

def main():
    wsplat, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    size, inp = 200, "phantom:blobs:48"
    snap, ref = os.path.join(out, "view_snapshot.png"), os.path.join(out, "view_reference.vti")
    if os.path.exists(snap):
        os.remove(snap)
    r = subprocess.run([wsplat, "view", inp, "--size", str(size), "--snapshot", snap], capture_output=True, text=True)
    print(r.stdout + r.stderr)
    assert r.returncode == 0, "wsplat view exited %d" % r.returncode
    assert "still: level 0" in r.stdout, "the still frame renders level 0"
    cam = [l.split() for l in r.stdout.splitlines() if l.startswith("camera:")]
    assert cam, "the camera line is printed"
    c = cam[0]
    direction, up, pixel = c[2], c[4], c[6]
    subprocess.run([wsplat, "render", inp, "--size", str(size), "--direction", direction, "--up", up, "--pixel", pixel,
                    "--output", ref], check=True, capture_output=True)
    pr = vtk.vtkPNGReader()
    pr.SetFileName(snap)
    pr.Update()
    img = pr.GetOutput()
    dims = img.GetDimensions()
    assert dims[0] == size and dims[1] == size, dims
    s = img.GetPointData().GetScalars()
    gray = [sum(s.GetComponent(i, k) for k in range(3)) for i in range(s.GetNumberOfTuples())]
    xr = vtk.vtkXMLImageDataReader()
    xr.SetFileName(ref)
    xr.Update()
    a = xr.GetOutput().GetPointData().GetScalars()
    x = [a.GetValue(i) for i in range(a.GetNumberOfTuples())]
    peak = max(x)
    keep = [i for i in range(len(x)) if x[i] > 0.02 * peak]
    assert len(keep) > 0.01 * len(x), "the volume covers a part of the window"
    rho = spearman([gray[i] for i in keep], [x[i] for i in keep])
    print("snapshot against wsplat render: Spearman %.4f over %d pixels" % (rho, len(keep)))
    assert rho > 0.98, rho
    # --error-budget: the still frame is the budget's choice (a coarser level for a loose budget),
    # and it still shows the same X-ray.
    r2 = subprocess.run([wsplat, "view", inp, "--size", str(size), "--snapshot", snap, "--error-budget", "0.03"],
                        capture_output=True, text=True)
    print(r2.stdout + r2.stderr)
    still = [l for l in r2.stdout.splitlines() if l.startswith("still: level")]
    assert r2.returncode == 0 and still and int(still[0].split()[2].rstrip(",")) >= 1, still
    pr.Modified()
    pr.Update()
    s2 = pr.GetOutput().GetPointData().GetScalars()
    gray2 = [sum(s2.GetComponent(i, k) for k in range(3)) for i in range(s2.GetNumberOfTuples())]
    rho2 = spearman([gray2[i] for i in keep], [x[i] for i in keep])
    print("budget 0.03 snapshot against wsplat render: Spearman %.4f" % rho2)
    assert rho2 > 0.95, rho2
    print("1 passed")

main()
