"""waveletsplat.xray and waveletsplat.Pyramid (issue 27): the NumPy X-ray equals `wsplat render`'s
image of the same volume (parallel, oblique, cone beam, level 2, a grid step, a pixel size,
anisotropic spacing and an origin), a Gaussian blob's equals its closed form, a Pyramid renders
many poses from one build, bad input raises, and another Python thread runs while an X-ray is
computed (the GIL is released). No display is used.

Usage: PYTHONPATH=build/python /usr/bin/python3 test_xray.py path/to/wsplat TMPDIR
"""
import json
import subprocess
import sys

import numpy as np
import waveletsplat
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkMetaImageWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader

W, T = sys.argv[1], sys.argv[2]
rng = np.random.default_rng(7)

# help() reaches the conventions although waveletsplat.xray (the function) shadows its module.
import pydoc  # noqa: E402
for entry in (waveletsplat.xray, waveletsplat.xray_adjoint, waveletsplat.xray_adjoint_sum, waveletsplat.Pyramid,
              waveletsplat.Pyramid.xray):
    text = pydoc.render_doc(entry, renderer=pydoc.plaintext)
    assert 'Conventions, those of `wsplat render`' in text and 'projection_matrix=P' in text, (entry, text[:300])
print('help() shows the conventions on every entry point')
shape = (30, 36, 44)  # z, y, x
spacing, origin = (0.875, 1.125, 1.25), (2.0, -3.0, 1.5)  # exact in float: MetaImage writes float spacings
z, y, x = np.meshgrid(*[np.arange(n) for n in shape], indexing='ij')
vol = (np.exp(-((x - 20) ** 2 + (y - 17) ** 2 + (z - 14) ** 2) / 40.0) + 0.05 * rng.standard_normal(shape)).astype(np.float32)

img = vtkImageData()
img.SetDimensions(shape[2], shape[1], shape[0])
img.SetSpacing(*spacing)
img.SetOrigin(*origin)
a = numpy_support.numpy_to_vtk(vol.ravel(), deep=1)
img.GetPointData().SetScalars(a)
w = vtkMetaImageWriter()
w.SetFileName(T + '/vol.mha')
w.SetInputData(img)
w.SetCompression(False)
w.Write()


def cli(args):
    p = subprocess.run([W, 'render', T + '/vol.mha', '--output', T + '/cli.vti', '--json'] + args, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    r = vtkXMLImageDataReader()
    r.SetFileName(T + '/cli.vti')
    r.Update()
    o = r.GetOutput()
    nx, ny, _ = o.GetDimensions()
    return numpy_support.vtk_to_numpy(o.GetPointData().GetScalars()).reshape(ny, nx).astype(np.float64)


cases = [
    (dict(direction=(0, 0, 1), up=(0, 1, 0), size=48, pixel=0.0), ['--size', '48']),
    (dict(direction=(0.3, -0.5, 0.81), up=(0, 1, 0), size=40, pixel=1.7, level=2),
     ['--direction', '0.3,-0.5,0.81', '--size', '40', '--pixel', '1.7', '--level', '2']),
    (dict(direction=(1, 0.2, 0.1), up=(0, 0, 1), size=50, pixel=0.0, step=0.5),
     ['--direction', '1,0.2,0.1', '--up', '0,0,1', '--size', '50', '--step', '0.5']),
    (dict(direction=(0.2, 0.3, 0.93), up=(0, 1, 0), size=48, pixel=0.0, camera_distance=150.0, view_angle=25.0),
     ['--direction', '0.2,0.3,0.93', '--size', '48', '--camera-distance', '150', '--view-angle', '25']),
]
pyr = waveletsplat.Pyramid(vol, spacing, origin)
progress = []
pyr._projector.AddObserver('ProgressEvent', lambda o, e: progress.append(o.GetProgress()))
for i, (kw, args) in enumerate(cases):
    kw = dict(kw)
    ours = waveletsplat.xray(vol, spacing, kw.pop('direction'), kw.pop('up'), kw.pop('size'), kw.pop('pixel'), origin=origin, **kw)
    ref = cli(args)
    assert ours.dtype == np.float32 and ours.shape == ref.shape, (ours.shape, ref.shape)
    e = np.linalg.norm(ours - ref) / np.linalg.norm(ref)
    print('case %d: xray vs wsplat render, relative L2 %.1e' % (i, e))
    assert e <= 1e-5, e
    kw2 = dict(cases[i][0])
    again = pyr.xray(kw2.pop('direction'), kw2.pop('up'), kw2.pop('size'), kw2.pop('pixel'), **kw2)
    assert np.array_equal(again, ours), 'Pyramid.xray differs from xray'
    if i > 0:
        assert pyr._projector.GetLastPyramidSeconds() == 0.0, 'the Pyramid rebuilt for a new pose'
assert any(0 < p < 1 for p in progress) and progress[-1] == 1.0, progress  # the pyramid's own steps
print('Pyramid: one build for every pose, the same images; the build reports progress')

# A Gaussian blob (sigma 4 voxels, unit spacing) along z: the closed form A sqrt(2 pi) sigma e^{-r^2/2 s^2}.
n, s = 48, 4.0
zz, yy, xx = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing='ij')
c = (23.0, 24.5, 22.0)  # x, y, z
blob = np.exp(-((xx - c[0]) ** 2 + (yy - c[1]) ** 2 + (zz - c[2]) ** 2) / (2 * s * s))
N, P = 64, 0.75
im = waveletsplat.xray(blob, (1, 1, 1), (0, 0, 1), (0, 1, 0), N, P)
centre = 0.5 * (n - 1)
u = (np.arange(N) - 0.5 * (N - 1)) * P
X = centre - u[None, :]  # screen x = t x v = (0,0,1) x (0,1,0) = (-1, 0, 0)
Y = centre + u[:, None]
ref = np.sqrt(2 * np.pi) * s * np.exp(-((X - c[0]) ** 2 + (Y - c[1]) ** 2) / (2 * s * s))
e = np.linalg.norm(im - ref) / np.linalg.norm(ref)
print('Gaussian blob against its closed form: relative L2 %.1e' % e)
assert e < 1e-4, e
# last_predicted_error is the error model's e(j, h) against the level-0 X-ray (issue 38): at levels
# 1-3, where the dropped details outweigh level 0's own sampling error (2.6e-5 here), within 3x of
# the error against the closed form (measured 0.99-1.01x; the per-level estimate was 5-85x above).
blob_pyramid = waveletsplat.Pyramid(blob, (1, 1, 1))
for level in (1, 2, 3):
    coarse = blob_pyramid.xray((0, 0, 1), (0, 1, 0), N, P, level=level)
    measured = np.linalg.norm(coarse - ref) / np.linalg.norm(ref)
    ratio = blob_pyramid.last_predicted_error / measured
    print('level %d: measured %.2e, last_predicted_error %.2e (ratio %.2f)'
          % (level, measured, blob_pyramid.last_predicted_error, ratio))
    assert 1 / 3 <= ratio <= 3, (level, ratio)

