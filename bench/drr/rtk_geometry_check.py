#!/usr/bin/env python3
"""RTK's own geometry file against `wsplat render --rtk-geometry` and RTK's Joseph projector (issue 39).

Usage (the Python of scripts/setup-peers.sh, which has itk-rtk):
    .venv-peers/bin/python bench/drr/rtk_geometry_check.py build/bin/wsplat OUTDIR [--check]

1. itk-rtk writes a ThreeDCircularProjectionGeometry XML of 8 projections with source and detector
   offsets, out-of-plane and in-plane angles (rtk.ThreeDCircularProjectionGeometryXMLFileWriter).
2. The volume: smooth Gaussian blobs sampled on an anisotropic lattice (1.25 x 1.25 x 1.75) whose
   origin is not 0, written as a MetaImage.
3. The reference of every pixel: the blobs' closed-form line integral along the ray from RTK's source
   through the pixel, both taken from RTK's own projection matrices (geometry.GetMatrices()), never
   from wsplat.
4. RTK's JosephForwardProjectionImageFilter projects the samples onto the same detector; wsplat
   renders the XML (`--rtk-geometry`), levels 0 and 2.
Prints a table (relative L2 against the closed form, and wsplat against RTK) and the frame times;
with --check, exits 1 unless wsplat level 0 <= 3e-5 and RTK's and ours agree within RTK's own
error (<= 5e-3 on this smooth phantom).
"""
import json
import math
import os
import subprocess
import sys
import time

import itk
import numpy as np
from itk import RTK as rtk

WSPLAT, OUT = sys.argv[1], sys.argv[2]
CHECK = '--check' in sys.argv
os.makedirs(OUT, exist_ok=True)
SHAPE = (70, 100, 100)  # z, y, x
SPACING = (1.25, 1.25, 1.75)
ORIGIN = (-60.0, -58.0, -55.0)
BLOBS = [((-4.0, 3.0, 2.0), 11.0, 1.0), ((7.0, -5.0, 6.0), 9.5, 0.7), ((1.0, 9.0, -8.0), 8.5, 1.3)]
W, H, DU, DV = 160, 120, 1.1, 1.3
SID, SDD = 400.0, 600.0

# The volume.
z, y, x = np.meshgrid(*[ORIGIN[a] + SPACING[a] * np.arange(SHAPE[2 - a]) for a in (2, 1, 0)], indexing='ij')
vol = np.zeros(SHAPE)
for c, s, a in BLOBS:
    vol += a * np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) / (2 * s * s))
image = itk.image_from_array(vol.astype(np.float32))
image.SetSpacing(SPACING)
image.SetOrigin(ORIGIN)
itk.imwrite(image, OUT + '/blobs.mha')

# The geometry, written by RTK.
geometry = rtk.ThreeDCircularProjectionGeometry.New()
for k in range(8):
    # AddProjection(sid, sdd, gantry, projOffsetX, projOffsetY, outOfPlane, inPlane, sourceOffsetX, sourceOffsetY)
    geometry.AddProjection(SID, SDD, 45.0 * k + 7.5, 5.0 - k, -3.0 + 0.5 * k, (-6.0, 4.0)[k % 2], 3.0 * k - 9.0,
                           12.0 - 2.5 * k, -8.0 + 2.0 * k)
writer = rtk.ThreeDCircularProjectionGeometryXMLFileWriter.New()
writer.SetFilename(OUT + '/geometry.xml')
writer.SetObject(geometry)
writer.WriteFile()

# The closed form from RTK's matrices: world -> detector (u, v), pixel (i, j) at (u0 + i du, v0 + j dv).
u0, v0 = -0.5 * (W - 1) * DU, -0.5 * (H - 1) * DV
jj, ii = np.meshgrid(np.arange(H), np.arange(W), indexing='ij')
refs = []
for k in range(8):
    P = itk.array_from_matrix(geometry.GetMatrix(k))
    M, p4 = P[:, :3], P[:, 3]
    C = -np.linalg.solve(M, p4)
    pix = np.stack([u0 + DU * ii.ravel(), v0 + DV * jj.ravel(), np.ones(ii.size)], axis=1)
    d = np.linalg.solve(M, pix.T).T
    d /= np.linalg.norm(d, axis=1)[:, None]
    ref = np.zeros(len(d))
    for c, s, a in BLOBS:
        q = np.asarray(c) - C
        along = d @ q
        ref += a * math.sqrt(2 * math.pi) * s * np.exp(-(q @ q - along ** 2) / (2 * s * s))
    refs.append(ref.reshape(H, W))

# RTK's Joseph projector on the same detector.
ImageType = itk.Image[itk.F, 3]
source = rtk.ConstantImageSource[ImageType].New()
source.SetOrigin([u0, v0, 0.0])
source.SetSpacing([DU, DV, 1.0])
source.SetSize([W, H, 8])
source.SetConstant(0.0)
joseph = rtk.JosephForwardProjectionImageFilter[ImageType, ImageType].New()
joseph.SetInput(0, source.GetOutput())
joseph.SetInput(1, itk.imread(OUT + '/blobs.mha', itk.F))
joseph.SetGeometry(geometry)
t0 = time.perf_counter()
joseph.Update()
rtk_seconds = (time.perf_counter() - t0) / 8
rtk_images = itk.array_from_image(joseph.GetOutput()).astype(np.float64)


def rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def wsplat(level):
    out = OUT + '/ours_L%d_%%d.mha' % level
    p = subprocess.run([WSPLAT, 'render', OUT + '/blobs.mha', '--rtk-geometry', OUT + '/geometry.xml', '--size',
                        '%d,%d' % (W, H), '--pixel', '%r,%r' % (DU, DV), '--level', str(level), '--skip-fraction', '0',
                        '--output', out, '--json'], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit('wsplat failed: ' + p.stderr)
    rep = json.loads(p.stdout)
    images = [itk.array_from_image(itk.imread(out % k, itk.F)).astype(np.float64).reshape(H, W) for k in range(8)]
    return images, rep['time_s']['frames'] / 8


rows = []
ours0, t_ours0 = wsplat(0)
ours2, t_ours2 = wsplat(2)
for k in range(8):
    rows.append((k, rel(ours0[k], refs[k]), rel(ours2[k], refs[k]), rel(rtk_images[k], refs[k]),
                 rel(ours0[k], rtk_images[k])))
print('| projection | wsplat level 0 vs closed form | level 2 | RTK Joseph vs closed form | wsplat level 0 vs RTK |')
print('|---|---|---|---|---|')
for k, e0, e2, er, eo in rows:
    print('| %d | %.2e | %.2e | %.2e | %.2e |' % (k, e0, e2, er, eo))
print('frame per projection (%d x %d, 100 x 100 x 70 volume, this machine): wsplat level 0 %.4f s, level 2 %.4f s, '
      'RTK Joseph %.4f s' % (W, H, t_ours0, t_ours2, rtk_seconds))
worst0 = max(r[1] for r in rows)
worst_rtk = max(r[3] for r in rows)
worst_pair = max(r[4] for r in rows)
ok = worst0 <= 3e-5 and worst_pair <= max(5e-3, 1.5 * worst_rtk)
print('worst: wsplat level 0 %.2e, RTK %.2e, wsplat vs RTK %.2e -> %s' % (worst0, worst_rtk, worst_pair,
                                                                        'ok' if ok else 'FAILED'))
if CHECK:
    sys.exit(0 if ok else 1)
