# `wsplat figure2` (the paper's Figure 2: eq. (10) against the grid step h): the command exits 0,
# writes an 800 x 560 PNG that is not blank, and its plotted 1D values equal an independent
# brute-force least squares: the cubic B-spline beta^3(x - tau) projected onto the splines of
# degree n_g and step h by a dense Gram solve on a fine quadrature, the squared relative error
# averaged over the shifts tau in [0, h) (eq. (10) is that average; Blu and Unser 1999).
# Usage: check_figure2.py path/to/wsplat TMPDIR
import csv
import math
import subprocess
import sys

import numpy as np
import vtk
from vtk.util import numpy_support as ns

W, T = sys.argv[1], sys.argv[2]
p = subprocess.run([W, 'figure2', '--output', T + '/fig.png', '--csv', T + '/fig.csv'], capture_output=True, text=True)
assert p.returncode == 0, (p.returncode, p.stderr)
r = vtk.vtkPNGReader()
r.SetFileName(T + '/fig.png')
r.Update()
img = r.GetOutput()
assert img.GetDimensions()[:2] == (800, 560), img.GetDimensions()
pixels = ns.vtk_to_numpy(img.GetPointData().GetScalars())
assert pixels.std() > 10, 'the figure is blank'
rows = list(csv.DictReader(open(T + '/fig.csv')))
assert len(rows) == 29, len(rows)


def bspline(n, x):
    """The centred B-spline of degree n (its explicit sum of truncated powers)."""
    x = np.asarray(x, dtype=np.float64)
    if n == 0:
        return ((x >= -0.5) & (x < 0.5)).astype(np.float64)
    out = np.zeros_like(x)
    for k in range(n + 2):
        out += (-1) ** k * math.comb(n + 1, k) * np.maximum(x + 0.5 * (n + 1) - k, 0.0) ** n
    return out / math.factorial(n)


def least_squares_error(h, ng, shifts=16, dx=2e-3, margin=8):
    """sqrt of the mean over shifts of ||f - P f||^2 / ||f||^2, f = beta^3(. - tau), P onto step h.

    The projection onto all the grid's splines is approached by those within `margin` steps of
    f's support (the dual functions decay geometrically; 8 steps leave < 1e-4 of the error for
    n_g = 5 at h = 1.5), on a quadrature domain that holds every one of them whole."""
    reach = 2.0 + h * (margin + 0.5 * (ng + 1) + 2)
    x = np.arange(-reach, reach, dx) + 0.5 * dx
    total = 0.0
    for s in range(shifts):
        tau = h * (s + 0.5) / shifts
        f = bspline(3, x - tau)
        first = math.floor((-2.0 + tau) / h - 0.5 * (ng + 1)) - margin
        last = math.ceil((2.0 + tau) / h + 0.5 * (ng + 1)) + margin
        basis = np.array([bspline(ng, x / h - l) for l in range(first, last + 1)])
        gram = basis @ basis.T * dx
        b = basis @ f * dx
        coeff = np.linalg.solve(gram, b)
        total += 1.0 - (b @ coeff) / (f @ f * dx)
    return math.sqrt(max(total / shifts, 0.0))


worst = 0.0
for row in rows[::4]:
    h = float(row['h'])
    for ng in (0, 1, 3, 5):
        ours = float(row['n=%d (1D)' % ng]) / 100
        ref = least_squares_error(h, ng)
        rel = abs(ours - ref) / ref
        worst = max(worst, rel)
        assert rel < 2e-3, (h, ng, ours, ref)
print('figure2: the 1D curves equal the brute-force least squares within %.1e relative (h in [0.2, 1.5], '
      'n_g 0, 1, 3, 5)' % worst)
print('1 passed, 0 failed')