# hu=True integrates the attenuation of Hounsfield units, mu = mu_water (1 + HU / 1000) clamped at 0,
# the same image as the attenuation computed here (issue 43, as `wsplat render --hu`).
hu_volume = np.where(blob > 0.05, 1000.0 * (blob / 0.02 - 1.0), -1024.0).astype(np.int16)
mu = np.maximum(0.0, 0.02 * (1.0 + hu_volume.astype(np.float64) / 1000.0))
from_hu = waveletsplat.xray(hu_volume, (1, 1, 1), (0, 0, 1), (0, 1, 0), N, P, hu=True, mu_water=0.02)
from_mu = waveletsplat.xray(mu, (1, 1, 1), (0, 0, 1), (0, 1, 0), N, P)
d = np.abs(from_hu - from_mu).max() / np.abs(from_mu).max()
print('hu=True against the attenuation computed in NumPy: max difference %.1e of the maximum' % d)
assert d < 1e-5, d

# Bad input raises with a message.
for bad, kind in [(np.zeros((4, 4)), ValueError), (np.full((4, 4, 4), np.nan), ValueError),
                  (np.zeros((4, 4, 4), dtype=complex), TypeError)]:
    try:
        waveletsplat.xray(bad, (1, 1, 1), (0, 0, 1), (0, 1, 0), 8, 0.0)
        raise AssertionError('accepted %s' % (bad.shape,))
    except kind:
        pass
try:
    waveletsplat.xray(vol, (1, 1, 1), (0, 1, 0), (0, 1, 0), 8, 0.0)  # up parallel to the direction
    raise AssertionError('accepted a degenerate view')
except RuntimeError as err:
    assert 'parallel' in str(err), err
try:
    waveletsplat.xray(vol, (1, 1, 1), (0, 0, 1), (0, 1, 0), 8, 0.0, level=40)
    raise AssertionError('accepted level 40')
except RuntimeError as err:
    assert 'does not exist' in str(err), err
print('bad input raises')

# The GIL is released while the X-ray is computed: a busy Python thread keeps running meanwhile.
# No clock is asserted: the busy thread's loop count during the C++ call (the pyramid build and a
# 1024^2 X-ray) is compared with its count during a sleep of the same length (which releases the
# GIL). With the GIL held through the call (VTK 9.1's own Update) the thread runs only in the
# wrapper's Python lines, a ratio of 0.02-0.05 here; released, 0.5-0.85 (the busy thread shares the
# cores with the X-ray's threads). The pauses themselves are measured by bench/python/gil_pause.py.
import threading
import time
import waveletsplat._unlocked  # noqa: F401  (the extension is built, not the fallback)
xray_module = sys.modules['waveletsplat.xray']  # the module (the package's xray is the function)
assert xray_module._update is waveletsplat._unlocked.update, 'the GIL-releasing update is not the one used'
big2 = np.random.default_rng(4).random((160, 160, 160), dtype=np.float32)
count = [0]
stop = threading.Event()
def busy():
    while not stop.is_set():
        count[0] += 1
spinner = threading.Thread(target=busy)
spinner.start()
try:
    pyramid = waveletsplat.Pyramid(big2, (1, 1, 1))  # the array's copy (Python) outside the count
    c0, t0 = count[0], time.perf_counter()
    pyramid.xray((0.3, 0.4, 0.87), (0, 1, 0), 1024, 0.0)  # the pyramid build and the X-ray (C++)
    during, seconds = count[0] - c0, time.perf_counter() - t0
    c1 = count[0]
    time.sleep(seconds)
    asleep = count[0] - c1
finally:
    stop.set()
    spinner.join()
ratio = during / max(asleep, 1)
print('a busy thread ran %d loops during the %.2f s X-ray, %d during as long a sleep: ratio %.2f (GIL held: 0.02-0.05)'
      % (during, seconds, asleep, ratio))
assert ratio > 0.2, (during, asleep)
print('xray checks passed')
