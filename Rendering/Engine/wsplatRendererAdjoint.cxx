// SPDX-License-Identifier: BSD-3-Clause
// SplatRenderer::Adjoint: the transpose of a frame's linear map, stage by stage in reverse order
// (pixels -> dual -> spline grid -> splat), each stage the exact transpose of the forward's
// (wsplatGridFilters.h, wsplatSliceSplat.h, wsplatPerspectiveSlices.h, wsplatTableSplat.h).
#include "wsplatRenderer.h"
#include "wsplatRendererFrame.h"

#include "wsplatGridFilters.h"
#include "wsplatPerspectiveSlices.h"
#include "wsplatSliceSplat.h"
#include "wsplatTableSplat.h"

#include <stdexcept>

namespace wsplat
{
std::vector<double> SplatRenderer::Adjoint(const LevelView& level, int levelIndex, const VolumeGeometry& geometry,
  const Screen& screen, const RenderOptions& opt, const double* image)
{
  if (!image)
  {
    throw std::invalid_argument("adjoint: no image");
  }
  if (opt.Method != SplatMethod::LeastSquares || !opt.ClipPlanes.empty())
  {
    throw std::invalid_argument("the adjoint is implemented for Method 2 (least squares) with no clipping planes");
  }
  Frame f;
  const std::vector<LevelBlock> blocks =
    this->BeginFrame(std::vector<LevelBlock>{ LevelBlock{ level, { { 0, 0, 0 } } } }, levelIndex, geometry, screen, opt, f);
  const LevelBlock& block = blocks[0];
  std::vector<double> out(level.Size[0] * level.Size[1] * level.Size[2], 0.0);
  RenderResult res;
  if (screen.Perspective)
  {
    this->PrepareCamera(blocks, f, res);
  }
  this->SetUpView(blocks, f, res);
  f.Skip = 0.0;
  if (!f.UseSlices && !f.UsePerspectiveSlices)
  {
    if (f.Splats)
    {
      throw std::invalid_argument("the adjoint of a cone beam needs the perspective slice grid, and this view "
                                  "renders with the kernel table (no slice axis suits it, or its grid step is outside "
                                  "the slice grid's range)");
    }
    // The screen-aligned grid of the kernel table: pixels -> dual -> spline grid -> table splat.
    double cu0, cv0;
    glm::dvec3 du, dv;
    if (!this->TableGrid(blocks, f, cu0, cv0, du, dv))
    {
      return out;
    }
    Grid2D y = f.Grid;
    y.Values.assign(static_cast<std::size_t>(y.Nu) * y.Nv, 0.0);
    SplineToScreenAdjoint(image, f.Ng, f.Su0, f.Sv0, screen.Pixel, PixelHeight(screen), screen.Width, screen.Height, y);
    DualToSplineAdjoint(y, f.Ng, opt.Parallel);
    SplatWithTableAdjoint(block, this->State->Table, cu0, cv0, du, dv, y, out.data(), opt.Parallel);
    return out;
  }
  std::array<long long, 2> lo, hi;
  if (f.UseSlices)
  {
    bool whole = true;
    if (!this->SliceWindow(blocks, f, lo, hi, whole))
    {
      return out; // nothing on screen: the map is zero
    }
    f.Lo = lo;
    Grid2D y;
    y.Nu = static_cast<int>(hi[0] - lo[0] + 1);
    y.Nv = static_cast<int>(hi[1] - lo[1] + 1);
    y.Values.assign(static_cast<std::size_t>(y.Nu) * y.Nv, 0.0);
    double z00[2], dzdi[2], dzdj[2];
    this->SlicePixels(f, z00, dzdi, dzdj);
    SplineToScreenAffineAdjoint(image, f.Ng, z00, dzdi, dzdj, screen.Width, screen.Height, y);
    DualToSplineAdjoint(y, f.Ng, opt.Parallel);
    SplatSlicesAdjoint(block, this->State->Stencils, lo, { { y.Nu, y.Nv } }, y.Values.data(), out.data(), opt.Parallel);
    return out;
  }
  if (!this->PerspectiveWindow(blocks, f, lo, hi))
  {
    return out;
  }
  f.Lo = lo;
  const std::array<int, 2> count{ { static_cast<int>(hi[0] - lo[0] + 1), static_cast<int>(hi[1] - lo[1] + 1) } };
  Grid2D y0, y2, y4;
  y0.Nu = y2.Nu = y4.Nu = count[0];
  y0.Nv = y2.Nv = y4.Nv = count[1];
  y0.Values.assign(static_cast<std::size_t>(count[0]) * count[1], 0.0);
  double num[2][3], den[3], ray[3][3];
  this->PerspectivePixels(f, num, den, ray);
  // Forward: splat -> g0, g2, g4; the preconditioned Gram inverse on each; g0 += (H)(g2, g4); the
  // grid's Gram inverse; the pixels. Here in reverse.
  SplineToScreenProjectiveAdjoint(image, f.Ng, num, den, ray, screen.Width, screen.Height, y0);
  DualToSplineAdjoint(y0, std::vector<int>{ f.Ng }, opt.Parallel);
  const PerspectiveSliceStencils& st = this->State->PerspectiveStencils;
  CorrectRayDirectionsAdjoint(y0.Values, y2.Values, y4.Values, lo, count, f.PerspectiveGrid, opt.SplatDegree, opt.Parallel);
  const std::vector<double> poles = st.Preconditioner().Poles(opt.SplatDegree);
  ApplyPolesAdjoint(y0, poles, opt.Parallel);
  ApplyPolesAdjoint(y2, poles, opt.Parallel);
  ApplyPolesAdjoint(y4, poles, opt.Parallel);
  SplatPerspectiveSlicesAdjoint(block, st, lo, count, y0.Values.data(), y2.Values.data(), y4.Values.data(), out.data(),
    opt.Parallel);
  return out;
}
} // namespace wsplat
