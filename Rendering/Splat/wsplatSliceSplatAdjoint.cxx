// SPDX-License-Identifier: BSD-3-Clause
// The transpose of the slice splat (wsplatSliceSplat.h, SplatSlicesAdjoint): the grid's values
// gathered back onto a block's coefficients through the same stencils.
#include "wsplatSliceSplat.h"

#include "wsplatMath.h"

#include <algorithm>
#include <cmath>

namespace wsplat
{
void SplatSlicesAdjoint(const LevelBlock& blk, const SliceStencils& st, const std::array<long long, 2>& lo,
  const std::array<int, 2>& count, const double* grid, double* out, const ParallelFor& pf)
{
  const SliceGrid& g = st.GetGrid();
  const LevelView& v = blk.View;
  const int S = g.SliceAxis, U = g.Axes[0], V = g.Axes[1];
  const std::array<int, 2> P{ { g.Steps[0].P, g.Steps[1].P } }, M{ { g.Steps[0].M, g.Steps[1].M } };
  const std::size_t n0 = v.Size[0], n1 = v.Size[1];
  const std::size_t stride[3] = { 1, n0, n0 * n1 };
  const int W0 = st.Width(0), W1 = st.Width(1), D0 = st.First(0), D1 = st.First(1);
  const long long Nu = count[0], Nv = count[1];
  // The window inside a stencil's width of zeros on every side: every tap of a coefficient that
  // reaches the window reads inside this buffer, with no test.
  const long long PW = Nu + 2 * W0, PH = Nv + 2 * W1;
  std::vector<double> padded(static_cast<std::size_t>(PW * PH), 0.0);
  for (long long j = 0; j < Nv; ++j)
    std::copy(grid + j * Nu, grid + (j + 1) * Nu, padded.begin() + (j + W1) * PW + W0);
  RunParallel(pf, v.Size[S], [&](std::size_t s0, std::size_t s1) {
    std::vector<double> taps(static_cast<std::size_t>(W0) * W1), acc;
    for (std::size_t is = s0; is < s1; ++is)
    {
      const long long kS = blk.Offset[S] + static_cast<long long>(is);
      for (int c1 = 0; c1 < P[1]; ++c1)
      {
        for (int c0 = 0; c0 < P[0]; ++c0)
        {
          const std::size_t key = st.Key(kS, c0, c1);
          for (int d1 = 0; d1 < W1; ++d1)
            for (int d0 = 0; d0 < W0; ++d0)
              taps[static_cast<std::size_t>(d1) * W0 + d0] = st.At(key, D0 + d0, D1 + d1);
          const std::array<long long, 2>& I = st.Base(key);
          // The block's coefficients of this class: local indices i with Offset + i = P alpha + c;
          // along a row, consecutive ones are consecutive alpha, M nodes apart.
          const long long f0 = FloorMod(c0 - blk.Offset[U], P[0]), f1 = FloorMod(c1 - blk.Offset[V], P[1]);
          const long long K = f0 < static_cast<long long>(v.Size[U]) ? (static_cast<long long>(v.Size[U]) - 1 - f0) / P[0] + 1 : 0;
          const long long x0 = M[0] * FloorDiv(blk.Offset[U] + f0 - c0, P[0]) + I[0] + D0 - lo[0]; // window column of tap 0, k = 0
          // The coefficients k whose stencil reaches the window's columns: -W0 < x0 + M k < Nu.
          const long long kLo = std::max<long long>(0, CeilDiv(-W0 + 1 - x0, M[0]));
          const long long kHi = std::min<long long>(K, CeilDiv(Nu - x0, M[0]));
          for (long long iv = f1; iv < static_cast<long long>(v.Size[V]); iv += P[1])
          {
            const long long a1 = FloorDiv(blk.Offset[V] + iv - c1, P[1]);
            const long long y0 = M[1] * a1 + I[1] + D1 - lo[1]; // window row of tap row 0
            const double rowShare = (v.Fraction[V] ? v.Fraction[V][iv] : 1.0) * (v.Fraction[S] ? v.Fraction[S][is] : 1.0);
            std::size_t idx[3];
            idx[S] = is;
            idx[V] = static_cast<std::size_t>(iv);
            const bool rowReaches = y0 > -W1 && y0 < Nv && kLo < kHi;
            acc.assign(static_cast<std::size_t>(rowReaches ? kHi - kLo : 0), 0.0);
            if (rowReaches)
            {
              for (int t1 = 0; t1 < W1; ++t1)
              {
                const double* prow = padded.data() + (y0 + W1 + t1) * PW + W0 + x0 + M[0] * kLo;
                const double* tp = taps.data() + static_cast<std::size_t>(t1) * W0;
                for (int t0 = 0; t0 < W0; ++t0)
                {
                  const double w = tp[t0];
                  if (w == 0.0)
                    continue;
                  const double* p = prow + t0;
                  double* a = acc.data();
                  const long long n = kHi - kLo;
                  if (M[0] == 1)
                  {
                    for (long long k = 0; k < n; ++k)
                      a[k] += w * p[k];
                  }
                  else
                  {
                    for (long long k = 0; k < n; ++k)
                      a[k] += w * p[M[0] * k];
                  }
                }
              }
            }
            for (long long k = 0; k < K; ++k)
            {
              const long long iu = f0 + k * P[0];
              idx[U] = static_cast<std::size_t>(iu);
              const double sum = rowReaches && k >= kLo && k < kHi ? acc[static_cast<std::size_t>(k - kLo)] : 0.0;
              out[idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2]] =
                sum * rowShare * (v.Fraction[U] ? v.Fraction[U][iu] : 1.0);
            }
          }
        }
      }
    }
  });
}
} // namespace wsplat
