"""WaveletSplat's half of bench/drr/adjoint_sum_bench.sh: the backprojection of K views, as one
Pyramid.xray_adjoint_sum (the level's transpose once) and as K xray_adjoint calls summed.

Usage: PYTHONPATH=build/python /usr/bin/python3 adjoint_sum_ours.py N M K REPEATS  (one JSON line per row)
"""
import json
import sys
import time

import numpy as np
import waveletsplat

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import adjoint_common as common  # noqa: E402
import adjoint_sum_common as scene  # noqa: E402

n, M, K, repeats = (int(a) for a in sys.argv[1:5])
spacing, origin = (1.0, 1.0, 1.0), (-0.5 * (n - 1),) * 3
pyr = waveletsplat.Pyramid(np.zeros((n, n, n), np.float32), spacing, origin)
ys = np.repeat(common.image(M)[np.newaxis], K, axis=0)
for distance in (0.0, 4.0 * n):
    angle = float(np.degrees(2 * np.arctan(0.5 * M * common.PIXEL / distance))) if distance > 0 else 30.0
    poses = [dict(direction=t, up=(0, 1, 0), pixel=0.0 if distance > 0 else common.PIXEL, camera_distance=distance,
                  view_angle=angle) for t in scene.directions(K)]
    ref = scene.closed_form_sum(n, K, distance)
    for level in (0, 2):
        best_sum = best_loop = float('inf')
        for _ in range(repeats):
            t0 = time.perf_counter()
            b = pyr.xray_adjoint_sum(ys, poses, level=level)
            t1 = time.perf_counter()
            loop = sum(pyr.xray_adjoint(ys[k], size=M, level=level, **p) for k, p in enumerate(poses))
            t2 = time.perf_counter()
            best_sum, best_loop = min(best_sum, t1 - t0), min(best_loop, t2 - t1)
        e, es, scale = common.errors(b, ref)
        agree = float(np.abs(b - loop).max() / np.abs(loop).max())
        print(json.dumps({'method': 'WaveletSplat level %d' % level, 'n': n, 'M': M, 'K': K, 'cone': distance > 0,
                          'sum_s': best_sum, 'loop_s': best_loop, 'error': e, 'error_scaled': es, 'scale': scale,
                          'sum_vs_loop': agree}))
        sys.stdout.flush()
