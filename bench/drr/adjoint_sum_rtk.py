"""RTK's half of bench/drr/adjoint_sum_bench.sh: Joseph backprojection of K views in one filter
(RTK's own many-view geometry), the scene of adjoint_sum_common.py (the detector behind the volume
for the cone beam, as in adjoint_rtk.py).

Usage: PYTHONPATH=/path/to/itk-rtk python3 adjoint_sum_rtk.py N M K REPEATS  (one JSON line per row)
"""
import json
import sys
import time

import itk
import numpy as np
from itk import RTK as rtk

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import adjoint_common as common  # noqa: E402
import adjoint_sum_common as scene  # noqa: E402
from rtk_image import Image, make  # noqa: E402

n, M, K, repeats = (int(a) for a in sys.argv[1:5])

c = -0.5 * (n - 1)
ys = np.repeat(common.image(M)[np.newaxis], K, axis=0)
for distance in (0.0, 4.0 * n):
    g = rtk.ThreeDCircularProjectionGeometry.New()
    sdd = distance + n if distance > 0 else 0.0
    for k in range(K):
        g.AddProjection(distance if distance > 0 else 1000.0, sdd, 360.0 * k / K)
    dp = common.PIXEL * (sdd / distance if distance > 0 else 1.0)
    proj_origin = [-0.5 * (M - 1) * dp, -0.5 * (M - 1) * dp, 0.0]
    best = float('inf')
    for _ in range(repeats):
        back = rtk.JosephBackProjectionImageFilter[Image, Image].New()
        back.SetInput(0, make((n, n, n), [1.0] * 3, [c] * 3))
        back.SetInput(1, make((M, M, K), [dp, dp, 1.0], proj_origin, ys))
        back.SetGeometry(g)
        t0 = time.perf_counter()
        back.Update()
        best = min(best, time.perf_counter() - t0)
    b = itk.array_from_image(back.GetOutput()).astype(np.float64)
    e, es, scale = common.errors(b, scene.closed_form_sum(n, K, distance))
    print(json.dumps({'method': 'RTK Joseph', 'n': n, 'M': M, 'K': K, 'cone': distance > 0, 'sum_s': best,
                      'loop_s': None, 'error': e, 'error_scaled': es, 'scale': scale, 'sum_vs_loop': None}))
    sys.stdout.flush()
