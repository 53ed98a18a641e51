#!/usr/bin/env python3
"""RTK's CPU Joseph forward projector in a parallel or cone-beam geometry, for `wsplat bench`.

Usage: rtk_joseph.py VOLUME.mha OUT.mha N PIXEL CX,CY,CZ XX,XY,XZ YX,YY,YZ REPEATS|serve [D]

Projects VOLUME along the unit normal t = Y x X of the screen axes X, Y (parallel rays, RTK's
SourceToDetectorDistance = 0) onto an N x N detector of PIXEL spacing whose pixel (i, j) lies at
C + (i - (N-1)/2) PIXEL X + (j - (N-1)/2) PIXEL Y, the convention of wsplat's screens. With D > 0
the rays run from a point source at C - D t through those pixels (wsplat's --camera-distance D):
RTK's SourceToIsocenterDistance = D and, since RTK integrates from the source to the detector only,
SourceToDetectorDistance = 2 D with the detector's pixels scaled by 2 (the same rays). Prints one
JSON line: {"seconds": median frame, "first_seconds": ...}. Needs `itk-rtk` (PyPI); install it in
a virtual environment with scripts/setup-peers.sh.
"""
import json
import math
import sys
import time

import itk
from itk import RTK as rtk


def euler_zxy(rows):
    """RTK's (gantry, out-of-plane, in-plane) angles in degrees whose rotation has these rows.

    RTK builds M_R = Rz(-inplane) Rx(-outofplane) Ry(-gantry) (Geometry.md)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rows
    b = math.asin(max(-1.0, min(1.0, r21)))
    c = math.atan2(-r20, r22)
    cb, sb, cc, sc = math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    # M = R (Rx(b) Ry(c))^T; its first column gives a.
    rxry = ((cc, 0.0, sc), (sb * sc, cb, -sb * cc), (-cb * sc, sb, cb * cc))
    m00 = sum(rows[0][k] * rxry[0][k] for k in range(3))
    m10 = sum(rows[1][k] * rxry[0][k] for k in range(3))
    a = math.atan2(m10, m00)
    return -math.degrees(c), -math.degrees(b), -math.degrees(a)


def main():
    if len(sys.argv) not in (9, 10):
        sys.exit(__doc__)
    distance = float(sys.argv[9]) if len(sys.argv) == 10 else 0.0
    vol_path, out_path = sys.argv[1], sys.argv[2]
    n, pixel = int(sys.argv[3]), float(sys.argv[4])
    centre = [float(v) for v in sys.argv[5].split(",")]
    ax = [float(v) for v in sys.argv[6].split(",")]
    ay = [float(v) for v in sys.argv[7].split(",")]
    serve = sys.argv[8] == "serve"
    repeats = 1 if serve else int(sys.argv[8])
    az = [ax[1] * ay[2] - ax[2] * ay[1], ax[2] * ay[0] - ax[0] * ay[2], ax[0] * ay[1] - ax[1] * ay[0]]
    gantry, out_of_plane, in_plane = euler_zxy((ax, ay, az))

    image_type = itk.Image[itk.F, 3]
    volume = itk.imread(vol_path, itk.F)
    # The screen centre is RTK's isocentre: shift the volume by -C.
    origin = [o - c for o, c in zip(volume.GetOrigin(), centre)]
    volume.SetOrigin(origin)

    geometry = rtk.ThreeDCircularProjectionGeometry.New()
    scale = 2.0 if distance > 0 else 1.0
    if distance > 0:
        geometry.AddProjection(distance, 2.0 * distance, gantry, 0.0, 0.0, out_of_plane, in_plane)
    else:
        geometry.AddProjection(1000.0, 0.0, gantry, 0.0, 0.0, out_of_plane, in_plane)
    source = rtk.ConstantImageSource[image_type].New()
    source.SetOrigin([-0.5 * (n - 1) * pixel * scale, -0.5 * (n - 1) * pixel * scale, 0.0])
    source.SetSpacing([pixel * scale, pixel * scale, 1.0])
    source.SetSize([n, n, 1])
    source.SetConstant(0.0)
    source.Update()
    projector = rtk.JosephForwardProjectionImageFilter[image_type, image_type].New()
    projector.SetInput(0, source.GetOutput())
    projector.SetInput(1, volume)
    projector.SetGeometry(geometry)
    if serve:
        # One warm-up frame, then a frame per line read (volume_bench.py's head to head).
        projector.Update()
        print(json.dumps({"ready": True}), flush=True)
        for _ in sys.stdin:
            projector.Modified()
            t0 = time.perf_counter()
            projector.Update()
            print(json.dumps({"seconds": time.perf_counter() - t0}), flush=True)
        itk.imwrite(projector.GetOutput(), out_path)
        return
    times = []
    for _ in range(max(1, repeats) + (1 if repeats > 1 else 0)):
        projector.Modified()
        t0 = time.perf_counter()
        projector.Update()
        times.append(time.perf_counter() - t0)
    first = times[0]
    timed = sorted(times[1:] if repeats > 1 else times)
    itk.imwrite(projector.GetOutput(), out_path)
    print(json.dumps({"seconds": timed[len(timed) // 2], "first_seconds": first,
                      "angles_deg": [gantry, out_of_plane, in_plane]}))


if __name__ == "__main__":
    main()
