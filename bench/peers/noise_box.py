#!/usr/bin/python3
"""Smoothed noise filling a CT's box (issue 38's second data set), written as NIfTI with the CT's
header (voxels, orientation) and float32 data: white noise (NumPy, seed 1) smoothed by a Gaussian
of SIGMA mm (SciPy), scaled to MEAN / mm with fluctuations of at most +-FLUCTUATION x MEAN.

usage: noise_box.py CT.nii.gz OUT.nii.gz [--sigma 1.5] [--mean 0.02] [--fluctuation 0.3]
       then: wsplat bench --input OUT.nii.gz --camera-distance 600   (no --hu: the values are mu)
"""
import argparse
import gzip
import struct
import sys

import numpy as np
from scipy.ndimage import gaussian_filter


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("ct")
    p.add_argument("out")
    p.add_argument("--sigma", type=float, default=1.5)
    p.add_argument("--mean", type=float, default=0.02)
    p.add_argument("--fluctuation", type=float, default=0.3)
    a = p.parse_args()
    raw = gzip.open(a.ct).read() if a.ct.endswith(".gz") else open(a.ct, "rb").read()
    hdr = bytearray(raw[:352])
    if len(raw) < 352 or struct.unpack("<i", hdr[:4])[0] != 348:
        sys.exit("noise_box.py: %s is not a little-endian NIfTI-1 file" % a.ct)
    dims = struct.unpack("<8h", hdr[40:56])
    pix = struct.unpack("<8f", hdr[76:108])
    nx, ny, nz = dims[1:4]
    sx, sy, sz = pix[1:4]
    noise = np.random.default_rng(1).standard_normal((nz, ny, nx)).astype(np.float32)
    noise = gaussian_filter(noise, sigma=(a.sigma / sz, a.sigma / sy, a.sigma / sx))
    data = a.mean * (1 + a.fluctuation * noise / np.abs(noise).max())
    struct.pack_into("<hh", hdr, 70, 16, 32)  # float32
    struct.pack_into("<fff", hdr, 108, 352.0, 1.0, 0.0)  # vox_offset, scl_slope, scl_inter
    with gzip.open(a.out, "wb", compresslevel=1) as f:
        f.write(bytes(hdr) + data.astype("<f4").tobytes())
    print("%s: %d x %d x %d, voxels %g x %g x %g, values %.4g .. %.4g" % (a.out, nx, ny, nz, sx, sy, sz, data.min(), data.max()))


if __name__ == "__main__":
    main()
