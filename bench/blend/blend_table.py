"""Issue 43's comparison matrix: vtkWaveletSplatVolumeMapper's Additive and AverageIntensity
screens against vtkGPUVolumeRayCastMapper's for one volume, three opacity functions in data
units (scaled to reach 1 for AverageIntensity), ScalarOpacityUnitDistance 1 and 10 (Additive),
parallel and perspective cameras (a 30 degree view angle), printed as a Markdown table (Spearman rank and mean |difference| in gray levels
over the pixels either mapper covers).

Usage: PYTHONPATH=build/python xvfb-run -a /usr/bin/python3 bench/blend/blend_table.py VOLUME [--hu] [--size 512]
  VOLUME: .nii/.nii.gz (with --hu: its rescale applied, the functions in Hounsfield units), .vti or .mha.
"""
import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blend_compare as bc  # noqa: E402
from vtkmodules.util import numpy_support as ns  # noqa: E402
from vtkmodules.vtkIOImage import vtkMetaImageReader, vtkNIFTIImageReader  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataReader  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument('volume')
p.add_argument('--hu', action='store_true', help='apply the NIfTI rescale; transfer functions in Hounsfield units')
p.add_argument('--size', type=int, default=512)
a = p.parse_args()
if a.volume.endswith(('.nii', '.nii.gz')):
    r = vtkNIFTIImageReader()
elif a.volume.endswith('.vti'):
    r = vtkXMLImageDataReader()
else:
    r = vtkMetaImageReader()
r.SetFileName(a.volume)
r.Update()
img = r.GetOutput()
if a.hu and isinstance(r, vtkNIFTIImageReader):
    s = ns.vtk_to_numpy(img.GetPointData().GetScalars())
    hu = (s.astype(np.float64) * (r.GetRescaleSlope() or 1.0) + r.GetRescaleIntercept()).astype(np.int16)
    img.GetPointData().SetScalars(ns.numpy_to_vtk(hu, deep=1))
lo, hi = img.GetPointData().GetScalars().GetRange()
if a.hu:
    tfs = {'ramp (-1000..2000 HU)': [(-1000.0, 0.0), (2000.0, 0.05)],
           'bone window (150..450 HU)': [(150.0, 0.0), (300.0, 0.05), (450.0, 0.0)],
           'CT preset (6 points)': [(-1000.0, 0.0), (-500.0, 0.0), (-100.0, 0.005), (100.0, 0.01), (300.0, 0.03),
                                    (1500.0, 0.05)]}
else:
    w = hi - lo
    tfs = {'ramp': [(lo, 0.0), (hi, 1.0)], 'narrow window (40-60 %)': [(lo + 0.4 * w, 0.0), (lo + 0.5 * w, 1.0),
                                                                        (lo + 0.6 * w, 0.0)],
           'preset (5 points)': [(lo, 0.0), (lo + 0.2 * w, 0.05), (lo + 0.45 * w, 0.3), (lo + 0.7 * w, 0.8), (hi, 1.0)]}
print('%s: %s, range [%g, %g], %d^2' % (a.volume, 'x'.join(map(str, img.GetDimensions())), lo, hi, a.size))
print()
print('| blend | opacity | unit | camera | rank | mean abs diff | GPU mean gray | ours (s) |')
print('|---|---|---|---|---|---|---|---|')
for blend in ('additive', 'average'):
    for name, tf in tfs.items():
        if blend == 'average':  # an average of opacity x t: the function scaled to reach 1
            top = max(y for _, y in tf)
            tf = [(x, y / top) for x, y in tf]
        for unit in ((1.0, 10.0) if blend == 'additive' else (1.0,)):
            for perspective in (False, True):
                t = time.time()
                c = bc.compare(img, blend, tf, unit, perspective, a.size)
                print('| %s | %s | %g | %s | %.4f | %.2f | %.1f | %.1f |' % (
                    blend, name, unit, 'perspective' if perspective else 'parallel', c['rank'], c['mean_abs'],
                    c['ref_mean'], time.time() - t), flush=True)
