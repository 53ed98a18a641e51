#!/usr/bin/env python3
"""The independent reference of `wsplat bench --input`: the X-ray of the cubic-spline interpolant
of a volume's samples, integrated ray by ray by quadrature, on a random subset of a screen's pixels.

Nothing here uses WaveletSplat or VTK: the NIfTI or MetaImage file is parsed by this script, the
spline's coefficients come from its own recursive prefilter (whole-sample mirror boundaries,
Unser's cubic B-spline interpolation), and each ray is sampled every STEP world units (midpoint
rule) on the spline f(x) = sum_k c_k beta^3(x - k) over the N coefficients of every axis (zero
beyond them, the object of docs/method.md). For a C^2 piecewise cubic that vanishes at both
ends of the ray the rule's error is far below 1e-6 at STEP = voxel / 3.

Geometry (the `wsplat render` contract, docs/drr.md): the screen of N x N pixels of size P is
centred on the centre C of the volume's world bounding box; t is the unit --direction, y the
--up made orthogonal to t, x = t x y; pixel (i, j) lies at C + (i - (N-1)/2) P x + (j - (N-1)/2) P y.
With --camera-distance D the ray of a pixel runs from C - D t through that point, and P defaults
to 2 D tan(A/2) / N (A the view angle, 30 degrees); parallel rays run along t.

usage: spline_quadrature.py VOLUME OUT.json --direction x,y,z --up x,y,z [--camera-distance D]
       [--view-angle A] [--size N] [--pixel P] [--hu] [--mu-water W] [--pixels K] [--seed S] [--step STEP]

Writes {"pixels": [[i, j], ...], "values": [...], "seconds": ...}. Uses SciPy's map_coordinates
(on our coefficients, no prefilter) when SciPy is importable, NumPy otherwise (slower).
"""
import argparse
import gzip
import json
import math
import os
import struct
import sys
import time

import numpy as np

NIFTI_TYPES = {2: "u1", 4: "i2", 8: "i4", 16: "f4", 64: "f8", 256: "i1", 512: "u2", 768: "u4"}
META_TYPES = {"MET_UCHAR": "u1", "MET_CHAR": "i1", "MET_SHORT": "i2", "MET_USHORT": "u2", "MET_INT": "i4",
              "MET_UINT": "u4", "MET_FLOAT": "f4", "MET_DOUBLE": "f8"}


def read_nifti(path):
    """Samples (x fastest, as array[z, y, x]) and the index -> world affine (sform, else qform)."""
    raw = (gzip.open(path) if path.endswith(".gz") else open(path, "rb")).read()
    endian = "<" if struct.unpack("<i", raw[:4])[0] == 348 else ">"
    dim = struct.unpack(endian + "8h", raw[40:56])
    dtype = NIFTI_TYPES[struct.unpack(endian + "h", raw[70:72])[0]]
    pixdim = struct.unpack(endian + "8f", raw[76:108])
    offset = int(struct.unpack(endian + "f", raw[108:112])[0])
    slope, inter = struct.unpack(endian + "2f", raw[112:120])
    qcode, scode = struct.unpack(endian + "2h", raw[252:256])
    n = dim[1:4]
    data = np.frombuffer(raw, dtype=endian + dtype, count=n[0] * n[1] * n[2], offset=offset)
    data = data.reshape(n[2], n[1], n[0]).astype(np.float64)
    if slope not in (0.0, 1.0) or inter != 0.0:
        data = data * (slope if slope != 0.0 else 1.0) + inter
    if scode > 0:
        srow = np.array(struct.unpack(endian + "12f", raw[280:328]), dtype=np.float64).reshape(3, 4)
        return data, srow[:, :3], srow[:, 3]
    b, c, d, qx, qy, qz = struct.unpack(endian + "6f", raw[256:280])
    a = math.sqrt(max(0.0, 1.0 - b * b - c * c - d * d))
    rot = np.array([[a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
                    [2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)],
                    [2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b]])
    qfac = -1.0 if pixdim[0] < 0 else 1.0
    scale = np.array([pixdim[1], pixdim[2], pixdim[3] * qfac])
    if qcode == 0:
        rot = np.eye(3)
    return data, rot * scale, np.array([qx, qy, qz])


