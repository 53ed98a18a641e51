#!/usr/bin/python3
"""Iterative reconstruction with WaveletSplat's X-ray and its exact adjoint (CGLS).

Run with Debian's /usr/bin/python3 (the one with VTK) and the build's Python package:
    PYTHONPATH=build/python /usr/bin/python3 Examples/Python/reconstruct_cgls.py [--check]

A phantom of two Gaussian blobs is seen from K parallel views on a circle; the measured
projections are the blobs' closed-form line integrals, A sqrt(2 pi) sigma exp(-d^2 / (2 sigma^2))
with d the distance of the ray from the centre, computed here without WaveletSplat. CGLS (conjugate
gradients on the normal equations A^T A x = A^T b) then reconstructs the volume's samples with
A = waveletsplat.xray(..., skip=0) for every view and A^T = waveletsplat.xray_adjoint_sum, the
sum of the views' exact adjoints. CGLS needs A^T to be the transpose of A: then the residual
|A x - b| falls at every iteration and the gradients A^T r_k of successive iterations are
orthogonal. Measured (36 views of 64^2, a 40^3 volume, 12 iterations): the residual falls to
2.8e-3 of |b|, the volume comes within 1.4e-2 (relative L2) of the phantom's samples, and the
gradients' cosines stay below 5e-8; with the adjoint of views tilted by 0.6 degrees instead, the
cosines grow to 1.7e-4 .. 6.5e-2. With --check the script asserts a falling residual, cosines
below 1e-6, a residual below 3.5e-3 and an error below 1.8e-2.
"""
import sys

import numpy as np
import waveletsplat

N, M, K, PIXEL, ITERATIONS = 40, 64, 36, 1.0, 12
BLOBS = [((4.0, -3.0, 2.0), 5.0, 1.0), ((-7.0, 5.0, -4.0), 3.0, 0.6)]  # centre (x, y, z), sigma, peak
spacing, origin = (1.0, 1.0, 1.0), (-0.5 * (N - 1),) * 3


def phantom():
    z, y, x = np.meshgrid(*[np.arange(N) + origin[0]] * 3, indexing='ij')
    return sum(a * np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) / (2 * s * s)) for c, s, a in BLOBS)


def closed_form_projection(direction):
    """The blobs' line integrals on view `direction`'s screen (centre 0, up y, col = u = t x v, row = v)."""
    t = np.asarray(direction, float) / np.linalg.norm(direction)
    v = np.array([0.0, 1.0, 0.0]) - t[1] * t
    v /= np.linalg.norm(v)
    u = np.cross(t, v)
    cols, rows = np.meshgrid(np.arange(M), np.arange(M))
    su, sv = (cols - 0.5 * (M - 1)) * PIXEL, (rows - 0.5 * (M - 1)) * PIXEL
    out = np.zeros((M, M))
    for c, s, a in BLOBS:
        cu, cv = np.dot(c, u), np.dot(c, v)
        out += a * np.sqrt(2 * np.pi) * s * np.exp(-((su - cu) ** 2 + (sv - cv) ** 2) / (2 * s * s))
    return out


angles = np.radians(np.arange(K) * 180.0 / K)
poses = [dict(direction=(float(np.sin(a)), 0.2, float(np.cos(a))), up=(0.0, 1.0, 0.0), pixel=PIXEL) for a in angles]
b = np.stack([closed_form_projection(p['direction']) for p in poses])


def A(x):
    pyr = waveletsplat.Pyramid(x, spacing, origin)
    return np.stack([pyr.xray(size=M, skip=0.0, **p).astype(np.float64) for p in poses])


def AT(y):
    return waveletsplat.xray_adjoint_sum(y, poses, x.shape, spacing, origin=origin)


truth = phantom()
x = np.zeros((N, N, N))
r = b - A(x)
s = AT(r)
p = s.copy()
gamma = float(np.vdot(s, s))
residuals, errors = [np.linalg.norm(r) / np.linalg.norm(b)], [np.linalg.norm(x - truth) / np.linalg.norm(truth)]
cosines = []  # CGLS's gradients A^T r are mutually orthogonal when A^T is A's transpose
print('iteration  |A x - b| / |b|  |x - phantom| / |phantom|  cos(A^T r_k, A^T r_k-1)')
print('%9d  %14.3e  %24.3e' % (0, residuals[0], errors[0]))
for it in range(1, ITERATIONS + 1):
    q = A(p)
    alpha = gamma / float(np.vdot(q, q))
    x += alpha * p
    r -= alpha * q
    s_previous, s = s, AT(r)
    cosines.append(abs(float(np.vdot(s, s_previous))) / np.sqrt(float(np.vdot(s, s)) * gamma))
    gamma, previous = float(np.vdot(s, s)), gamma
    p = s + (gamma / previous) * p
    residuals.append(np.linalg.norm(b - A(x)) / np.linalg.norm(b))
    errors.append(np.linalg.norm(x - truth) / np.linalg.norm(truth))
    print('%9d  %14.3e  %24.3e  %22.1e' % (it, residuals[-1], errors[-1], cosines[-1]))
    sys.stdout.flush()

if '--check' in sys.argv:
    falls = all(b2 < b1 for b1, b2 in zip(residuals, residuals[1:]))
    assert falls, ('the residual must fall at every iteration', residuals)
    assert max(cosines) < 1e-6, cosines
    assert residuals[-1] < 3.5e-3, residuals
    assert errors[-1] < 1.8e-2, errors
    print('CGLS checks passed')
