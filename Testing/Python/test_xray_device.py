# The geometry of real X-ray devices (issue 39) from Python: waveletsplat.xray, xray_adjoint and
# xray_adjoint_sum with isocenter, source_to_detector, size=(W, H), pixel=(du, dv),
# principal_point and projection_matrix, against the closed form of device_reference.py, and the
# adjoint's dot-product identity on each geometry.
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'cli'))
import waveletsplat  # noqa: E402
from device_reference import DEVICES, LEVEL0, ORIGIN, SHAPE, SPACING, VOLUME, pinhole_reference, rel, textbook  # noqa: E402

# Python: xray, xray_adjoint and xray_adjoint_sum with the same keywords.
pyr = waveletsplat.Pyramid(VOLUME, tuple(SPACING), origin=tuple(ORIGIN))
rng = np.random.default_rng(3)
for name, dev in DEVICES:
    P, wh = textbook(dev)
    kw = dict(camera_distance=dev['sid'], skip=0)
    if 'sdd' in dev:
        kw.update(source_to_detector=dev['sdd'], pixel=dev['pixel'])
    for key, py in (('isocenter', 'isocenter'), ('pp', 'principal_point')):
        if key in dev:
            kw[py] = dev[key]
    size = dev.get('size', 96)
    img = pyr.xray(dev['direction'], dev['up'], size, **kw)
    e = rel(img, pinhole_reference(P, wh))
    img_m = pyr.xray(None, None, wh, projection_matrix=P.ravel(), skip=0)
    em = rel(img_m, pinhole_reference(P, wh))
    # The adjoint's dot-product identity on the same geometry, and through the matrix.
    x = rng.random(SHAPE)
    y = rng.random((wh[1], wh[0]))
    kw.pop('skip')
    fx = waveletsplat.xray(x, tuple(SPACING), dev['direction'], dev['up'], size, kw.pop('pixel', 0.0),
                           origin=tuple(ORIGIN), skip=0, **kw)
    aty = waveletsplat.xray_adjoint(y, SHAPE, tuple(SPACING), dev['direction'], dev['up'], size,
                                    dev['pixel'] if 'sdd' in dev else 0.0, origin=tuple(ORIGIN), **kw)
    dot = abs(np.sum(fx * y) - np.sum(x * aty)) / (np.linalg.norm(fx) * np.linalg.norm(y))
    atm = waveletsplat.xray_adjoint(y, SHAPE, tuple(SPACING), None, None, wh, 0.0, origin=tuple(ORIGIN),
                                    projection_matrix=P.ravel())
    fm = waveletsplat.xray(x, tuple(SPACING), None, None, wh, 0.0, origin=tuple(ORIGIN), skip=0,
                           projection_matrix=P.ravel())
    dotm = abs(np.sum(fm * y) - np.sum(x * atm)) / (np.linalg.norm(fm) * np.linalg.norm(y))
    print('xray %-28s %.2e (matrix %.2e); adjoint identity %.1e (matrix %.1e)' % (name, e, em, dot, dotm))
    assert e <= LEVEL0 and em <= LEVEL0 and dot <= 1e-6 and dotm <= 1e-6, (name, e, em, dot, dotm)
# xray_adjoint_sum over device poses equals the sum of the single adjoints.
P, wh = textbook(DEVICES[-1][1])
ys = rng.random((2, wh[1], wh[0]))
poses = [dict(projection_matrix=P.ravel().tolist()),
         dict(direction=(0.3, 0.2, 0.93), up=(0, 1, 0), camera_distance=250, source_to_detector=400,
              pixel=(0.7, 0.8), isocenter=(2, 3, -1), principal_point=(150, 90))]
total = pyr.xray_adjoint_sum(ys, poses)
singles = pyr.xray_adjoint(ys[0], None, None, wh, projection_matrix=P.ravel()) + \
    pyr.xray_adjoint(ys[1], (0.3, 0.2, 0.93), (0, 1, 0), wh, (0.7, 0.8), camera_distance=250, source_to_detector=400,
                     isocenter=(2, 3, -1), principal_point=(150, 90))
agree = np.abs(total - singles).max() / np.abs(singles).max()
print('xray_adjoint_sum of device poses: the single adjoints summed within %.1e' % agree)
assert agree < 1e-12, agree
for call, word in [(lambda: pyr.xray((0, 0, 1), (0, 1, 0), (64, 0)), 'size'),
                   (lambda: pyr.xray((0, 0, 1), (0, 1, 0), 64, -1.0), 'pixel'),
                   (lambda: pyr.xray((0, 0, 1), (0, 1, 0), 64, projection_matrix=P.ravel()), 'projection_matrix'),
                   (lambda: pyr.xray(None, None, 64, projection_matrix=np.ones(11)), 'projection_matrix'),
                   (lambda: pyr.xray((0, 0, 1), (0, 1, 0), 64, isocenter=(1, 2)), 'isocenter')]:
    try:
        call()
        raise AssertionError('accepted: ' + word)
    except ValueError as err:
        assert word in str(err), err
try:
    pyr.xray(None, None, 64, projection_matrix=[1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 5])
    raise AssertionError('accepted a singular matrix')
except RuntimeError as err:
    assert 'singular' in str(err), err
print('xray device checks passed')
