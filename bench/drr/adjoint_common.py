"""The scene of bench/drr/adjoint_bench.sh, shared by its WaveletSplat and RTK halves.

A unit-spacing n^3 volume centred at the origin and one M x M image of a Gaussian (sigma_u 10,
sigma_v 14 world units, centred) seen along z (parallel rays, or a cone beam from distance D),
pixels of PIXEL = 0.8 at the centre (so that the rays miss the voxel centres: interpolation is
needed). The closed form of the backprojection with the discrete inner products
(sums over pixels and samples):
  parallel:  b(x) = y(P x) dV / P^2   (the image's value where the ray through x meets it)
  cone beam: b(x) = y(p(x)) dV / P^2 D^2 / (s^2 cos^3 theta)
with p(x) the focal-plane point of the ray through x, s = |x - c| and theta the ray's angle to the
axis (dx = s^2 ds dOmega and dp = D^2 dOmega / cos^3 theta on the focal plane).
"""
import numpy as np

SIGMA_U, SIGMA_V = 10.0, 14.0
PIXEL = 0.8


def image(M, pixel=PIXEL):
    """y[row, col]: row = screen v, col = screen u, centred (u = (col - (M-1)/2) pixel)."""
    cols, rows = np.meshgrid(np.arange(M), np.arange(M))
    u, v = (cols - 0.5 * (M - 1)) * pixel, (rows - 0.5 * (M - 1)) * pixel
    return np.exp(-u ** 2 / (2 * SIGMA_U ** 2) - v ** 2 / (2 * SIGMA_V ** 2))


def closed_form(n, distance=0.0, pixel=PIXEL):
    """b[z, y, x] for rays along +z (u = x, v = y up to signs the Gaussian does not see)."""
    c = 0.5 * (n - 1)
    z, y, x = np.meshgrid(*[np.arange(n) - c for _ in range(3)], indexing='ij')
    if distance <= 0:
        return np.exp(-x ** 2 / (2 * SIGMA_U ** 2) - y ** 2 / (2 * SIGMA_V ** 2)) / pixel ** 2
    depth = z + distance  # the camera at z = -distance
    u, v = x * distance / depth, y * distance / depth
    s2 = x ** 2 + y ** 2 + depth ** 2
    cos = depth / np.sqrt(s2)
    return np.exp(-u ** 2 / (2 * SIGMA_U ** 2) - v ** 2 / (2 * SIGMA_V ** 2)) * distance ** 2 / (s2 * cos ** 3) / pixel ** 2


def errors(b, ref, margin=8):
    """Relative L2 error inside the faces, as is and with the best scale, and that scale."""
    inner = (slice(margin, -margin),) * 3
    b, ref = b[inner].astype(np.float64), ref[inner]
    scale = float(np.dot(b.ravel(), ref.ravel()) / np.dot(b.ravel(), b.ravel()))
    e = float(np.linalg.norm(b - ref) / np.linalg.norm(ref))
    es = float(np.linalg.norm(scale * b - ref) / np.linalg.norm(ref))
    return e, es, scale
