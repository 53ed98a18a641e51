"""The scene of bench/drr/adjoint_sum_bench.sh: K views on a circle about the y axis.

The volume and the Gaussian image are those of adjoint_common.py; view k looks along
t_k = (sin a_k, 0, cos a_k), a_k = 360 k / K degrees, up y. The closed form of the summed
backprojection sum_k A_k^T y is the sum of each view's closed form (adjoint_common.py) in that
view's frame. K equally spaced angles on the full circle are a set closed under a_k -> -a_k and
(for even K) a_k -> 180 - a_k, so the sum does not depend on a projector's sense of rotation
or on which side of the volume its source stands.
"""
import numpy as np

import adjoint_common as common


def directions(K):
    a = np.radians(360.0 * np.arange(K) / K)
    return [(float(np.sin(t)), 0.0, float(np.cos(t))) for t in a]


def closed_form_sum(n, K, distance=0.0, pixel=common.PIXEL):
    """sum_k b_k[z, y, x]: each view's closed form with x, y, z its screen u, v and depth."""
    c = 0.5 * (n - 1)
    z, y, x = np.meshgrid(*[np.arange(n) - c for _ in range(3)], indexing='ij')
    total = np.zeros((n, n, n))
    for t in directions(K):
        t = np.array(t)
        v = np.array([0.0, 1.0, 0.0])
        u = np.cross(t, v)
        pu, pv, pt = x * u[0] + z * u[2], y, x * t[0] + z * t[2]
        if distance <= 0:
            total += np.exp(-pu ** 2 / (2 * common.SIGMA_U ** 2) - pv ** 2 / (2 * common.SIGMA_V ** 2)) / pixel ** 2
            continue
        depth = pt + distance
        uu, vv = pu * distance / depth, pv * distance / depth
        s2 = pu ** 2 + pv ** 2 + depth ** 2
        cos = depth / np.sqrt(s2)
        total += np.exp(-uu ** 2 / (2 * common.SIGMA_U ** 2) - vv ** 2 / (2 * common.SIGMA_V ** 2)) * \
            distance ** 2 / (s2 * cos ** 3) / pixel ** 2
    return total
