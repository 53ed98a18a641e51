"""DiffDRR's half of bench/drr/adjoint_bench.sh: its Siddon X-ray and, by autograd, its adjoint.

DiffDRR (PyPI, on PyTorch's CPU) renders the rays given as source and target points in world
coordinates (DRR.render); its X-ray is linear in the density, so the gradient of <DRR(x), y> with
respect to x is the adjoint applied to y. The rays are those of adjoint_common.py: parallel ones
from z = -2n to z = +2n, or the cone beam from (0, 0, -D) through the pixels of the focal plane
z = 0, continued to z = n. The volume is the piecewise-constant voxel model of Siddon's
algorithm, so the closed form is the same (the footprint of a voxel is its cube's).

Usage: PYTHONPATH=/path/to/diffdrr python3 adjoint_diffdrr.py N M REPEATS  (one JSON line per row)
"""
import json
import sys
import time

import numpy as np
import torch
from diffdrr.drr import DRR
from torchio import ScalarImage, Subject

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import adjoint_common as common  # noqa: E402

n, M, repeats = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
rng = np.random.default_rng(3)
vol = rng.random((n, n, n), dtype=np.float32)  # [z, y, x]
c = -0.5 * (n - 1)
affine = np.diag([1.0, 1.0, 1.0, 1.0])
affine[:3, 3] = c
tensor = torch.from_numpy(np.ascontiguousarray(vol.transpose(2, 1, 0)))[None]  # torchio: (C, x, y, z)
subject = Subject(volume=ScalarImage(tensor=tensor, affine=affine), density=ScalarImage(tensor=tensor, affine=affine),
                  mask=None, orientation=None, reorient=torch.eye(4), fiducials=None)
drr = DRR(subject, sdd=1000.0, height=M, delx=1.0)
y = torch.from_numpy(common.image(M).astype(np.float32))
P = common.PIXEL
cols, rows = np.meshgrid(np.arange(M), np.arange(M))
u, v = (cols - 0.5 * (M - 1)) * P, (rows - 0.5 * (M - 1)) * P
for distance in (0.0, 4.0 * n):
    if distance > 0:
        far = (distance + n) / distance
        target = np.stack([u * far, v * far, np.full(u.shape, float(n))], -1).reshape(1, -1, 3)
        source = np.array([[[0.0, 0.0, -distance]]])
    else:
        target = np.stack([u, v, np.full(u.shape, 2.0 * n)], -1).reshape(1, -1, 3)
        source = np.stack([u, v, np.full(u.shape, -2.0 * n)], -1).reshape(1, -1, 3)
    source = torch.as_tensor(source, dtype=torch.float32)
    target = torch.as_tensor(target, dtype=torch.float32)
    density = torch.from_numpy(np.ascontiguousarray(vol.transpose(2, 1, 0)))
    best_f = best_a = float('inf')
    for _ in range(repeats):
        x = density.clone().requires_grad_(True)
        t0 = time.perf_counter()
        img = drr.render(x, source, target).reshape(M, M)
        t1 = time.perf_counter()
        (img * y).sum().backward()
        t2 = time.perf_counter()
        best_f, best_a = min(best_f, t1 - t0), min(best_a, t2 - t1)
    b = x.grad.numpy().transpose(2, 1, 0).astype(np.float64)  # back to [z, y, x]
    e, es, scale = common.errors(b, common.closed_form(n, distance))
    print(json.dumps({'method': 'DiffDRR Siddon (autograd)', 'n': n, 'M': M, 'cone': distance > 0, 'forward_s': best_f,
                      'adjoint_s': best_a, 'error': e, 'error_scaled': es, 'scale': scale}))
    sys.stdout.flush()
