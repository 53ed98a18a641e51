# Writes test volumes with VTK's own writers: an int16 NIfTI with a rotated sform and a rescale
# slope beside the same physical volume as .vti (with its direction matrix), a 4D NIfTI, and a
# NRRD file beside the same volume as .vti. Usage: /usr/bin/python3 make_medical.py DIR
import sys, math
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkCommonMath import vtkMatrix4x4, vtkMatrix3x3
from vtkmodules.vtkIOImage import vtkNIFTIImageWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
from vtkmodules.util.vtkConstants import VTK_SHORT, VTK_FLOAT
t = sys.argv[1]
nx, ny, nz = 20, 16, 12
raw = vtkImageData(); raw.SetDimensions(nx, ny, nz); raw.AllocateScalars(VTK_SHORT, 1)
phys = vtkImageData(); phys.SetDimensions(nx, ny, nz); phys.AllocateScalars(VTK_FLOAT, 1)
for z in range(nz):
    for y in range(ny):
        for x in range(nx):
            v = int(600 * math.exp(-((x - 9.5) ** 2 + (y - 7.0) ** 2 + (z - 6.0) ** 2) / 18.0))
            raw.SetScalarComponentFromDouble(x, y, z, 0, v)
# sform: 90 degrees about z, spacing (0.8, 0.8, 1.5), origin (10, -5, 3)
m = vtkMatrix4x4()
rot = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
sp = [0.8, 0.8, 1.5]
org = [10.0, -5.0, 3.0]
for r in range(3):
    for c in range(3):
        m.SetElement(r, c, rot[r][c] * sp[c])
    m.SetElement(r, 3, org[r])
raw.SetSpacing(*sp)
w = vtkNIFTIImageWriter(); w.SetFileName(t + "/ct.nii.gz"); w.SetInputData(raw); w.SetSFormMatrix(m); w.SetQFormMatrix(m)
w.SetRescaleSlope(2.0); w.SetRescaleIntercept(0.0); w.Write()
d = vtkMatrix3x3()
for r in range(3):
    for c in range(3):
        d.SetElement(r, c, rot[r][c])
phys.SetSpacing(*sp); phys.SetOrigin(*org); phys.SetDirectionMatrix(d)
# the same physical values: 2 v (slope 2, intercept 0)
for z in range(nz):
    for y in range(ny):
        for x in range(nx):
            phys.SetScalarComponentFromDouble(x, y, z, 0, 2.0 * raw.GetScalarComponentAsDouble(x, y, z, 0))
xw = vtkXMLImageDataWriter(); xw.SetFileName(t + "/ct.vti"); xw.SetInputData(phys); xw.Write()
# A 4D NIfTI (3 volumes).
four = vtkImageData(); four.SetDimensions(6, 5, 4); four.AllocateScalars(VTK_FLOAT, 3)
w2 = vtkNIFTIImageWriter(); w2.SetFileName(t + "/fmri.nii"); w2.SetInputData(four); w2.Write()
# NRRD text header + raw little-endian float data, and the same volume as .vti.
import struct
n = 10
vals = [math.exp(-((i % n - 4.5) ** 2 + ((i // n) % n - 4.0) ** 2 + (i // (n * n) - 5.0) ** 2) / 8.0) for i in range(n ** 3)]
hdr = "NRRD0004\ntype: float\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1\nendian: little\nencoding: raw\n\n" % (n, n, n)
open(t + "/vol.nrrd", "wb").write(hdr.encode() + struct.pack("<%df" % len(vals), *vals))
v = vtkImageData(); v.SetDimensions(n, n, n); v.AllocateScalars(VTK_FLOAT, 1)
for i, x in enumerate(vals):
    v.GetPointData().GetScalars().SetValue(i, x)
xw2 = vtkXMLImageDataWriter(); xw2.SetFileName(t + "/vol.vti"); xw2.SetInputData(v); xw2.Write()
