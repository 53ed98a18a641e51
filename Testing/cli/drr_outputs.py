# Output files of `wsplat render` by extension (issue 27): .mha/.mhd/.nii/.nii.gz/.tif/.tiff hold the
# .vti's float32 line integrals with the screen's geometry; --transmission writes I0 exp(-p);
# .png is 8-bit or 16-bit with --window/--invert; misuse is refused with exit 2.
# Usage: drr_outputs.py path/to/wsplat TMPDIR
import json, subprocess, sys
import numpy as np
import vtk
from vtk.util import numpy_support as ns

W, T = sys.argv[1], sys.argv[2]
base = [W, 'render', 'phantom:blobs:40', '--size', '48', '--angles', '0.3,0.5']


def run(*args, code=0):
    p = subprocess.run(base + list(args), capture_output=True, text=True)
    assert p.returncode == code, (args, p.returncode, p.stderr)
    return p


def read(path, reader):
    reader.SetFileName(path)
    reader.Update()
    o = reader.GetOutput()
    d = o.GetDimensions()
    return ns.vtk_to_numpy(o.GetPointData().GetScalars()).astype(np.float64).reshape(d[1], d[0]), o


d = json.loads(run('--json', '--output', T + '/o.vti').stdout)
assert d['units'] == 'input' and d['output_values'] == 'line_integral', d
ref, rim = read(T + '/o.vti', vtk.vtkXMLImageDataReader())
P = d['pixel']
assert abs(rim.GetSpacing()[0] - P) < 1e-8 * P and abs(rim.GetOrigin()[0] + 0.5 * 47 * P) < 1e-8 * P
for ext, reader, origin in [('mha', vtk.vtkMetaImageReader(), True), ('mhd', vtk.vtkMetaImageReader(), True),
                            ('nii', vtk.vtkNIFTIImageReader(), False), ('nii.gz', vtk.vtkNIFTIImageReader(), False)]:
    run('--output', T + '/o.' + ext)
    v, o = read(T + '/o.' + ext, reader)
    e = np.abs(v - ref).max() / np.abs(ref).max()
    assert e <= 1e-6, (ext, e)
    assert abs(o.GetSpacing()[0] - P) < 1e-6 * P and abs(o.GetSpacing()[1] - P) < 1e-6 * P, (ext, o.GetSpacing())
    if origin:
        assert abs(o.GetOrigin()[0] + 0.5 * 47 * P) < 1e-6 * P, (ext, o.GetOrigin())
    else:  # NIfTI: the origin is the qform's offset
        h = reader.GetNIFTIHeader()
        assert abs(h.GetQOffsetX() + 0.5 * 47 * P) < 1e-5 * P and abs(h.GetQOffsetY() + 0.5 * 47 * P) < 1e-5 * P
    print(ext, 'equal to the .vti (max %.1e), geometry kept' % e)
for ext in ('tif', 'tiff'):
    run('--output', T + '/o.' + ext)
    # VTK's TIFF reader returns the file's rows as stored, top (screen +y) first, as images are.
    v, o = read(T + '/o.' + ext, vtk.vtkTIFFReader())
    e = np.abs(v[::-1] - ref).max() / np.abs(ref).max()
    assert o.GetPointData().GetScalars().GetDataType() == vtk.VTK_FLOAT and e <= 1e-6, (ext, e)
    assert abs(o.GetSpacing()[0] - P) < 1e-6 * P, o.GetSpacing()
    print(ext, 'float32 equal to the .vti (max %.1e), pixel size kept' % e)
# --transmission: I0 exp(-p)
d = json.loads(run('--json', '--transmission', '--i0', '1000', '--output', T + '/t.mha').stdout)
assert d['output_values'] == 'transmission' and d['i0'] == 1000, d
t, _ = read(T + '/t.mha', vtk.vtkMetaImageReader())
want = 1000 * np.exp(-ref)
e = np.abs(t - want).max() / 1000
print('transmission: max error %.1e of I0' % e)
assert e < 1e-6, e
# PNG: 8 and 16 bits, the window and its inversion
run('--output', T + '/p8.png')
run('--png-bits', '16', '--output', T + '/p16.png')
run('--png-bits', '16', '--window', '2,10', '--invert', '--output', T + '/w16.png')
p8 = read(T + '/p8.png', vtk.vtkPNGReader())[0]
p16 = read(T + '/p16.png', vtk.vtkPNGReader())[0]
w16 = read(T + '/w16.png', vtk.vtkPNGReader())[0]
top = ref.max()
assert np.abs(p8 - np.round(255 * np.clip(ref / top, 0, 1))).max() <= 1, 'png 8'
assert p16.max() == 65535 and np.abs(p16 - np.round(65535 * np.clip(ref / top, 0, 1))).max() <= 1, 'png 16'
assert np.abs(w16 - np.round(65535 * (1 - np.clip((ref - 2) / 8, 0, 1)))).max() <= 1, 'png window invert'
print('png 8/16 bits, window and invert as specified')
# misuse: exit 2 with the option's name
for args, word in [(['--png-bits', '12', '--output', T + '/x.png'], '--png-bits'),
                   (['--window', '2,10', '--output', T + '/x.vti'], '--window'),
                   (['--window', '5,1', '--output', T + '/x.png'], '--window'),
                   (['--mu-water', '0.02', '--output', T + '/x.vti'], '--mu-water'),
                   (['--i0', '5', '--output', T + '/x.vti'], '--i0'),
                   (['--output', T + '/x.jpg'], '--output')]:
    p = run(*args, code=2)
    assert word in p.stderr, (args, p.stderr)
print('misuse refused with exit 2')
print('output checks passed')
