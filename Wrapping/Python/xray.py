"""NumPy entry points of WaveletSplat: the X-ray of a volume array, no render window needed.

    import numpy as np, waveletsplat
    img = waveletsplat.xray(volume, (1, 1, 1), (0, 0, 1), (0, 1, 0), 256, 0.0)  # volume[z, y, x]
    pyr = waveletsplat.Pyramid(volume, (1, 1, 1))       # build once ...
    img = pyr.xray((0.3, 0.4, 0.87), (0, 1, 0), 256, 0.0, level=1)  # ... render many poses

Conventions, those of `wsplat render` (its --help): `volume[z, y, x]` holds the samples; spacing
and origin are in (x, y, z) order, world units, as direction and up; rays run along the
normalised direction, screen x = t x v and y = v (v: up made orthogonal to t); the screen is
centred on the volume's world bounding box; pixel 0 fits the whole volume. camera_distance D > 0:
the cone beam from centre - D t with the full view angle (degrees). The result is a float32 array
`[row, col]`, row = screen y, col = screen x: the line integrals in world units, equal to the
image `wsplat render` writes for the same volume and options (to float rounding).

The work runs in C++ (vtkWaveletSplatProjector) on vtkSMPTools threads, with the GIL released
(waveletsplat._unlocked; VTK 9.1's own wrapping would hold it): other Python threads run while an
X-ray is computed. A Pyramid must not be used from two threads at once; give each thread its own.

xray_adjoint(image, shape, spacing, ...) is the exact adjoint (transpose) of that linear map from
samples to pixels, with the same keywords: <xray(x), y> = <x, xray_adjoint(y)> to rounding for
every x and y (the matched backprojector of iterative reconstruction; the gradient of a loss of
the image with respect to the volume). The map is linear with skip=0: xray's default automatic
skip (0.1 of the predicted error, as `wsplat render`) leaves out small coefficients by their
size; pass skip=0 for the exact linear map.

xray_adjoint_sum(images, poses, shape, spacing, ...) (and Pyramid.xray_adjoint_sum) backprojects a
whole set of projections at once: sum_k A_k^T y_k for images[k] seen from poses[k] (dicts with the
keys of `wsplat render --poses`: direction, up and optionally camera_distance, view_angle, pixel,
isocenter, source_to_detector, principal_point, or a projection_matrix instead of all of them),
with the REDUCE steps and the prefilter transposed once for the sum rather than once per view.

A real device's geometry (keyword arguments of xray, xray_adjoint and the Pyramid methods, and
pose keys, all optional; the defaults are the geometry above; docs/drr.md "Device geometry"):
    size=(W, H)              a W x H detector (an int N is N x N); the image is [H, W]
    pixel=(du, dv)           rectangular pixels (a number is square; 0 fits the volume)
    isocenter=(x, y, z)      the world point the principal ray passes through
    source_to_detector=S     with camera_distance D (the SID): the detector plane lies S from the
                             source and pixel is the detector's pixel, seen at the isocentre as
                             pixel D / S
    principal_point=(i, j)   the (fractional) pixel the principal ray hits (default the centre)
    projection_matrix=P      a calibrated 3 x 4 pinhole (world point -> homogeneous pixel
                             (i, j, 1)); it replaces direction, up, the distances, isocenter
                             and principal_point (pass None for direction and up)
"""
import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkImageData

from .WaveletSplat import vtkWaveletSplatBackProjector, vtkWaveletSplatProjector

try:
    from ._unlocked import update as _update  # Update() with the GIL released
except ImportError:  # a build without the extension: VTK's wrapping, which holds the GIL
    def _update(algorithm):
        algorithm.Update()


class _Errors:
    """Collects VTK error events of the objects it watches, to raise them in Python."""

    def __init__(self, *objects):
        self.messages = []
        for o in objects:
            o.AddObserver('ErrorEvent', self._on_error)

    def _on_error(self, obj, event, data=None):
        self.messages.append(str(data) if data is not None else obj.GetClassName() + ' error')

    _on_error.CallDataType = 'string0'

    def check(self):
        if self.messages:
            msg = self.messages[-1]
            self.messages = []
            raise RuntimeError(msg.strip().split('\n')[-1].strip() or msg)


