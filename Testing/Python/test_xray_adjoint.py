"""waveletsplat.xray_adjoint (issue 27): the exact adjoint of xray(..., skip=0).

- The dot-product identity |<A x, y> - <x, A^T y>| <= 1e-6 |<A x, y>| for random x, y (uniform in
  [0, 1), and signed normal ones against |A x| |y|) at levels 0 and 2, parallel and cone beam,
  oblique, with a pixel size, a grid step of 0.5, degrees 1 and 5 (Pyramid.xray_adjoint),
  anisotropic spacing and an origin.
- The kernel table's parallel views (grid steps beyond the slice grid's range, very thick slices
  seen from the side) pass the same identity; a cone beam on the kernel table is refused.
- Against a closed form: the backprojection of a smooth image along parallel rays is the volume
  y(P x) (constant along every ray), times voxel volume / pixel area for these discrete inner
  products. A Gaussian image's adjoint (128^2 pixels of half a voxel) equals it within 2.7e-3
  relative L2 eight samples inside the faces (the test asks 5e-3), its sum within 1e-4. The rest
  is the pixels' sampling of each sample's footprint: with pixels of one voxel it is 1.1 % and
  does not fall with a wider Gaussian (it ripples from sample to sample; the sum stays within
  1e-5). Within two samples of a face the interpolation's mirror boundary adds 4 %.
- xray_adjoint_sum (many views, one level transpose) equals the views' adjoints summed within
  1e-12 and passes the dot-product identity of the stacked projections.
- Bad input raises. No display is used.

Usage: PYTHONPATH=build/python /usr/bin/python3 test_xray_adjoint.py
"""
import numpy as np
import waveletsplat

rng = np.random.default_rng(11)
shape = (30, 36, 44)  # z, y, x
spacing, origin = (0.875, 1.125, 1.25), (2.0, -3.0, 1.5)
N = 64


def check(label, A, AT, x, y, tol=1e-6):
    ax, aty = A(x), AT(y)
    assert aty.shape == x.shape and aty.dtype == np.float64, (aty.shape, aty.dtype)
    lhs, rhs = float(np.dot(ax.astype(np.float64).ravel(), y.ravel())), float(np.dot(x.ravel(), aty.ravel()))
    rel = abs(lhs - rhs) / abs(lhs)
    scale = float(np.linalg.norm(ax) * np.linalg.norm(y))
    print('%-46s <Ax,y> %.9e  <x,A^T y> %.9e  rel %.1e  (of |Ax||y|: %.1e)' % (label, lhs, rhs, rel, abs(lhs - rhs) / scale))
    assert abs(lhs - rhs) <= tol * abs(lhs), (label, lhs, rhs, rel)
    return rel


views = [
    ('parallel, axis', dict(direction=(0, 0, 1), up=(0, 1, 0), pixel=0.0)),
    ('parallel, oblique, pixel 0.75', dict(direction=(0.3, 0.4, 0.87), up=(0, 1, 0), pixel=0.75)),
    ('parallel, oblique, grid step 0.5', dict(direction=(-0.6, 0.2, 0.5), up=(0, 0, 1), pixel=0.0, step=0.5)),
    ('cone beam D 120', dict(direction=(0.3, 0.4, 0.87), up=(0, 1, 0), pixel=0.0, camera_distance=120, view_angle=35)),
    ('cone beam D 80, side', dict(direction=(1, 0.2, 0.1), up=(0, 0, 1), pixel=0.0, camera_distance=80, view_angle=45)),
]
worst = 0.0
for level in (0, 2):
    for label, kw in views:
        kw = dict(kw, level=level)
        A = lambda v: waveletsplat.xray(v, spacing, size=N, origin=origin, skip=0.0, **kw)
        AT = lambda im: waveletsplat.xray_adjoint(im, shape, spacing, size=N, origin=origin, **kw)
        x = rng.random(shape)
        y = rng.random((N, N))
        worst = max(worst, check('level %d, %s' % (level, label), A, AT, x, y))
        # Signed random vectors: the identity holds to the rounding of |A x| |y|.
        xs, ys = rng.standard_normal(shape), rng.standard_normal((N, N))
        ax, aty = A(xs), AT(ys)
        d = abs(float(np.dot(ax.astype(np.float64).ravel(), ys.ravel())) - float(np.dot(xs.ravel(), aty.ravel())))
        assert d <= 1e-6 * np.linalg.norm(ax) * np.linalg.norm(ys), (label, d)
print('dot-product identity: worst relative mismatch %.1e (the test asks <= 1e-6)' % worst)

