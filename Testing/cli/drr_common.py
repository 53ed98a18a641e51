"""Helpers of the DRR command-line tests (drr_*.py): run wsplat and read its float images."""
import subprocess

import numpy as np
import vtk
from vtk.util import numpy_support as ns


def run(command, code=0):
    """Run a command line (a list); assert its exit code; return the CompletedProcess."""
    p = subprocess.run(command, capture_output=True, text=True)
    assert p.returncode == code, (command, p.returncode, p.stderr)
    return p


def load_vti(path):
    """The scalars of a .vti image as float64."""
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    return ns.vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).astype(np.float64)