def _geometry(spacing, origin):
    """spacing and origin (x, y, z) checked: 3 positive finite numbers, 3 numbers (default 0)."""
    sp = tuple(float(s) for s in spacing)
    if len(sp) != 3 or not all(s > 0 and np.isfinite(s) for s in sp):
        raise ValueError('spacing must be 3 positive numbers (x, y, z), got %s' % (spacing,))
    o = (0.0, 0.0, 0.0) if origin is None else tuple(float(v) for v in origin)
    if len(o) != 3:
        raise ValueError('origin must be 3 numbers (x, y, z)')
    return sp, o


def _image(volume, spacing, origin):
    a = np.asarray(volume)
    if a.ndim != 3 or min(a.shape) < 1:
        raise ValueError('volume must be a 3D array volume[z, y, x], got shape %s' % (a.shape,))
    if a.dtype.kind not in 'fiu' or a.dtype.itemsize > 8:
        raise TypeError('volume must hold integers or floats, got %s' % a.dtype)
    if a.dtype.kind == 'f' and not np.all(np.isfinite(a)):
        raise ValueError('volume holds NaN or Inf')
    sp, o = _geometry(spacing, origin)
    flat = np.ascontiguousarray(a).ravel()
    img = vtkImageData()
    img.SetDimensions(a.shape[2], a.shape[1], a.shape[0])
    img.SetSpacing(*sp)
    img.SetOrigin(*o)
    arr = numpy_support.numpy_to_vtk(flat, deep=1)
    arr.SetName('values')
    img.GetPointData().SetScalars(arr)
    return img


def _pair(value, what, kind=float):
    """(a, b) of a number (a, a) or a pair, checked."""
    if value is None:
        return None
    v = np.asarray(value, dtype=np.float64).ravel()
    if v.size not in (1, 2) or not np.all(np.isfinite(v)):
        raise ValueError('%s must be a number or a pair of finite numbers, got %r' % (what, value))
    if kind is int and np.any(v != np.round(v)):
        raise ValueError('%s must hold integers, got %r' % (what, value))
    a, b = (v[0], v[0]) if v.size == 1 else (v[0], v[1])
    return kind(a), kind(b)


def _detector_size(size):
    """(W, H) of size=N or size=(W, H)."""
    w, h = _pair(size, 'size', int)
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise ValueError('size must be in [1, 16384] per axis, got %r' % (size,))
    return w, h


def _vector(value, n, what):
    v = np.asarray(value, dtype=np.float64).ravel()
    if v.size != n or not np.all(np.isfinite(v)):
        raise ValueError('%s must be %d finite numbers, got %r' % (what, n, value))
    return [float(x) for x in v]


def _set_view(p, direction, up, size, pixel, level, step, camera_distance, view_angle, isocenter=None,
              source_to_detector=0.0, principal_point=None, projection_matrix=None):
    w, h = _detector_size(size)
    p.SetDetectorSize(w, h)
    du, dv = _pair(pixel or 0.0, 'pixel')
    if du < 0 or dv < 0:
        raise ValueError('pixel must be positive (or 0: fit the volume), got %r' % (pixel,))
    p.SetPixelSpacing(du, dv)
    p.SetLevel(int(level))
    p.SetStep(float(step))
    distance = float(camera_distance or 0.0)
    sdd = float(source_to_detector or 0.0)
    if not (np.isfinite(distance) and distance >= 0 and np.isfinite(sdd) and sdd >= 0):
        raise ValueError('camera_distance and source_to_detector must be >= 0 and finite')
    p.SetCameraDistance(distance)
    p.SetViewAngle(float(view_angle))
    p.SetSourceToDetectorDistance(sdd)
    p.SetUseIsocenter(isocenter is not None)
    if isocenter is not None:
        p.SetIsocenter(*_vector(isocenter, 3, 'isocenter'))
    p.SetUsePrincipalPoint(principal_point is not None)
    if principal_point is not None:
        p.SetPrincipalPoint(*_vector(principal_point, 2, 'principal_point'))
    p.SetUseProjectionMatrix(projection_matrix is not None)
    if projection_matrix is not None:
        p.SetProjectionMatrix(_vector(projection_matrix, 12, 'projection_matrix (3 x 4)'))
        if (direction is not None or up is not None or distance or sdd or isocenter is not None
                or principal_point is not None):
            raise ValueError('projection_matrix gives the whole view: pass direction=None, up=None and no '
                             'camera_distance, source_to_detector, isocenter or principal_point')
    else:
        if direction is None or up is None:
            raise ValueError('direction and up are needed (or a projection_matrix)')
        p.SetDirection(*_vector(direction, 3, 'direction'))
        p.SetViewUp(*_vector(up, 3, 'up'))