def read_meta(path):
    """A MetaImage (.mha with LOCAL data, or .mhd with a raw file beside it), uncompressed."""
    head, fields = open(path, "rb").read(), {}
    pos = 0
    while True:
        end = head.index(b"\n", pos)
        key, _, value = head[pos:end].decode().partition("=")
        fields[key.strip()] = value.strip()
        pos = end + 1
        if key.strip() == "ElementDataFile":
            break
    if fields.get("CompressedData", "False") == "True":
        sys.exit("spline_quadrature.py: compressed MetaImage is not supported")
    n = ([int(v) for v in fields["DimSize"].split()] + [1, 1])[:3]  # a 2D image: one slice
    dtype = ("<" if fields.get("BinaryDataByteOrderMSB", "False") == "False" else ">") + META_TYPES[fields["ElementType"]]
    src = fields["ElementDataFile"]
    blob = head[pos:] if src == "LOCAL" else open(os.path.join(os.path.dirname(path), src), "rb").read()
    data = np.frombuffer(blob, dtype=dtype, count=n[0] * n[1] * n[2]).reshape(n[2], n[1], n[0]).astype(np.float64)
    if int(fields.get("NDims", "3")) != 3:
        return data, None, None
    spacing = np.array([float(v) for v in fields.get("ElementSpacing", "1 1 1").split()])
    origin = np.array([float(v) for v in fields.get("Offset", fields.get("Position", "0 0 0")).split()])
    rows = np.array([float(v) for v in fields.get("TransformMatrix", "1 0 0 0 1 0 0 0 1").split()]).reshape(3, 3)
    return data, rows.T * spacing, origin  # MetaIO row a: the world direction of index axis a


def prefilter_axis(c, axis):
    """Cubic B-spline interpolation coefficients along one axis, in place (mirror boundaries)."""
    z = math.sqrt(3.0) - 2.0
    c = np.moveaxis(c, axis, 0)
    n = c.shape[0]
    if n == 1:
        return
    c *= (1.0 - z) * (1.0 - 1.0 / z)
    horizon = min(n, int(math.ceil(math.log(1e-17) / math.log(abs(z)))) + 1)
    zk = z ** np.arange(horizon)
    if horizon < n:
        c[0] = np.tensordot(zk, c[:horizon], axes=1)
    else:  # the exact mirror sum
        zn = z ** (n - 1)
        total = c[0] + zn * c[n - 1]
        z2n = zn * zn / z
        zi, zj = z, z2n
        for k in range(1, n - 1):
            total = total + (zi + zj) * c[k]
            zi, zj = zi * z, zj / z
        c[0] = total / (1.0 - zn * zn)
    for k in range(1, n):
        c[k] += z * c[k - 1]
    c[n - 1] = (z / (z * z - 1.0)) * (z * c[n - 2] + c[n - 1])
    for k in range(n - 2, -1, -1):
        c[k] = z * (c[k + 1] - c[k])


def bspline3(x):
    a = np.abs(x)
    return np.where(a < 1, 2.0 / 3.0 - a * a + 0.5 * a ** 3, np.where(a < 2, (2 - a) ** 3 / 6.0, 0.0))


def evaluate(coef, points):
    """f at index points (rows z, y, x order as coef): sum over the 4^3 nearest coefficients."""
    try:
        from scipy.ndimage import map_coordinates
        return map_coordinates(coef, points.T, order=3, mode="grid-constant", cval=0.0, prefilter=False)
    except ImportError:
        pass
    out = np.zeros(len(points))
    base = np.floor(points).astype(np.int64) - 1
    shape = np.array(coef.shape)
    for dz in range(4):
        for dy in range(4):
            for dx in range(4):
                k = base + np.array([dz, dy, dx])
                w = bspline3(points[:, 0] - k[:, 0]) * bspline3(points[:, 1] - k[:, 1]) * bspline3(points[:, 2] - k[:, 2])
                inside = np.all((k >= 0) & (k < shape), axis=1)
                kk = np.where(inside[:, None], k, 0)
                out += np.where(inside, w * coef[kk[:, 0], kk[:, 1], kk[:, 2]], 0.0)
    return out


