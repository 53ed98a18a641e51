"""capture_mapper.py OUTDIR: the md5 of vtkWaveletSplatVolumeMapper's float projection and of the
window's pixels for a few scenes (the footprint level, budgets, a transformed volume, skipping),
written to OUTDIR/mapper.txt. Run it with two builds' waveletsplat packages and diff the files:
  PYTHONPATH=BUILD/python xvfb-run -a /usr/bin/python3 Testing/structure/capture_mapper.py OUTDIR
"""
import sys, hashlib, os
import numpy as np
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow, vtkVolume, vtkVolumeProperty, vtkColorTransferFunction, vtkWindowToImageFilter
from vtkmodules.util.numpy_support import vtk_to_numpy
import waveletsplat
out = sys.argv[1]; os.makedirs(out, exist_ok=True)
src = vtkRTAnalyticSource(); src.SetWholeExtent(0, 47, 0, 39, 0, 31); src.Update()
lines = []
def scene(name, setup):
    m = waveletsplat.vtkWaveletSplatVolumeMapper(); m.SetInputConnection(src.GetOutputPort())
    p = vtkVolumeProperty(); c = vtkColorTransferFunction(); c.AddRGBPoint(0, 0, 0, 0); c.AddRGBPoint(1, 1, 1, 1); p.SetColor(c)
    v = vtkVolume(); v.SetMapper(m); v.SetProperty(p)
    r = vtkRenderer(); r.AddVolume(v); w = vtkRenderWindow(); w.SetOffScreenRendering(1); w.SetSize(160, 120); w.AddRenderer(r)
    r.ResetCamera(); cam = r.GetActiveCamera(); cam.Azimuth(30); cam.Elevation(20)
    setup(m, cam, w, v)
    w.Render()
    proj = vtk_to_numpy(m.GetLastProjection().GetPointData().GetScalars())
    f = vtkWindowToImageFilter(); f.SetInput(w); f.Update()
    pix = vtk_to_numpy(f.GetOutput().GetPointData().GetScalars())
    lines.append("%s level %d proj %s pix %s" % (name, m.GetLastLevel(), hashlib.md5(proj.tobytes()).hexdigest(), hashlib.md5(pix.tobytes()).hexdigest()))
scene("perspective", lambda m, cam, w, v: None)
scene("parallel", lambda m, cam, w, v: cam.ParallelProjectionOn())
scene("level2", lambda m, cam, w, v: m.SetRequestedLevel(2))
scene("budget", lambda m, cam, w, v: m.SetErrorBudget(0.01))
scene("parallel_budget", lambda m, cam, w, v: (cam.ParallelProjectionOn(), m.SetErrorBudget(0.05)))
scene("zoomed_out", lambda m, cam, w, v: (cam.ParallelProjectionOn(), cam.SetParallelScale(200)))
def transformed(m, cam, w, v):
    v.SetScale(2, 1, 0.5); v.RotateZ(20); cam.ParallelProjectionOn()
scene("transformed", transformed)
scene("skip", lambda m, cam, w, v: m.SetSkipFraction(0.5))
open(os.path.join(out, "mapper.txt"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