def _images(images, stacked):
    """Images [row, col] (stacked: [view, row, col]) checked: 2D, finite, integers or floats."""
    y = np.asarray(images)
    what = 'images must be a stack of 2D arrays [view, row, col]' if stacked else \
        'image must be a 2D array [row, col], as xray returns'
    if y.ndim != (3 if stacked else 2) or min(y.shape) < 1:
        raise ValueError('%s, got shape %s' % (what, y.shape))
    if y.dtype.kind not in 'fiu':
        raise TypeError('images must hold integers or floats, got %s' % y.dtype)
    if not np.all(np.isfinite(y)):
        raise ValueError('images hold NaN or Inf' if stacked else 'image holds NaN or Inf')
    return y


_POSE_KEYS = ('direction', 'up', 'camera_distance', 'view_angle', 'pixel', 'size', 'level', 'isocenter',
              'source_to_detector', 'principal_point', 'projection_matrix')


def _pose_views(poses, count, size, level):
    """The keywords of _set_view for each pose dict, as `--poses` reads them (size (W, H) of the images)."""
    if isinstance(poses, dict) or len(poses) != count:
        raise ValueError('poses must be a list of one dict per image (%d images)' % count)
    views = []
    for k, pose in enumerate(poses):
        matrix = isinstance(pose, dict) and 'projection_matrix' in pose
        if not isinstance(pose, dict) or (not matrix and ('direction' not in pose or 'up' not in pose)):
            raise ValueError('pose %d must be a dict with "direction" and "up" (or "projection_matrix")' % k)
        unknown = set(pose) - set(_POSE_KEYS)
        if unknown:
            raise ValueError('pose %d: unknown keys %s' % (k, sorted(unknown)))
        if 'size' in pose and _detector_size(pose['size']) != size:
            raise ValueError('pose %d: size %r, but the images are %d x %d (W x H)' % (k, pose['size'], size[0], size[1]))
        if 'level' in pose and int(pose['level']) != int(level):
            raise ValueError('pose %d: level %d, but this sum is at level %d (one level per sum)'
                             % (k, int(pose['level']), int(level)))
        try:
            views.append(dict(direction=pose.get('direction'), up=pose.get('up'),
                              camera_distance=pose.get('camera_distance'), view_angle=pose.get('view_angle', 30.0),
                              pixel=pose.get('pixel'), isocenter=pose.get('isocenter'),
                              source_to_detector=pose.get('source_to_detector'),
                              principal_point=pose.get('principal_point'),
                              projection_matrix=pose.get('projection_matrix')))
        except (TypeError, ValueError) as e:
            raise ValueError('pose %d: %s' % (k, e))
    return views