# Parallel views on the kernel table's screen-aligned grid: a grid step of 16 lattice steps, and
# slices 20 times thicker than the pixels seen from the side.
for label, sh, sp, kw in (('kernel table, grid step 16', shape, spacing, dict(direction=(0.3, 0.4, 0.87), up=(0, 1, 0), step=16)),
                          ('kernel table, slices 40x thicker', (12, 40, 40), (0.2, 0.2, 8.0), dict(direction=(1, 0.1, 0), up=(0, 0, 1)))):
    A = lambda v: waveletsplat.xray(v, sp, size=N, pixel=0.0, skip=0.0, **kw)
    AT = lambda im: waveletsplat.xray_adjoint(im, sh, sp, size=N, pixel=0.0, **kw)
    worst = max(worst, check(label, A, AT, rng.random(sh), rng.random((N, N))))

# Other spline degrees through a Pyramid (its geometry and degree).
for degree in (1, 5):
    x = rng.random(shape)
    pyr = waveletsplat.Pyramid(x, spacing, origin=origin, degree=degree)
    for level in (0, 2):
        kw = dict(direction=(0.3, 0.4, 0.87), up=(0, 1, 0), pixel=0.0, level=level)
        y = rng.random((N, N))
        check('degree %d level %d (Pyramid)' % (degree, level), lambda v: pyr.xray(size=N, skip=0.0, **kw),
              lambda im: pyr.xray_adjoint(im, **kw), x, y)
        kw['camera_distance'] = 150
        check('degree %d level %d cone (Pyramid)' % (degree, level), lambda v: pyr.xray(size=N, skip=0.0, **kw),
              lambda im: pyr.xray_adjoint(im, **kw), x, y)

# Many views at once: xray_adjoint_sum is the sum of the views' adjoints (one level transpose for
# the sum), and the adjoint of the stacked projections.
poses = [dict(direction=(0.3, 0.4, 0.87), up=(0, 1, 0)),
         dict(direction=(1, 0.2, 0.1), up=(0, 0, 1), camera_distance=120, view_angle=35),
         dict(direction=(-0.6, 0.2, 0.5), up=(0, 0, 1), pixel=0.75, size=N),
         dict(direction=(0, -1, 0.1), up=(1, 0, 0), camera_distance=90, level=2)]
for level in (0, 2):
    use = poses if level == 2 else poses[:3]
    ys = rng.random((len(use), N, N))
    total = waveletsplat.xray_adjoint_sum(ys, use, shape, spacing, level=level, origin=origin)
    assert total.shape == shape and total.dtype == np.float64
    kws = [dict(direction=p['direction'], up=p['up'], pixel=p.get('pixel', 0.0), camera_distance=p.get('camera_distance', 0),
                view_angle=p.get('view_angle', 30), level=level) for p in use]
    singles = sum(waveletsplat.xray_adjoint(ys[k], shape, spacing, size=N, origin=origin, **kw) for k, kw in enumerate(kws))
    agree = np.abs(total - singles).max() / np.abs(singles).max()
    x = rng.random(shape)
    lhs = sum(float(np.dot(waveletsplat.xray(x, spacing, size=N, origin=origin, skip=0.0, **kw).astype(np.float64).ravel(),
                           ys[k].ravel())) for k, kw in enumerate(kws))
    rel = abs(lhs - float(np.dot(x.ravel(), total.ravel()))) / abs(lhs)
    print('xray_adjoint_sum, level %d, %d views: equals the views\' adjoints summed within %.1e, dot-product identity %.1e'
          % (level, len(use), agree, rel))
    assert agree < 1e-12 and rel < 1e-6, (agree, rel)
pyr5 = waveletsplat.Pyramid(rng.random(shape), spacing, origin=origin, degree=5)
ys = rng.random((2, N, N))
total = pyr5.xray_adjoint_sum(ys, poses[:2], level=1)
singles = sum(pyr5.xray_adjoint(ys[k], p['direction'], p['up'], camera_distance=p.get('camera_distance', 0),
                                view_angle=p.get('view_angle', 30), level=1) for k, p in enumerate(poses[:2]))
