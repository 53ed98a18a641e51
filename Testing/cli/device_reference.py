"""The closed-form references of the device-geometry tests (issue 39): a volume of Gaussian blobs
sampled on an anisotropic lattice whose origin is not 0, its X-ray along any ray in closed form,
the textbook pinhole K [R | -R C] of a device's parameters (the CLI contract, written here, never
read from wsplat's output), and RTK's documented rotation and matrix (RTK's docs/Geometry.md).
Used by Testing/cli/drr_device.py and Testing/Python/test_xray_device.py."""
import math

import numpy as np
import vtk
from vtk.util import numpy_support as ns

SHAPE = (70, 100, 100)               # z, y, x
SPACING = np.array([1.25, 1.25, 1.75])  # x, y, z (exact in the float32 of MetaImage headers)
ORIGIN = np.array([-60.0, -58.0, -55.0])
BLOBS = [((-4.0, 3.0, 2.0), 11.0, 1.0), ((7.0, -5.0, 6.0), 9.5, 0.7), ((1.0, 9.0, -8.0), 8.5, 1.3)]
LEVEL0, LEVEL2 = 3e-5, 1e-2


def samples():
    z, y, x = np.meshgrid(*[ORIGIN[a] + SPACING[a] * np.arange(SHAPE[2 - a]) for a in (2, 1, 0)], indexing='ij')
    v = np.zeros(SHAPE)
    for c, s, a in BLOBS:
        v += a * np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) / (2 * s * s))
    return v


VOLUME = samples()


def write_volume(path):
    """The volume as a MetaImage file with its spacing and origin."""
    img = vtk.vtkImageData()
    img.SetDimensions(SHAPE[2], SHAPE[1], SHAPE[0])
    img.SetSpacing(*SPACING)
    img.SetOrigin(*ORIGIN)
    arr = ns.numpy_to_vtk(VOLUME.astype(np.float32).ravel(), deep=1)
    arr.SetName('density')
    img.GetPointData().SetScalars(arr)
    writer = vtk.vtkMetaImageWriter()
    writer.SetFileName(path)
    writer.SetInputData(img)
    writer.SetCompression(False)
    writer.Write()


BOX_CENTRE = ORIGIN + 0.5 * SPACING * (np.array(SHAPE[::-1]) - 1)


def closed_form(source, dirs):
    """Line integrals of the blobs along rays from `source` (3,) or (n, 3) along unit `dirs` (n, 3)."""
    out = np.zeros(len(dirs))
    for c, s, a in BLOBS:
        d = np.asarray(c) - source
        along = np.sum(d * dirs, axis=-1)
        perp2 = np.sum(d * d, axis=-1) - along ** 2
        out += a * math.sqrt(2 * math.pi) * s * np.exp(-perp2 / (2 * s * s))
    return out


def frame(direction, up):
    t = np.asarray(direction, float) / np.linalg.norm(direction)
    y = np.asarray(up, float) - np.dot(up, t) * t
    y /= np.linalg.norm(y)
    return t, np.cross(t, y), y


def textbook(dev):
    """P = K [R | -R C] of a device dict (the CLI's contract), and its W x H."""
    t, x, y = frame(dev['direction'], dev['up'])
    iso = np.asarray(dev.get('isocenter', BOX_CENTRE), float)
    w, h = dev.get('size', (96, 96))
    sid = dev['sid']
    sdd = dev.get('sdd', sid)
    du, dv = dev['pixel']
    i0, j0 = dev.get('pp', ((w - 1) / 2, (h - 1) / 2))
    K = np.array([[sdd / du, 0, i0], [0, sdd / dv, j0], [0, 0, 1.0]])
    R = np.array([x, y, t])
    C = iso - sid * t
    return K @ np.hstack([R, (-R @ C)[:, None]]), (w, h)


def pinhole_reference(P, wh):
    """Closed form of every pixel of a pinhole: rays from its centre through M^-1 (i, j, 1)."""
    M, p4 = P[:, :3], P[:, 3]
    Minv = np.linalg.inv(M)
    C = -Minv @ p4
    jj, ii = np.meshgrid(np.arange(wh[1]), np.arange(wh[0]), indexing='ij')
    pix = np.stack([ii.ravel(), jj.ravel(), np.ones(ii.size)], axis=1)
    d = pix @ Minv.T
    d /= np.linalg.norm(d, axis=1)[:, None]
    return closed_form(C, d).reshape(wh[1], wh[0])


def rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


# The devices: today's cone beam (the view angle's pixel at the isocentre: 2 D tan(15 deg) / H),
# each new parameter alone, and all together.
BASE = dict(direction=(0.2, -0.3, 0.93), up=(0, 1, 0), sid=300.0)
angle_pixel = 2 * 300 * math.tan(math.radians(15)) / 96
BASE['pixel'] = (angle_pixel, angle_pixel)
DEVICES = [
    ('isocentre off the centre', dict(BASE, isocenter=(6.0, -9.0, 4.0))),
    ('SDD = 1.5 SID', dict(BASE, sdd=450.0, pixel=(1.5 * angle_pixel, 1.5 * angle_pixel))),
    ('320 x 200 detector', dict(BASE, size=(320, 200), sdd=300.0, pixel=(0.45, 0.45))),
    ('du != dv', dict(BASE, sdd=300.0, pixel=(1.3, 1.6))),
    ('principal point 40, -25 off', dict(BASE, pp=(47.5 + 40, 47.5 - 25))),
    ('all together', dict(BASE, isocenter=(6.0, -9.0, 4.0), sdd=450.0, size=(320, 200), pixel=(0.6, 0.75),
                          pp=(159.5 + 40, 99.5 - 25))),
]

def rtk_rotation(g, o, q):
    """M_R = Rz(-q) Rx(-o) Ry(-g) (degrees), fixed -> rotated coordinates."""
    g, o, q = (-math.radians(v) for v in (g, o, q))
    Rz = np.array([[math.cos(q), -math.sin(q), 0], [math.sin(q), math.cos(q), 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, math.cos(o), -math.sin(o)], [0, math.sin(o), math.cos(o)]])
    Ry = np.array([[math.cos(g), 0, math.sin(g)], [0, 1, 0], [-math.sin(g), 0, math.cos(g)]])
    return Rz @ Rx @ Ry


def rtk_matrix(p):
    MR = np.eye(4)
    MR[:3, :3] = rtk_rotation(p['GantryAngle'], p['OutOfPlaneAngle'], p['InPlaneAngle'])
    sx, sy, px, py = p['SourceOffsetX'], p['SourceOffsetY'], p['ProjectionOffsetX'], p['ProjectionOffsetY']
    T1 = np.array([[1, 0, sx - px], [0, 1, sy - py], [0, 0, 1.0]])
    mag = np.array([[-p['SDD'], 0, 0, 0], [0, -p['SDD'], 0, 0], [0, 0, 1, -p['SID']]])
    T2 = np.array([[1, 0, 0, -sx], [0, 1, 0, -sy], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return T1 @ mag @ T2 @ MR


