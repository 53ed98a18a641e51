# --hu (issue 27): a phantom written in Hounsfield units renders as the closed-form X-ray of its
# attenuation (parallel, oblique, cone beam), --mu-water scales it, the HU warning fires without --hu only.
# Usage: drr_hounsfield.py path/to/wsplat TMPDIR
import json, subprocess, sys, numpy as np, vtk
from vtk.util import numpy_support as ns
W = sys.argv[1]; T = sys.argv[2]
mu_w = 0.0193
shape = (60, 64, 56)  # z, y, x
spacing = (1.0, 1.25, 0.8); origin = (3.0, -2.0, 5.0)
blobs = [((30, 40, 22), 5.0, 2.0 * mu_w), ((24, 30, 24), 4.0, 1.2 * mu_w)]  # centre (x,y,z) world offsets, sigma, peak mu
z, y, x = np.meshgrid(*[np.arange(n) for n in shape], indexing='ij')
X = origin[0] + spacing[0] * x; Y = origin[1] + spacing[1] * y; Z = origin[2] + spacing[2] * z
mu = np.zeros(shape)
for (c, s, a) in blobs:
    cw = np.array(origin) + np.array(c)
    mu += a * np.exp(-((X - cw[0])**2 + (Y - cw[1])**2 + (Z - cw[2])**2) / (2 * s * s))
hu = (1000.0 * (mu / mu_w - 1.0)).astype(np.float32)
im = vtk.vtkImageData(); im.SetDimensions(shape[2], shape[1], shape[0]); im.SetSpacing(spacing); im.SetOrigin(origin)
arr = ns.numpy_to_vtk(hu.ravel(), deep=1); arr.SetName('HU'); im.GetPointData().SetScalars(arr)
w = vtk.vtkMetaImageWriter(); w.SetFileName(T + '/hu.mha'); w.SetInputData(im); w.SetCompression(False); w.Write()
def render(*args):
    p = subprocess.run([W, 'render', T + '/hu.mha', '--json', '--size', '80'] + list(args), capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout), p.stderr
def load(f):
    r = vtk.vtkXMLImageDataReader(); r.SetFileName(f); r.Update()
    return ns.vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).astype(np.float64)
# The geometry of each view from the CLI contract (wsplat render --help), not from its JSON: the
# screen centred on the world box's centre; x = t x y, y = up made orthogonal to t (or e_u, e_v
# of eq. (2) with --angles); a cone beam's camera at centre - D t, pixel 2 D tan(15 deg) / N.
N = 80
centre = np.array(origin) + 0.5 * np.array(spacing) * (np.array(shape[::-1]) - 1)
def frame_of(direction, up):
    t = np.array(direction, float); t /= np.linalg.norm(t)
    yv = np.array(up, float) - np.dot(up, t) * t; yv /= np.linalg.norm(yv)
    return t, np.cross(t, yv), yv
def frame_of_angles(a, b):
    return (np.array([-np.cos(a) * np.cos(b), -np.sin(a) * np.cos(b), -np.sin(b)]),
            np.array([np.cos(a) * np.sin(b), np.sin(a) * np.sin(b), -np.cos(b)]), np.array([-np.sin(a), np.cos(a), 0.0]))
views = [(['--pixel', '1.1'], frame_of((0, 0, 1), (0, 1, 0)), 1.1, 0.0),
         (['--angles', '0.4,0.9', '--pixel', '1.1'], frame_of_angles(0.4, 0.9), 1.1, 0.0),
         (['--camera-distance', '300', '--direction', '0.2,0.3,0.93'], frame_of((0.2, 0.3, 0.93), (0, 1, 0)),
          2 * 300 * np.tan(np.radians(15)) / N, 300.0)]
for extra, (t, sx, sy), P, D in views:
    d, err = render('--hu', '--output', T + '/hu.vti', *extra)
    assert d['units'] == 'attenuation' and d['mu_water'] == mu_w, d
    assert 'Hounsfield' not in err, err
    img = load(T + '/hu.vti').reshape(N, N)
    jj, ii = np.meshgrid(np.arange(N), np.arange(N), indexing='ij')
    q = centre + ((ii - 0.5 * (N - 1)) * P)[..., None] * sx + ((jj - 0.5 * (N - 1)) * P)[..., None] * sy
    if D > 0:
        cam = centre - D * t; dirs = q - cam; dirs /= np.linalg.norm(dirs, axis=-1)[..., None]; base = cam
    else:
        dirs = np.broadcast_to(t, q.shape); base = q
    ref = np.zeros((N, N))
    for (cc, s, a) in blobs:
        cw = np.array(origin) + np.array(cc)
        v = cw - base
        along = np.sum(v * dirs, axis=-1)
        d2 = np.sum(v * v, axis=-1) - along**2
        ref += a * s * np.sqrt(2 * np.pi) * np.exp(-d2 / (2 * s * s))
    e = np.linalg.norm(img - ref) / np.linalg.norm(ref)
    print('hu', extra, 'relative L2 error vs closed form %.2e' % e)
    assert e < 6e-5, e  # measured 1.6e-5 to 2.1e-5
# W scales the attenuation: --mu-water 0.193 gives 10 x the image (no clamping: mu >= 0 here)
d, _ = render('--hu', '--output', T + '/hu.vti'); a = load(T + '/hu.vti')
d, _ = render('--hu', '--mu-water', '0.193', '--output', T + '/hu10.vti'); b = load(T + '/hu10.vti')
e = np.linalg.norm(b - 10 * a) / np.linalg.norm(10 * a); print('mu-water x10: %.2e' % e); assert e < 1e-6, e
# without --hu: the warning fires on HU input, and not on the attenuation itself
d, err = render('--output', T + '/raw.vti')
assert 'Hounsfield' in err and d['units'] == 'input', (err, d['units'])
mim = vtk.vtkImageData(); mim.DeepCopy(im); ma = ns.numpy_to_vtk(mu.astype(np.float32).ravel(), deep=1); mim.GetPointData().SetScalars(ma)
w = vtk.vtkMetaImageWriter(); w.SetFileName(T + '/mu.mha'); w.SetInputData(mim); w.SetCompression(False); w.Write()
p = subprocess.run([W, 'render', T + '/mu.mha', '--size', '80', '--output', T + '/mu.vti'], capture_output=True, text=True)
assert p.returncode == 0 and 'Hounsfield' not in p.stderr, p.stderr
e = np.linalg.norm(load(T + '/mu.vti') - a) / np.linalg.norm(a); print('--hu equals the converted volume: %.2e' % e); assert e < 1e-6, e
print('hu checks passed')
