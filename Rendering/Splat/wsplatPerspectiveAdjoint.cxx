// SPDX-License-Identifier: BSD-3-Clause
// The transposes of the perspective slice grid's splat and ray correction
// (wsplatPerspectiveSlices.h), for the X-ray's adjoint.
#include "wsplatPerspectiveSlices.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace wsplat
{
void SplatPerspectiveSlicesAdjoint(const LevelBlock& blk, const PerspectiveSliceStencils& st,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, const double* y0, const double* y2,
  const double* y4, double* out, const ParallelFor& pf)
{
  const PerspectiveSliceGrid& G = st.GetGrid();
  const LevelView& v = blk.View;
  const int S = G.SliceAxis, X = G.Axes[0], Y = G.Axes[1];
  const std::size_t n0 = v.Size[0], n1 = v.Size[1];
  const std::size_t stride[3] = { 1, n0, n0 * n1 };
  const int wX = static_cast<int>(v.Size[X]), wY = static_cast<int>(v.Size[Y]);
  const long long Nu = count[0], Nv = count[1];
  RunParallel(pf, v.Size[S], [&](std::size_t s0, std::size_t s1) {
    LineResample TX, TY;
    std::vector<double> img, along, gathered;
    for (std::size_t is = s0; is < s1; ++is)
    {
      // As PerspectiveSplatter::Fill: the resampling of both axes, the slice's stencil.
      const long long K = blk.Offset[S] + static_cast<long long>(is);
      const double mu = G.Magnification(static_cast<double>(K)), mu2 = mu * mu;
      const glm::dvec2 phase = G.Phase(K);
      LineResample* T[2] = { &TX, &TY };
      for (int a = 0; a < 2; ++a)
      {
        glm::dvec2 uv(0.0);
        uv[a] = static_cast<double>(blk.Offset[G.Axes[a]]);
        const double start = G.Position(uv, static_cast<double>(K))[a] - phase[a];
        T[a]->Build(st.Gram(K, a), mu / G.Steps[a], start, static_cast<int>(v.Size[G.Axes[a]]), &st.Preconditioner());
      }
      const int outX = TX.Outputs, outY = TY.Outputs;
      const int sw = st.Width(K, 0), sh = st.Width(K, 1);
      const float* stencil = st.Stencil(K);
      const long long outX0 = TX.First + st.First(K, 0) - lo[0];
      const long long outY0 = TY.First + st.First(K, 1) - lo[1];
      // 1. The correlation's transpose: img(x, y) = sum_ab s(a, b) y(outX0 + x + a, outY0 + y + b).
      img.assign(static_cast<std::size_t>(outX) * outY, 0.0);
      for (int y = 0; y < outY; ++y)
      {
        for (int b = 0; b < sh; ++b)
        {
          const long long row = outY0 + y + b;
          if (row < 0 || row >= Nv)
            continue;
          const std::size_t r = static_cast<std::size_t>(row) * Nu;
          for (int a = 0; a < sw; ++a)
          {
            const double sab = stencil[b * sw + a];
            if (sab == 0.0)
              continue;
            const long long xa = std::max<long long>(0, -(outX0 + a)), xb = std::min<long long>(outX, Nu - outX0 - a);
            double* dst = img.data() + static_cast<std::size_t>(y) * outX;
            for (long long x = xa; x < xb; ++x)
            {
              const std::size_t l = r + static_cast<std::size_t>(outX0 + x + a);
              dst[x] += sab * (y0[l] + mu2 * (y2[l] + mu2 * (y4 ? y4[l] : 0.0)));
            }
          }
        }
      }
      // 2. Along X: along(m, i) = sum_x TX(i, x) img(m, x); 3. along Y: gathered(j, i) = sum_m TY(j, m) along(m, i).
      along.assign(static_cast<std::size_t>(outY) * wX, 0.0);
      for (int m = 0; m < outY; ++m)
      {
        const double* src = img.data() + static_cast<std::size_t>(m) * outX;
        double* dst = along.data() + static_cast<std::size_t>(m) * wX;
        for (int i = 0; i < wX; ++i)
        {
          const double* w = TX.Weights.data() + static_cast<std::size_t>(i) * TX.Width;
          const double* p = src + TX.Offset[i];
          double sum = 0.0;
          for (int t = 0; t < TX.Width; ++t)
            sum += w[t] * p[t];
          dst[i] = sum;
        }
      }
      gathered.assign(static_cast<std::size_t>(wY) * wX, 0.0);
      for (int j = 0; j < wY; ++j)
      {
        double* dst = gathered.data() + static_cast<std::size_t>(j) * wX;
        const double* w = TY.Weights.data() + static_cast<std::size_t>(j) * TY.Width;
        for (int t = 0; t < TY.Width; ++t)
        {
          const double* src = along.data() + static_cast<std::size_t>(TY.Offset[j] + t) * wX;
          for (int i = 0; i < wX; ++i)
            dst[i] += w[t] * src[i];
        }
      }
      // 4. The shares.
      const double shareS = v.Fraction[S] ? v.Fraction[S][is] : 1.0;
      for (int j = 0; j < wY; ++j)
      {
        const double rowShare = (v.Fraction[Y] ? v.Fraction[Y][j] : 1.0) * shareS;
        for (int i = 0; i < wX; ++i)
        {
          std::size_t idx[3];
          idx[S] = is;
          idx[Y] = static_cast<std::size_t>(j);
          idx[X] = static_cast<std::size_t>(i);
          out[idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2]] =
            gathered[static_cast<std::size_t>(j) * wX + i] * rowShare * (v.Fraction[X] ? v.Fraction[X][i] : 1.0);
        }
      }
    }
  });
}

