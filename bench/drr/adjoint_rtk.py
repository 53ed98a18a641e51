"""RTK's half of bench/drr/adjoint_bench.sh: Joseph forward and back projection of the same scene.

RTK's JosephBackProjectionImageFilter is the transpose of its JosephForwardProjectionImageFilter
(trilinear interpolation along the rays, one step per voxel slice); its normalisation differs
from the discrete inner products of adjoint_common.py, so the error is also given with the best
scale (and the scale). At gantry angle 0 RTK's source sits on +z: the cone beam's closed form is
the mirror image in z of ours. RTK backprojects a cone beam only between the source and the
detector, so the detector stands behind the volume (n beyond the centre), its pixels magnified
to PIXEL at the centre.

Usage: PYTHONPATH=/path/to/itk-rtk python3 adjoint_rtk.py N M REPEATS  (one JSON line per row)
"""
import json
import sys
import time

import itk
import numpy as np
from itk import RTK as rtk

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import adjoint_common as common  # noqa: E402
from rtk_image import Image, make  # noqa: E402

n, M, repeats = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])


rng = np.random.default_rng(3)
vol = rng.random((n, n, n), dtype=np.float32)
c = -0.5 * (n - 1)
y = common.image(M)
for distance in (0.0, 4.0 * n):
    g = rtk.ThreeDCircularProjectionGeometry.New()
    # Parallel rays: source-to-detector distance 0; cone beam: the detector n behind the centre.
    sdd = distance + n if distance > 0 else 0.0
    g.AddProjection(distance if distance > 0 else 1000.0, sdd, 0.0)
    dp = common.PIXEL * (sdd / distance if distance > 0 else 1.0)
    proj_origin = [-0.5 * (M - 1) * dp, -0.5 * (M - 1) * dp, 0.0]
    best_f = best_a = float('inf')
    for _ in range(repeats):
        fwd = rtk.JosephForwardProjectionImageFilter[Image, Image].New()
        fwd.SetInput(0, make((M, M, 1), [dp, dp, 1.0], proj_origin))
        fwd.SetInput(1, make((n, n, n), [1.0] * 3, [c] * 3, vol))
        fwd.SetGeometry(g)
        t0 = time.perf_counter()
        fwd.Update()
        t1 = time.perf_counter()
        back = rtk.JosephBackProjectionImageFilter[Image, Image].New()
        back.SetInput(0, make((n, n, n), [1.0] * 3, [c] * 3))
        back.SetInput(1, make((M, M, 1), [dp, dp, 1.0], proj_origin, y[np.newaxis]))
        back.SetGeometry(g)
        t2 = time.perf_counter()
        back.Update()
        t3 = time.perf_counter()
        best_f, best_a = min(best_f, t1 - t0), min(best_a, t3 - t2)
    b = itk.array_from_image(back.GetOutput()).astype(np.float64)
    ref = common.closed_form(n, distance)
    if distance > 0:
        ref = ref[::-1]
    e, es, scale = common.errors(b, ref)
    print(json.dumps({'method': 'RTK Joseph', 'n': n, 'M': M, 'cone': distance > 0, 'forward_s': best_f, 'adjoint_s': best_a,
                      'error': e, 'error_scaled': es, 'scale': scale}))
    sys.stdout.flush()
