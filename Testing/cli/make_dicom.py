#!/usr/bin/python3
"""Write a small CT series as DICOM files (explicit VR little endian, Python standard library only).

Usage: make_dicom.py OUTDIR [--slope S] [--intercept I] [--reverse] [--oblique] [--reference FILE.vti]

The series: 24 columns x 20 rows x 16 slices, int16 stored values v, pixel spacing 0.7 (rows)
x 0.8 (columns) mm, slices 1.5 mm apart, ImagePositionPatient of slice k = (-10, 5, 30 + 1.5 k),
axial orientation 1\\0\\0\\0\\1\\0, rescale slope/intercept (default 2, -1024), so that the
physical value is slope * v + intercept. v is a Gaussian blob of height 900 plus 512 (the body)
inside an ellipse, 0 outside, so air is exactly `intercept` HU.
With --reverse the files are written in reverse slice order (a reader must sort by position).
With --oblique the rows run along (cos 30, sin 30, 0) and the columns along (0, 0, -1) (a tilted
coronal series), slice positions stepping along their cross product.
--reference writes the physical volume the series stands for as .vti with VTK's writer (x =
column, y = row, z = slice; spacing, origin and direction matrix from the header values).
"""
import math
import os
import struct
import sys

NX, NY, NZ = 24, 20, 16
PIXEL_ROW, PIXEL_COL, SLICE = 0.7, 0.8, 1.5
ORIGIN = (-10.0, 5.0, 30.0)
AXIAL = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
OBLIQUE = ((math.cos(math.pi / 6), math.sin(math.pi / 6), 0.0), (0.0, 0.0, -1.0))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def position(k, orientation):
    n = cross(*orientation)
    return tuple(ORIGIN[a] + SLICE * k * n[a] for a in range(3))


def stored_value(i, j, k):
    """Stored int16 value at column i, row j, slice k."""
    x, y, z = (i - 11.5) / 9.0, (j - 9.5) / 7.0, (k - 7.5) / 6.0
    if x * x + y * y + z * z > 1.0:
        return 0
    return int(round(512 + 900 * math.exp(-((i - 13.0) ** 2 + (j - 9.0) ** 2 + (k - 8.0) ** 2) / (2 * 3.0 ** 2))))


def element(group, elem, vr, value):
    if isinstance(value, str):
        data = value.encode("ascii")
        if len(data) % 2:
            data += b"\0" if vr == "UI" else b" "
    else:
        data = value
    head = struct.pack("<HH", group, elem) + vr.encode("ascii")
    if vr in ("OB", "OW", "OF", "SQ", "UT", "UN"):
        return head + b"\0\0" + struct.pack("<I", len(data)) + data
    return head + struct.pack("<H", len(data)) + data


def us(v):
    return struct.pack("<H", v)


def ds(*values):
    return "\\".join("%.6g" % v for v in values)


def write_slice(path, k, slope, intercept, orientation):
    uid = "1.2.826.0.1.3680043.2.1125.%d" % (1000 + k)
    meta = (element(0x0002, 0x0001, "OB", b"\0\1") + element(0x0002, 0x0002, "UI", "1.2.840.10008.5.1.4.1.1.2") +
            element(0x0002, 0x0003, "UI", uid) + element(0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1"))
    meta = element(0x0002, 0x0000, "UL", struct.pack("<I", len(meta))) + meta
    pixels = struct.pack("<%dh" % (NX * NY), *[stored_value(i, j, k) for j in range(NY) for i in range(NX)])
    ipp = position(k, orientation)
    n = cross(*orientation)
    location = sum(ipp[a] * n[a] for a in range(3))
    body = b"".join([
        element(0x0008, 0x0016, "UI", "1.2.840.10008.5.1.4.1.1.2"),
        element(0x0008, 0x0018, "UI", uid),
        element(0x0008, 0x0060, "CS", "CT"),
        element(0x0010, 0x0010, "PN", "PHANTOM^TEST"),
        element(0x0018, 0x0050, "DS", ds(SLICE)),
        element(0x0018, 0x0088, "DS", ds(SLICE)),
        element(0x0020, 0x000D, "UI", "1.2.826.0.1.3680043.2.1125.1"),
        element(0x0020, 0x000E, "UI", "1.2.826.0.1.3680043.2.1125.2"),
        element(0x0020, 0x0013, "IS", str(k + 1)),
        element(0x0020, 0x0032, "DS", ds(*ipp)),
        element(0x0020, 0x0037, "DS", ds(*(orientation[0] + orientation[1]))),
        element(0x0020, 0x1041, "DS", ds(location)),
        element(0x0028, 0x0002, "US", us(1)),
        element(0x0028, 0x0004, "CS", "MONOCHROME2"),
        element(0x0028, 0x0010, "US", us(NY)),
        element(0x0028, 0x0011, "US", us(NX)),
        element(0x0028, 0x0030, "DS", ds(PIXEL_ROW, PIXEL_COL)),
        element(0x0028, 0x0100, "US", us(16)),
        element(0x0028, 0x0101, "US", us(16)),
        element(0x0028, 0x0102, "US", us(15)),
        element(0x0028, 0x0103, "US", us(1)),
        element(0x0028, 0x1052, "DS", ds(intercept)),
        element(0x0028, 0x1053, "DS", ds(slope)),
        element(0x7FE0, 0x0010, "OW", pixels),
    ])
    with open(path, "wb") as f:
        f.write(b"\0" * 128 + b"DICM" + meta + body)


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    out = args[0]
    slope = float(args[args.index("--slope") + 1]) if "--slope" in args else 2.0
    intercept = float(args[args.index("--intercept") + 1]) if "--intercept" in args else -1024.0
    os.makedirs(out, exist_ok=True)
    orientation = OBLIQUE if "--oblique" in args else AXIAL
    order = range(NZ - 1, -1, -1) if "--reverse" in args else range(NZ)
    for n, k in enumerate(order):
        write_slice(os.path.join(out, "IM%04d.dcm" % n), k, slope, intercept, orientation)
    if "--reference" in args:
        write_reference(args[args.index("--reference") + 1], slope, intercept, orientation)


def write_reference(path, slope, intercept, orientation):
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
    from vtkmodules.util.vtkConstants import VTK_FLOAT
    img = vtkImageData()
    img.SetDimensions(NX, NY, NZ)
    img.SetSpacing(PIXEL_COL, PIXEL_ROW, SLICE)
    img.SetOrigin(*ORIGIN)
    columns = (orientation[0], orientation[1], cross(*orientation))
    img.SetDirectionMatrix([columns[c][r] for r in range(3) for c in range(3)])
    img.AllocateScalars(VTK_FLOAT, 1)
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                img.SetScalarComponentFromDouble(i, j, k, 0, slope * stored_value(i, j, k) + intercept)
    w = vtkXMLImageDataWriter()
    w.SetFileName(path)
    w.SetInputData(img)
    w.Write()


if __name__ == "__main__":
    main()