void CorrectRayDirectionsAdjoint(const std::vector<double>& y0, std::vector<double>& y2, std::vector<double>& y4,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, const PerspectiveSliceGrid& grid, int n,
  const ParallelFor& pf)
{
  const long long Nu = count[0], Nv = count[1];
  const std::size_t nodes = static_cast<std::size_t>(Nu) * static_cast<std::size_t>(Nv);
  y2.assign(nodes, 0.0);
  y4.assign(nodes, 0.0);
  if (nodes == 0 || y0.size() != nodes)
  {
    return;
  }
  // RayDirectionRow's coefficients at every node, times y0: the weights of each difference.
  const double variance = (n + 1) / 12.0, k4 = -(n + 1) / 120.0;
  const glm::dvec2 s0 = grid.Slope / grid.Steps;
  const double q00 = s0.x * s0.x, q01 = s0.x * s0.y, q11 = s0.y * s0.y;
  const double p40 = q00 * q00, p31 = q00 * q01, p22 = q00 * q11, p13 = q01 * q11, p04 = q11 * q11;
  const glm::dvec2 sLo = grid.SlopeAt(glm::dvec2(static_cast<double>(lo[0]), static_cast<double>(lo[1])));
  const glm::dvec2 du = grid.SlopeAt(glm::dvec2(static_cast<double>(lo[0]) + 1, static_cast<double>(lo[1]))) - sLo;
  const glm::dvec2 dv = grid.SlopeAt(glm::dvec2(static_cast<double>(lo[0]), static_cast<double>(lo[1]) + 1)) - sLo;
  const std::ptrdiff_t w = Nu + 4;
  const std::size_t padded = static_cast<std::size_t>(w * (Nv + 4));
  std::vector<std::vector<double>> W(8, std::vector<double>(padded, 0.0)); // uu, uv, vv, d40, d31, d22, d13, d04
  for (long long j = 0; j < Nv; ++j)
  {
    for (long long i = 0; i < Nu; ++i)
    {
      const double y = y0[static_cast<std::size_t>(j * Nu + i)];
      if (y == 0.0)
        continue;
      const glm::dvec2 s = sLo + static_cast<double>(j) * dv + static_cast<double>(i) * du;
      const double D00 = s.x * s.x - q00, D01 = s.x * s.y - q01, D11 = s.y * s.y - q11;
      const double x2 = s.x * s.x, yy2 = s.y * s.y;
      const double h = 0.125 * variance * variance, c = k4 / 24.0;
      const double coef[8] = { 0.5 * variance * D00, 0.5 * variance * 2.0 * D01, 0.5 * variance * D11,
        h * D00 * D00 + c * (x2 * x2 - p40), h * 4 * D00 * D01 + c * 4 * (x2 * s.x * s.y - p31),
        h * (2 * D00 * D11 + 4 * D01 * D01) + c * 6 * (x2 * yy2 - p22), h * 4 * D01 * D11 + c * 4 * (s.x * s.y * yy2 - p13),
        h * D11 * D11 + c * (yy2 * yy2 - p04) };
      const std::size_t p = static_cast<std::size_t>((j + 2) * w + i + 2);
      for (int k = 0; k < 8; ++k)
        W[k][p] = coef[k] * y;
    }
  }
  RunParallel(pf, static_cast<std::size_t>(Nv), [&](std::size_t b0, std::size_t b1) {
    auto du4 = [](const double* r) { return (r[-2] - 8.0 * r[-1] + 8.0 * r[1] - r[2]) / 12.0; };
    auto d2 = [](const double* r, std::ptrdiff_t k) { return r[k] - 2.0 * r[0] + r[-k]; };
    auto d3 = [](const double* r, std::ptrdiff_t k) { return 0.5 * (r[2 * k] - 2.0 * r[k] + 2.0 * r[-k] - r[-2 * k]); };
    auto d4 = [](const double* r, std::ptrdiff_t k) { return r[2 * k] - 4.0 * r[k] + 6.0 * r[0] - 4.0 * r[-k] + r[-2 * k]; };
    for (std::size_t j = b0; j < b1; ++j)
    {
      for (long long i = 0; i < Nu; ++i)
      {
        const std::size_t p = static_cast<std::size_t>((static_cast<long long>(j) + 2) * w + i + 2);
        const double* a = W[0].data() + p;
        const double uu = (-a[-2] + 16.0 * a[-1] - 30.0 * a[0] + 16.0 * a[1] - a[2]) / 12.0;
        const double* b = W[1].data() + p;
        const double uv = (du4(b - 2 * w) - 8.0 * du4(b - w) + 8.0 * du4(b + w) - du4(b + 2 * w)) / 12.0;
        const double* c = W[2].data() + p;
        const double vv = (-c[-2 * w] + 16.0 * c[-w] - 30.0 * c[0] + 16.0 * c[w] - c[2 * w]) / 12.0;
        const double* e40 = W[3].data() + p;
        const double* e31 = W[4].data() + p;
        const double* e22 = W[5].data() + p;
        const double* e13 = W[6].data() + p;
        const double* e04 = W[7].data() + p;
        const double quartic = d4(e40, 1) + 0.5 * (d3(e31 + w, 1) - d3(e31 - w, 1)) +
          (d2(e22 + w, 1) - 2.0 * d2(e22, 1) + d2(e22 - w, 1)) + 0.5 * (d3(e13 + 1, w) - d3(e13 - 1, w)) + d4(e04, w);
        const std::size_t q = j * static_cast<std::size_t>(Nu) + static_cast<std::size_t>(i);
        y2[q] = uu + uv + vv;
        y4[q] = quartic;
      }
    }
  });
}
} // namespace wsplat
