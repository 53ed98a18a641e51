#!/usr/bin/python3
"""WaveletSplat from Python: the X-ray of a Gaussian blob with vtkWaveletSplatVolumeMapper.

Run with Debian's /usr/bin/python3 (the one with VTK) and the build's Python package:
    PYTHONPATH=build/python xvfb-run -a /usr/bin/python3 Examples/Python/xray_gaussian.py [out.png]

The mapper replaces vtkSmartVolumeMapper in an ordinary VTK pipeline; its float projection
(line integrals in world units) is compared with the closed form of the blob's X-ray,
max * sqrt(2 pi) sigma * exp(-d^2 / (2 sigma^2)), d the distance of the ray from the centre.
"""
import math
import sys

import waveletsplat
from vtkmodules.vtkCommonColor import vtkNamedColors  # noqa: F401  (keeps vtkCommonColor loaded)
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkImagingSources import vtkImageGaussianSource
from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer, vtkRenderWindow,
                                         vtkVolume, vtkVolumeProperty, vtkWindowToImageFilter)

M, SIGMA, PEAK = 64, 5.0, 2.0
CENTRE = (31.5, 32.0, 30.5)

source = vtkImageGaussianSource()
source.SetWholeExtent(0, M - 1, 0, M - 1, 0, M - 1)
source.SetCenter(*CENTRE)
source.SetMaximum(PEAK)
source.SetStandardDeviation(SIGMA)

mapper = waveletsplat.vtkWaveletSplatVolumeMapper()  # was: vtkSmartVolumeMapper()
mapper.SetInputConnection(source.GetOutputPort())
colors = vtkColorTransferFunction()
colors.AddRGBPoint(0.0, 0.0, 0.0, 0.0)
colors.AddRGBPoint(1.0, 0.9, 0.95, 1.0)
prop = vtkVolumeProperty()
prop.SetColor(colors)
volume = vtkVolume()
volume.SetMapper(mapper)
volume.SetProperty(prop)

renderer = vtkRenderer()
renderer.AddVolume(volume)
window = vtkRenderWindow()
window.SetSize(128, 128)
window.SetOffScreenRendering(1)
window.AddRenderer(renderer)
camera = renderer.GetActiveCamera()
camera.SetFocalPoint(*CENTRE)
direction = (0.48, -0.36, 0.8)
camera.SetPosition(*(CENTRE[i] - 200 * direction[i] for i in range(3)))
camera.SetViewUp(0, 1, 0)
camera.ParallelProjectionOn()
camera.SetParallelScale(0.5 * M)
camera.SetClippingRange(1, 1000)
window.Render()

projection = mapper.GetLastProjection()
nx, ny, _ = projection.GetDimensions()
pixel = projection.GetSpacing()[0]
t = camera.GetDirectionOfProjection()
# Screen axes as VTK's camera has them: y = view-up made orthogonal to t, x = t cross y.
up = camera.GetViewUp()
dot = sum(up[k] * t[k] for k in range(3))
up = [up[k] - dot * t[k] for k in range(3)]
norm = math.sqrt(sum(u * u for u in up))
up = [u / norm for u in up]
x_axis = (t[1] * up[2] - t[2] * up[1], t[2] * up[0] - t[0] * up[2], t[0] * up[1] - t[1] * up[0])
num = den = 0.0
for j in range(ny):
    for i in range(nx):
        p = [CENTRE[k] + (i - 0.5 * (nx - 1)) * pixel * x_axis[k] + (j - 0.5 * (ny - 1)) * pixel * up[k]
             for k in range(3)]
        d = [p[k] - CENTRE[k] for k in range(3)]
        along = sum(d[k] * t[k] for k in range(3))
        d2 = sum((d[k] - along * t[k]) ** 2 for k in range(3))
        ref = PEAK * math.sqrt(2 * math.pi) * SIGMA * math.exp(-d2 / (2 * SIGMA * SIGMA))
        err = projection.GetScalarComponentAsDouble(i, j, 0, 0) - ref
        num += err * err
        den += ref * ref
error = math.sqrt(num / den)
print("level %d, predicted error %.2e, relative L2 error vs closed form %.2e, %.3f s"
      % (mapper.GetLastLevel(), mapper.GetLastPredictedError(), error, mapper.GetLastFrameSeconds()))

if len(sys.argv) > 1:
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    writer = vtkPNGWriter()
    writer.SetFileName(sys.argv[1])
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()

ok = error < 1e-4 and mapper.GetLastLevel() == 0
print("%d passed, %d failed" % (1 if ok else 0, 0 if ok else 1))
sys.exit(0 if ok else 1)