def vec(text):
    v = np.array([float(s) for s in text.split(",")])
    if v.shape != (3,):
        sys.exit("spline_quadrature.py: expected x,y,z, got " + text)
    return v


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("volume")
    p.add_argument("output")
    p.add_argument("--direction", default="0,0,1")
    p.add_argument("--up", default="0,1,0")
    p.add_argument("--camera-distance", type=float, default=0.0)
    p.add_argument("--view-angle", type=float, default=30.0)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--pixel", type=float, default=0.0)
    p.add_argument("--hu", action="store_true")
    p.add_argument("--mu-water", type=float, default=0.0193)
    p.add_argument("--pixels", type=int, default=3000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--step", type=float, default=0.25)
    a = p.parse_args()
    start = time.perf_counter()
    name = a.volume.lower()
    data, lin, origin = read_nifti(a.volume) if name.endswith((".nii", ".nii.gz")) else read_meta(a.volume)
    if a.hu:
        data = np.maximum(0.0, a.mu_water * (1.0 + data / 1000.0))
    coef = np.ascontiguousarray(data)
    for axis in range(3):
        prefilter_axis(coef, axis)
    nx = np.array([data.shape[2], data.shape[1], data.shape[0]], dtype=np.float64)  # x, y, z counts
    corners = np.array([[i, j, k] for i in (0, nx[0] - 1) for j in (0, nx[1] - 1) for k in (0, nx[2] - 1)])
    world = corners @ lin.T + origin
    centre = 0.5 * (world.min(axis=0) + world.max(axis=0))
    t = vec(a.direction)
    t /= np.linalg.norm(t)
    y = vec(a.up)
    y -= np.dot(y, t) * t
    y /= np.linalg.norm(y)
    x = np.cross(t, y)
    n = a.size
    if a.pixel > 0:
        pixel = a.pixel
    elif a.camera_distance > 0:
        pixel = 2 * a.camera_distance * math.tan(math.radians(a.view_angle) / 2) / n
    else:
        ext = np.abs((world - centre) @ np.stack([x, y]).T).max()
        pixel = 2 * ext / n
    rng = np.random.default_rng(a.seed)
    ij = rng.integers(0, n, size=(a.pixels, 2))
    inv = np.linalg.inv(lin)
    lo, hi = np.full(3, -2.0), nx + 1.0  # the spline's support, index units
    values = np.zeros(a.pixels)
    for r, (i, j) in enumerate(ij):
        point = centre + (i - 0.5 * (n - 1)) * pixel * x + (j - 0.5 * (n - 1)) * pixel * y
        if a.camera_distance > 0:
            source = centre - a.camera_distance * t
            d = point - source
            d /= np.linalg.norm(d)
        else:
            d, source = t, point - 1e4 * t
        # Slab intersection in index coordinates.
        s0, ds = inv @ (source - origin), inv @ d
        with np.errstate(divide="ignore", invalid="ignore"):
            ta, tb = (lo - s0) / ds, (hi - s0) / ds
        tmin = np.nanmax(np.where(ds != 0, np.minimum(ta, tb), -np.inf))
        tmax = np.nanmin(np.where(ds != 0, np.maximum(ta, tb), np.inf))
        if np.any((ds == 0) & ((s0 < lo) | (s0 > hi))) or not tmax > tmin:
            continue
        count = int(math.ceil((tmax - tmin) / a.step))
        h = (tmax - tmin) / count
        ts = tmin + h * (np.arange(count) + 0.5)
        pts = s0[None, :] + ts[:, None] * ds[None, :]
        values[r] = h * evaluate(coef, pts[:, ::-1]).sum()
    json.dump({"pixels": ij.tolist(), "values": values.tolist(), "pixel": pixel,
               "seconds": time.perf_counter() - start}, open(a.output, "w"))


if __name__ == "__main__":
    main()
