#!/usr/bin/python3
"""Compare two renders of ParaView.parallel (VTK's readers, no numpy): the screenshots by mean
absolute difference in gray levels and Spearman rank correlation over the pixels either covers,
the float X-rays by max |other - reference| / max |reference|.

Usage: compare_screens.py REFERENCE_PREFIX OTHER_PREFIX MAX_MEAN_GRAY MIN_RANK_CORRELATION MAX_RELATIVE
(PREFIX.png and PREFIX.vti); prints the three figures; exit 0 when all three bounds hold.
MAX_RELATIVE "-": the screenshots only (no .vti is read).
"""
import os
import sys

from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.vtkIOXML import vtkXMLImageDataReader

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cli"))
from rankcorr import spearman


def gray(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    s = reader.GetOutput().GetPointData().GetScalars()
    return [sum(s.GetComponent(i, k) for k in range(3)) / 3.0 for i in range(s.GetNumberOfTuples())]


def values(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    s = reader.GetOutput().GetPointData().GetScalars()
    return [s.GetValue(i) for i in range(s.GetNumberOfTuples())] if s else []


ref, other = sys.argv[1], sys.argv[2]
screens_only = sys.argv[5] == "-"
max_gray, min_rho = float(sys.argv[3]), float(sys.argv[4])
max_rel = float("inf") if screens_only else float(sys.argv[5])
a, b = gray(ref + ".png"), gray(other + ".png")
mean = sum(abs(x - y) for x, y in zip(a, b)) / len(a)
keep = [i for i in range(len(a)) if a[i] > 0 or b[i] > 0]
rho = spearman([a[i] for i in keep], [b[i] for i in keep]) if len(keep) > 1 else float("nan")
if screens_only:
    print("mean |gray difference| %.3f, Spearman %.5f over %d pixels (screens only)" % (mean, rho, len(keep)))
    ok, rel = len(a) == len(b) and len(keep) > 100, 0.0
else:
    x, y = values(ref + ".vti"), values(other + ".vti")
    peak = max((abs(v) for v in x), default=0.0)
    rel = max((abs(u - v) for u, v in zip(x, y)), default=float("inf")) / peak if peak > 0 else float("inf")
    print("mean |gray difference| %.3f, Spearman %.5f over %d pixels, float X-ray max relative difference %.2e" %
          (mean, rho, len(keep), rel))
    ok = len(a) == len(b) and len(keep) > 100 and len(x) == len(y) and len(x) > 0
sys.exit(0 if ok and mean <= max_gray and rho >= min_rho and rel <= max_rel else 1)