assert np.abs(total - singles).max() < 1e-12 * np.abs(singles).max()
for bad_poses, bad_images, text in (
        (poses[:2], rng.random((3, N, N)), 'one dict per image'),
        ([dict(direction=(0, 0, 1))], rng.random((1, N, N)), '"direction" and "up"'),
        ([dict(direction=(0, 0, 1), up=(0, 1, 0), zoom=2)], rng.random((1, N, N)), 'unknown keys'),
        ([dict(direction=(0, 0, 1), up=(0, 1, 0), size=N + 1)], rng.random((1, N, N)), 'size'),
        ([dict(direction=(0, 0, 1), up=(0, 1, 0), level=3)], rng.random((1, N, N)), 'one level per sum'),
        (poses[:1], rng.random((N, N)), 'stack of 2D arrays')):
    try:
        waveletsplat.xray_adjoint_sum(bad_images, bad_poses, shape, spacing)
        raise AssertionError('accepted: %s' % text)
    except ValueError as err:
        assert text in str(err), err
try:
    waveletsplat.xray_adjoint_sum(rng.random((2, N, N)), [poses[0], dict(poses[1], pixel=0.5)], shape, spacing)
    raise AssertionError('accepted a cone beam with a pixel size')
except RuntimeError as err:
    assert 'View 1: PixelSize' in str(err), err
print('xray_adjoint_sum checks passed')

# Closed form: along parallel rays t, A^T y (sample k) = dV / P^2 y(P x_k) for a smooth image y.
t = np.array([0.3, 0.4, 0.87])
t /= np.linalg.norm(t)
up = np.array([0.0, 1.0, 0.0])
v = up - np.dot(up, t) * t
v /= np.linalg.norm(v)
u = np.cross(t, v)
nx, ny, nz = shape[2], shape[1], shape[0]
pixel, M = 0.5, 128
centre = np.array(origin) + 0.5 * np.array([(nx - 1) * spacing[0], (ny - 1) * spacing[1], (nz - 1) * spacing[2]])
sigma = 6.0
cols, rows = np.meshgrid(np.arange(M), np.arange(M))
su, sv = (cols - 0.5 * (M - 1)) * pixel, (rows - 0.5 * (M - 1)) * pixel
image = np.exp(-((su - 2.0) ** 2 + (sv + 1.0) ** 2) / (2 * sigma ** 2))
back = waveletsplat.xray_adjoint(image, shape, spacing, tuple(t), tuple(up), M, pixel, origin=origin)
zz, yy, xx = np.meshgrid(*[np.arange(n) for n in shape], indexing='ij')
pos = np.stack([origin[0] + xx * spacing[0], origin[1] + yy * spacing[1], origin[2] + zz * spacing[2]], -1) - centre
pu, pv = pos @ u, pos @ v
closed = np.exp(-((pu - 2.0) ** 2 + (pv + 1.0) ** 2) / (2 * sigma ** 2)) * spacing[0] * spacing[1] * spacing[2] / pixel ** 2
inner = (slice(8, -8),) * 3  # away from the faces, where the interpolation's boundary shows
err = np.linalg.norm(back[inner] - closed[inner]) / np.linalg.norm(closed[inner])
ratio = back[inner].sum() / closed[inner].sum()
print('Gaussian image (sigma %.0f) backprojected: relative L2 error %.2e against y(P x) dV / P^2, sum ratio %.6f'
      % (sigma, err, ratio))
assert err < 5e-3 and abs(ratio - 1) < 1e-4, (err, ratio)

# The returned array owns its VTK buffer: it survives its filter and later calls unchanged.
import gc
kept = back.copy()
for _ in range(3):
    waveletsplat.xray_adjoint(rng.random((M, M)), shape, spacing, tuple(t), tuple(up), M, pixel, origin=origin)
    gc.collect()
assert np.array_equal(back, kept)
print('the result outlives its filter')

# Bad input.
for bad, kind in ((np.zeros((4, 5)), ValueError), (np.zeros((4, 4, 4)), ValueError),
                  (np.full((8, 8), np.nan), ValueError), (np.zeros((8, 8), complex), TypeError)):
    try:
        waveletsplat.xray_adjoint(bad, shape, spacing, (0, 0, 1), (0, 1, 0), bad.shape[0], 0.0)
        raise AssertionError('accepted %s' % (bad.shape,))
    except kind:
        pass
try:
    waveletsplat.xray_adjoint(np.zeros((8, 8)), shape, spacing, (0, 0, 1), (0, 1, 0), 8, 0.0, level=40)
    raise AssertionError('accepted level 40')
except RuntimeError as err:
    assert 'does not exist' in str(err), err
try:
    waveletsplat.xray_adjoint(np.zeros((8, 8)), (24, 48, 48), (0.2, 0.2, 8.0), (1, 0, 0), (0, 0, 1), 8, 0.0,
                              camera_distance=300)
    raise AssertionError('accepted a cone beam on the kernel table')
except RuntimeError as err:
    assert 'perspective slice grid' in str(err), err
print('bad input raises')
print('xray_adjoint checks passed')