def _adjoint(image, shape, spacing, origin, degree, direction, up, size, pixel, level, step, camera_distance,
             view_angle, poses=None, device=None):
    y = _images(image, poses is not None)
    wh = (y.shape[-1], y.shape[-2])
    if size is not None and _detector_size(size) != wh:
        raise ValueError('size %r does not match the image (%d rows x %d columns)' % (size, y.shape[-2], y.shape[-1]))
    shape = tuple(int(n) for n in shape)
    if len(shape) != 3 or min(shape) < 1:
        raise ValueError('shape must be the volume\'s (nz, ny, nx), got %s' % (shape,))
    sp, o = _geometry(spacing, origin)
    img = vtkImageData()
    img.SetDimensions(y.shape[-1], y.shape[-2], 1 if y.ndim == 2 else y.shape[0])
    arr = numpy_support.numpy_to_vtk(np.ascontiguousarray(y, dtype=np.float64).ravel(), deep=1)
    arr.SetName('image')
    img.GetPointData().SetScalars(arr)
    b = vtkWaveletSplatBackProjector()
    errors = _Errors(b)
    b.SetInputData(img)
    b.SetVolumeDimensions(shape[2], shape[1], shape[0])
    b.SetVolumeSpacing(*sp)
    b.SetVolumeOrigin(*o)
    b.SetSplineDegree(int(degree))
    if poses is None:
        _set_view(b, direction, up, wh, pixel, level, step, camera_distance, view_angle, **(device or {}))
    else:
        for view in _pose_views(poses, y.shape[0], wh, level):
            _set_view(b, size=wh, level=level, step=step, **view)
            b.AddCurrentView()
    _update(b)
    errors.check()
    out = b.GetOutput()
    # The array keeps its VTK buffer alive (a new one per update): no copy of the volume.
    return numpy_support.vtk_to_numpy(out.GetPointData().GetScalars()).reshape(shape)


class Pyramid:
    """The spline wavelet pyramid of a volume, built once and rendered from many poses."""

    def __init__(self, volume, spacing=(1.0, 1.0, 1.0), origin=None, degree=3, hu=False, mu_water=0.0193):
        """hu=True: volume holds Hounsfield units and the X-rays integrate the attenuation
        mu = mu_water (1 + HU / 1000), clamped at 0 (mu_water per unit of spacing; `wsplat render --hu`)."""
        self._image = _image(volume, spacing, origin)
        self._shape = tuple(np.asarray(volume).shape)
        self._spacing = self._image.GetSpacing()
        self._origin = self._image.GetOrigin()
        self._degree = int(degree)
        self._projector = vtkWaveletSplatProjector()
        self._projector.SetInputData(self._image)
        self._projector.SetSplineDegree(int(degree))
        self._projector.SetHounsfieldInput(bool(hu))
        if not mu_water > 0:
            raise ValueError('mu_water must be > 0, got %r' % (mu_water,))
        self._projector.SetMuWater(float(mu_water))
        self._errors = _Errors(self._projector, self._projector.GetPyramidFilter())

    def xray(self, direction, up, size, pixel=0.0, level=0, step=1.0, camera_distance=0.0, view_angle=30.0, skip=0.1,
             isocenter=None, source_to_detector=0.0, principal_point=None, projection_matrix=None):
        """The X-ray of this pyramid's volume: a float32 array [row, col] of H x W (the conventions below)."""
        p = self._projector
        _set_view(p, direction, up, size, pixel, level, step, camera_distance, view_angle, isocenter=isocenter,
                  source_to_detector=source_to_detector, principal_point=principal_point,
                  projection_matrix=projection_matrix)
        p.SetSkipFraction(float(skip))
        p.Modified()
        _update(p)
        self._errors.check()
        out = p.GetOutput()
        nx, ny, _ = out.GetDimensions()
        return numpy_support.vtk_to_numpy(out.GetPointData().GetScalars()).reshape(ny, nx).copy()

    def xray_adjoint(self, image, direction, up, size=None, pixel=0.0, level=0, step=1.0, camera_distance=0.0,
                     view_angle=30.0, isocenter=None, source_to_detector=0.0, principal_point=None,
                     projection_matrix=None):
        """The adjoint of xray(..., skip=0) of this pyramid's volume: a volume-shaped float64 array [z, y, x]."""
        nz, ny, nx = self._shape
        return _adjoint(image, (nz, ny, nx), self._spacing, self._origin, self._degree, direction, up, size, pixel,
                        level, step, camera_distance, view_angle,
                        device=dict(isocenter=isocenter, source_to_detector=source_to_detector,
                                    principal_point=principal_point, projection_matrix=projection_matrix))

    def xray_adjoint_sum(self, images, poses, level=0, step=1.0):
        """sum_k A_k^T images[k], A_k the xray(..., skip=0) of poses[k]: a float64 array [z, y, x]."""
        nz, ny, nx = self._shape
        return _adjoint(images, (nz, ny, nx), self._spacing, self._origin, self._degree, None, None, None, None,
                        level, step, None, None, poses=poses)

    @property
    def last_predicted_error(self):
        """The last xray's predicted relative L2 error against the level-0 X-ray: the error model's
        e(j, h) (built once per pyramid), the predicted_error of `wsplat render --level J`."""
        return self._projector.GetLastPredictedError()

    @property
    def last_frame_seconds(self):
        return self._projector.GetLastFrameSeconds()


