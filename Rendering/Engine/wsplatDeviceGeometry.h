// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatDeviceGeometry.h
 * @brief The geometry of a real X-ray device as a Screen (no VTK types): isocentre, source-to-
 * isocentre and source-to-detector distances, a W x H detector of rectangular pixels, a principal
 * point off the detector's centre, a calibrated 3 x 4 projection matrix, RTK's circular geometry.
 *
 * One function, DeviceScreen, turns a DeviceView into the renderer's Screen; the CLI (`wsplat
 * render`, `--poses`, `--rtk-geometry`), vtkWaveletSplatProjector, vtkWaveletSplatBackProjector
 * and Python call it, so that the X-ray and its adjoint see the same rays.
 *
 * Conventions (the CLI contract):
 *  - pixel (i, j), i the column (along the detector's x), j the row; (0, 0) is the first pixel
 *    of the image, (W-1, H-1) the last;
 *  - the principal ray runs along Frame.Direction through the isocentre; it hits the detector at
 *    the principal point ((W-1)/2, (H-1)/2 by default);
 *  - cone beam (SourceToIsocenter D > 0): the source is at isocentre - D t; the detector plane is
 *    SourceToDetector S from the source, normal to t, and the detector's pixel (du, dv) is seen at
 *    the isocentre's depth as (du, dv) D / S (the renderer's focal plane; the rays, and so the
 *    image, are the same); without pixels, the view angle A gives D 2 tan(A / 2) / H per pixel
 *    at the isocentre (today's `--view-angle`);
 *  - a projection matrix P (3 x 4, row major) maps a world point x to the homogeneous pixel
 *    (i w, j w, w) = P (x, 1); the side of the volume with w > 0 is the front (P and -P are the
 *    same camera). It is decomposed as P = lambda K [R | -R C] (an RQ decomposition), K =
 *    [fx s cx; 0 fy cy; 0 0 1]: source C, principal ray R's third row, pixel (D/fx, D/fy) at the
 *    depth D of the volume's centre, principal point (cx, cy). Skewed pixel axes (s != 0) are
 *    refused unless the skew moves no pixel of the detector by more than 1e-3 pixel;
 *  - RTK's ThreeDCircularProjectionGeometry (RTK's docs/Geometry.md): per projection
 *    M_P = T(sx - px, sy - py) Mag(SDD, SID) T(-sx, -sy) Rz(-inplane) Rx(-outofplane) Ry(-gantry),
 *    mapping world (isocentre at the world origin) to the detector's physical (u, v); the
 *    detector image's pixel (i, j) is at (u0 + i du, v0 + j dv).
 *
 * Errors: std::invalid_argument with a message naming the parameter (its `--poses` key spelling);
 * the front ends check their own options first and name them.
 *
 * Thread safety: plain functions and value types.
 */
#ifndef wsplatDeviceGeometry_h
#define wsplatDeviceGeometry_h

#include "wsplatPyramid.h"
#include "wsplatScreen.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <array>

namespace wsplat
{
/// A 3 x 4 projection matrix, row major: world (x, y, z, 1) -> homogeneous pixel (i w, j w, w).
using ProjectionMatrix = std::array<double, 12>;

/// One view of a device, in the terms of its data sheet (every member optional but the frame).
struct DeviceView
{
  ScreenFrame Frame;             ///< principal ray t, detector x (columns) and y (rows)
  int Width = 512, Height = 512; ///< detector pixels
  /// Detector pixel spacing (world units). 0: parallel rays fit the volume; a cone beam takes
  /// the view angle.
  double PixelU = 0.0, PixelV = 0.0;
  bool HasIsocenter = false;
  glm::dvec3 Isocenter{ 0.0 };   ///< where the principal ray passes (default: the volume box's centre)
  double SourceToIsocenter = 0.0; ///< D (the CLI's --camera-distance); 0: parallel rays
  /// S: the detector plane's distance from the source; 0: the pixels are measured at the
  /// isocentre's depth (as S = D). Cone beams only.
  double SourceToDetector = 0.0;
  double ViewAngle = 30.0;       ///< full vertical view angle (degrees) of a cone beam without pixels
  bool HasPrincipalPoint = false;
  glm::dvec2 PrincipalPoint{ 0.0 }; ///< the (fractional) pixel the principal ray hits
  /// A calibrated pinhole: replaces the frame, isocentre, distances, pixels and principal point.
  bool HasProjectionMatrix = false;
  ProjectionMatrix Matrix{};
};

/// The renderer's screen of a device view of a volume placed by `g` with `size` samples.
Screen DeviceScreen(const DeviceView& view, const VolumeGeometry& g, const pyramid::Dims& size);

/// The pixel spacing a device view's image records: with a matrix, its given pixel (the matrix
/// knows only pixels), else the screen's pixel; scaled to the detector plane by S / D when a
/// source-to-detector distance is given (the screen's pixel is measured at the isocentre).
std::array<double, 2> DetectorPixel(const DeviceView& view, const Screen& screen);

/// The cone beam of a projection matrix on a W x H detector, its focal plane at the depth of
/// `focus` (the volume's centre: the front of the camera is the side where it lies).
Screen ScreenFromProjectionMatrix(const ProjectionMatrix& P, int width, int height, const glm::dvec3& focus);

/// The projection matrix of a screen: a pinhole for a cone beam; for parallel rays the affine
/// camera (third row 0, 0, 0, 1). ScreenFromProjectionMatrix's inverse.
ProjectionMatrix ProjectionMatrixOf(const Screen& screen);

/// The pixel (i, j) a world point projects to through P (NaN when w = 0).
glm::dvec2 ProjectPoint(const ProjectionMatrix& P, const glm::dvec3& x);

/// One projection of RTK's ThreeDCircularProjectionGeometry (angles in degrees).
struct RtkProjection
{
  double SourceToIsocenter = 0.0, SourceToDetector = 0.0;
  double GantryAngle = 0.0, OutOfPlaneAngle = 0.0, InPlaneAngle = 0.0;
  double SourceOffsetX = 0.0, SourceOffsetY = 0.0, ProjectionOffsetX = 0.0, ProjectionOffsetY = 0.0;
};

/// RTK's matrix of a projection: world -> the detector's physical coordinates (u w, v w, w).
/// Throws for a parallel geometry (SourceToDetector 0).
ProjectionMatrix RtkProjectionMatrix(const RtkProjection& p);

/// A physical detector matrix to pixels: pixel (i, j) at physical (originU + i du, originV + j dv).
ProjectionMatrix DetectorPixelMatrix(const ProjectionMatrix& physical, double originU, double originV, double du, double dv);
} // namespace wsplat
#endif
