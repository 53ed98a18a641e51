"""The screens of vtkWaveletSplatVolumeMapper and vtkGPUVolumeRayCastMapper for one scene: the
same vtkImageData, vtkVolumeProperty, camera and render window size, rendered by each mapper in
turn (issue 43's reference: VTK 9.1's GPU ray caster on Mesa llvmpipe, under Xvfb).

compare(image, blend, opacity_points, unit, perspective, size) -> dict with the Spearman rank
correlation and the mean |difference| in gray levels over the pixels either mapper covers, and
the two screens. Used by Testing/Python/test_blend_modes.py and bench/blend/blend_table.py.
"""
import numpy as np
import waveletsplat  # noqa: F401  (loads the OpenGL overrides the mapper draws through)
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderWindow, vtkRenderer, vtkVolume,
                                         vtkVolumeProperty, vtkWindowToImageFilter)
from vtkmodules.vtkRenderingVolume import vtkVolumeMapper
from vtkmodules.vtkRenderingVolumeOpenGL2 import vtkOpenGLGPUVolumeRayCastMapper

BLENDS = {'additive': vtkVolumeMapper.ADDITIVE_BLEND, 'average': vtkVolumeMapper.AVERAGE_INTENSITY_BLEND}
BACKGROUND = (0.1, 0.2, 0.3)


def property_of(opacity_points, unit):
    prop = vtkVolumeProperty()
    o = vtkPiecewiseFunction()
    for x, y in opacity_points:
        o.AddPoint(x, y)
    c = vtkColorTransferFunction()  # VTK's Additive and Average screens are gray whatever the colours
    c.AddRGBPoint(opacity_points[0][0], 1.0, 0.5, 0.0)
    c.AddRGBPoint(opacity_points[-1][0], 0.0, 0.5, 1.0)
    prop.SetScalarOpacity(o)
    prop.SetColor(c)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    return prop


def screen(mapper, image, prop, perspective, size, view=(0.0, -1.0, 0.0), up=(0.0, 0.0, 1.0), actors=(),
           inside=False):
    """The RGB screen (H, W, 3) of one mapper: the volume's centre in view, seen along `view`."""
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren = vtkRenderer()
    ren.SetBackground(*BACKGROUND)
    ren.AddVolume(vol)
    for a in actors:
        ren.AddActor(a)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.AddRenderer(ren)
    b = image.GetBounds()
    c = np.array([(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2])
    extent = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(*c)
    distance = 0.3 * extent if inside else 2.5 * extent
    cam.SetPosition(*(c - distance * np.asarray(view, float)))
    cam.SetViewUp(*up)
    cam.SetViewAngle(30.0)
    if perspective:
        cam.ParallelProjectionOff()
    else:
        cam.ParallelProjectionOn()
        cam.SetParallelScale(0.6 * extent)
    ren.ResetCameraClippingRange()
    if inside:
        cam.SetClippingRange(0.01 * extent, 10 * extent)
    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    out = numpy_support.vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).reshape(size, size, 3)
    win.Finalize()
    return out.astype(np.float64)


def spearman(a, b):
    def ranks(x):
        order = np.argsort(x, kind='mergesort')
        r = np.empty(len(x))
        r[order] = np.arange(len(x))
        # ties share their mean rank
        xs = x[order]
        edges = np.flatnonzero(np.diff(xs)) + 1
        starts = np.concatenate(([0], edges))
        ends = np.concatenate((edges, [len(x)]))
        for s, e in zip(starts, ends):
            if e - s > 1:
                r[order[s:e]] = 0.5 * (s + e - 1)
        return r
    ra, rb = ranks(a), ranks(b)
    ra -= ra.mean()
    rb -= rb.mean()
    den = np.sqrt((ra * ra).sum() * (rb * rb).sum())
    return float((ra * rb).sum() / den) if den > 0 else 1.0


def compare(image, blend, opacity_points, unit=1.0, perspective=False, size=256, view=(0.0, -1.0, 0.0),
            up=(0.0, 0.0, 1.0), actors_factory=None, inside=False, ours=None):
    prop = property_of(opacity_points, unit)
    gpu = vtkOpenGLGPUVolumeRayCastMapper()
    gpu.SetInputData(image)
    gpu.SetBlendMode(BLENDS[blend])
    if ours is None:
        ours = waveletsplat.vtkWaveletSplatVolumeMapper()
    ours.SetInputData(image)
    ours.SetBlendMode(BLENDS[blend])
    acts = (lambda: actors_factory()) if actors_factory else (lambda: ())
    ref = screen(gpu, image, prop, perspective, size, view, up, acts(), inside)
    got = screen(ours, image, prop, perspective, size, view, up, acts(), inside)
    bg = np.array(BACKGROUND) * 255
    covered = (np.abs(ref - bg).max(axis=2) > 1.5) | (np.abs(got - bg).max(axis=2) > 1.5)
    r, g = ref[..., 0][covered], got[..., 0][covered]
    return {'rank': spearman(r, g), 'mean_abs': float(np.abs(r - g).mean()) if r.size else 0.0,
            'max_abs': float(np.abs(r - g).max()) if r.size else 0.0, 'covered': int(covered.sum()),
            'ref_mean': float(r.mean()) if r.size else 0.0, 'ref': ref, 'ours': got, 'mapper': ours}