def xray(volume, spacing, direction, up, size, pixel, level=0, step=1.0, camera_distance=0.0, view_angle=30.0,
         origin=None, skip=0.1, isocenter=None, source_to_detector=0.0, principal_point=None, projection_matrix=None,
         hu=False, mu_water=0.0193):
    """The X-ray of volume[z, y, x] as a float32 array [row, col] (the conventions below); hu=True
    integrates the attenuation of Hounsfield units, mu = mu_water (1 + HU / 1000) (`--hu`)."""
    return Pyramid(volume, spacing, origin, hu=hu, mu_water=mu_water).xray(direction, up, size, pixel, level=level, step=step,
                                                 camera_distance=camera_distance, view_angle=view_angle, skip=skip,
                                                 isocenter=isocenter, source_to_detector=source_to_detector,
                                                 principal_point=principal_point,
                                                 projection_matrix=projection_matrix)


def xray_adjoint(image, shape, spacing, direction, up, size, pixel, level=0, step=1.0, camera_distance=0.0,
                 view_angle=30.0, origin=None, isocenter=None, source_to_detector=0.0, principal_point=None,
                 projection_matrix=None):
    """The exact adjoint of xray(..., skip=0) applied to image [row, col]: a float64 array of the
    volume's shape [z, y, x] (the conventions below). Needs no volume: shape, spacing and origin
    place it; it runs in C++ (vtkWaveletSplatBackProjector) with the GIL released."""
    return _adjoint(image, shape, spacing, origin, 3, direction, up, size, pixel, level, step, camera_distance,
                    view_angle, device=dict(isocenter=isocenter, source_to_detector=source_to_detector,
                                            principal_point=principal_point, projection_matrix=projection_matrix))


def xray_adjoint_sum(images, poses, shape, spacing, level=0, step=1.0, origin=None):
    """The backprojection of a set of projections: sum_k xray_adjoint(images[k], ..., **poses[k]) for
    images [view, row, col] and one pose dict per view (direction, up, and optionally
    camera_distance, view_angle, pixel, isocenter, source_to_detector, principal_point or a
    projection_matrix; size and level, when given, must match), computed with one
    transpose of the REDUCE steps and the prefilter for the whole sum: a float64 array [z, y, x]."""
    return _adjoint(images, shape, spacing, origin, 3, None, None, None, None, level, step, None, None, poses=poses)


# `waveletsplat.xray` is this function, which shadows its module: help(waveletsplat.xray) and
# help(waveletsplat.Pyramid) would not reach the conventions above. Each entry point carries them.
for _entry in (xray, xray_adjoint, xray_adjoint_sum, Pyramid, Pyramid.xray, Pyramid.xray_adjoint, Pyramid.xray_adjoint_sum):
    _entry.__doc__ = (_entry.__doc__ or '').rstrip() + '\n\n' + __doc__
del _entry
