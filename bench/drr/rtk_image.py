"""ITK images for the RTK peer scripts of the DRR benchmarks (adjoint_rtk.py, adjoint_sum_rtk.py)."""
import itk
import numpy as np

Image = itk.Image[itk.F, 3]


def make(size, spacing, origin, values=None):
    """A float ITK image of `size` (x, y, z) with the given spacing and origin: zeros, or `values` ([z, y, x])."""
    a = np.zeros(size[::-1], np.float32) if values is None else np.ascontiguousarray(values, np.float32)
    img = itk.image_from_array(a)
    img.SetSpacing(spacing)
    img.SetOrigin(origin)
    return img
