#!/usr/bin/python3
"""Compare the scalars of two .vti images (VTK's reader, no numpy).

Usage: compare_vti.py REFERENCE OTHER [TOLERANCE]
Exit 0 when both have the same number of values, the reference is not all zero, and
max |other - reference| <= TOLERANCE * max |reference| (default 1e-6); prints the ratio.
"""
import sys

from vtkmodules.vtkIOXML import vtkXMLImageDataReader


def load(path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    scalars = reader.GetOutput().GetPointData().GetScalars()
    if scalars is None:
        return []
    return [scalars.GetValue(i) for i in range(scalars.GetNumberOfTuples())]


ref, other = load(sys.argv[1]), load(sys.argv[2])
tol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-6
peak = max((abs(x) for x in ref), default=0.0)
diff = max((abs(x - y) for x, y in zip(ref, other)), default=float("inf"))
print("max relative difference %.2e" % (diff / peak if peak else float("inf")))
sys.exit(0 if ref and len(ref) == len(other) and peak > 0 and diff <= tol * peak else 1)
