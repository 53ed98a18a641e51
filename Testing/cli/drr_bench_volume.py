# wsplat bench --input (issue 38): a small anisotropic CT-like volume in Hounsfield units (slices 3x
# thicker than the in-plane voxels, air at -1000, a body, a thin table) in two views of a cone
# beam. Checks the table it writes: every configuration's error against the independent reference
# (bench/peers/spline_quadrature.py, the spline interpolant's X-ray by quadrature) is small at
# level 0 and grows with the level, and --level auto meets its budgets. Then the same volume as
# attenuation (values as read, no --hu) in one view: the bench's renders must not pass --mu-water,
# which wsplat render refuses without --hu.
# Usage: drr_bench_volume.py path/to/wsplat TMPDIR
import csv, os, subprocess, sys
import numpy as np
import vtk
from vtk.util import numpy_support as ns
W, T = sys.argv[1], sys.argv[2]
shape = (16, 40, 40)  # z, y, x
spacing = (0.8, 0.8, 2.4)
z, y, x = np.meshgrid(*[np.arange(n) for n in shape], indexing='ij')
X, Y, Z = spacing[0] * (x - 19.5), spacing[1] * (y - 19.5), spacing[2] * (z - 7.5)
body = np.exp(-(X ** 2 + (1.3 * Y) ** 2) / 180.0 - Z ** 2 / 400.0)
hu = -1000.0 + 1100.0 * body + 400.0 * ((z == 3) & (np.abs(X) < 12) & (np.abs(Y) < 12))
im = vtk.vtkImageData(); im.SetDimensions(shape[2], shape[1], shape[0]); im.SetSpacing(spacing); im.SetOrigin(-5.0, 2.0, 1.0)
arr = ns.numpy_to_vtk(hu.astype(np.float32).ravel(), deep=1); arr.SetName('HU'); im.GetPointData().SetScalars(arr)
w = vtk.vtkMetaImageWriter(); w.SetFileName(T + '/ct.mha'); w.SetInputData(im); w.SetCompression(False); w.Write()
p = subprocess.run([W, 'bench', '--input', T + '/ct.mha', '--hu', '--cone-beam', '2', '--views', 'ap,lateral', '--screen', '64',
                    '--repeats', '1', '--pixels', '400', '--output', T + '/bench'], capture_output=True, text=True,
                   env=dict(os.environ, WSPLAT_BENCH_ROUNDS='1'))
assert p.returncode == 0, p.stdout + p.stderr
rows = list(csv.DictReader(open(T + '/bench/volume_bench.csv')))
budgets = list(csv.DictReader(open(T + '/bench/volume_bench_budget.csv')))
checks = 0
for view in ('ap', 'lateral'):
    ours = {r['params']: r for r in rows if r['view'] == view and r['method'] == 'wsplat'}
    assert len(ours) == 8, ours.keys()
    e = lambda j, h: float(ours['level %d h %s' % (j, h)]['error'])
    print('%s: errors at h 1: %s; level 0 h 1/2: %.2e' % (view, ', '.join('%.2e' % e(j, '1') for j in range(4)), e(0, '0.5')))
    # Level 0 is the spline's X-ray: what is left is the grid's projection error (measured: h 1/2
    # 5.6e-5, h 1 2.1e-3 with the thin table's sharp edges on 64 pixels).
    assert e(0, '0.5') < 2e-4 and e(0, '1') < 5e-3, view
    assert e(0, '1') < e(1, '1') < e(2, '1') < e(3, '1'), view
    for r in ours.values():
        assert float(r['predicted_error']) > 0 and float(r['model_error']) > 0, r
    for b in (b for b in budgets if b['view'] == view):
        print('%s: budget %s: level %s h %s, error %.2e' % (view, b['budget'], b['level'], b['step'], float(b['error'])))
        assert float(b['error']) <= 1.5 * float(b['budget']), b
    checks += 1
mu = ns.numpy_to_vtk((0.02 * np.maximum(0.0, 1.0 + hu / 1000.0)).astype(np.float32).ravel(), deep=1)
im.GetPointData().SetScalars(mu)
w = vtk.vtkMetaImageWriter(); w.SetFileName(T + '/mu.mha'); w.SetInputData(im); w.SetCompression(False); w.Write()
p = subprocess.run([W, 'bench', '--input', T + '/mu.mha', '--cone-beam', '2', '--views', 'ap', '--screen', '64',
                    '--repeats', '1', '--pixels', '400', '--output', T + '/bench-mu'], capture_output=True, text=True)
assert p.returncode == 0, p.stdout + p.stderr
rows = [r for r in csv.DictReader(open(T + '/bench-mu/volume_bench.csv')) if r['method'] == 'wsplat']
e0 = float([r for r in rows if r['params'] == 'level 0 h 0.5'][0]['error'])
print('values as read: level 0 h 1/2 error %.2e' % e0)
assert len(rows) == 8 and e0 < 2e-4, rows
checks += 1
print('%d checks passed' % checks)
