"""WaveletSplat's half of bench/drr/adjoint_bench.sh: xray and xray_adjoint, time and error.

Usage: PYTHONPATH=build/python /usr/bin/python3 adjoint_ours.py N M REPEATS  (one JSON line per row)
"""
import json
import sys
import time

import numpy as np
import waveletsplat

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import adjoint_common as common  # noqa: E402

n, M, repeats = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
rng = np.random.default_rng(3)
vol = rng.random((n, n, n), dtype=np.float32)
spacing, origin = (1.0, 1.0, 1.0), (-0.5 * (n - 1),) * 3
y = common.image(M)
for distance in (0.0, 4.0 * n):
    # Cone beam: the view angle of a pixel of PIXEL at the centre.
    angle = float(np.degrees(2 * np.arctan(0.5 * M * common.PIXEL / distance))) if distance > 0 else 30.0
    for level in (0, 2):
        kw = dict(direction=(0, 0, 1), up=(0, 1, 0), size=M, pixel=0.0 if distance > 0 else common.PIXEL, level=level,
                  camera_distance=distance, view_angle=angle)
        best_f = best_a = float('inf')
        for _ in range(repeats):
            t0 = time.perf_counter()
            waveletsplat.xray(vol, spacing, origin=origin, skip=0.0, **kw)
            t1 = time.perf_counter()
            b = waveletsplat.xray_adjoint(y, vol.shape, spacing, origin=origin, **kw)
            t2 = time.perf_counter()
            best_f, best_a = min(best_f, t1 - t0), min(best_a, t2 - t1)
        e, es, scale = common.errors(b, common.closed_form(n, distance))
        print(json.dumps({'method': 'WaveletSplat level %d' % level, 'n': n, 'M': M, 'cone': distance > 0,
                          'forward_s': best_f, 'adjoint_s': best_a, 'error': e, 'error_scaled': es, 'scale': scale}))
        sys.stdout.flush()
