// SPDX-License-Identifier: BSD-3-Clause
// Dense linear algebra for the tests' independent references (explicit least-squares
// projections). Nothing here calls the code under test.
#ifndef wsplatTestLinearAlgebra_h
#define wsplatTestLinearAlgebra_h

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace wsplat
{
namespace test
{
/// The solution of the dense n x n system A x = b (row-major): LU with partial pivoting.
inline std::vector<double> SolveDense(std::vector<double> A, std::vector<double> b)
{
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c)
  {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::fabs(A[r * n + c]) > std::fabs(A[p * n + c]))
        p = r;
    for (std::size_t k = 0; k < n; ++k)
      std::swap(A[c * n + k], A[p * n + k]);
    std::swap(b[c], b[p]);
    for (std::size_t r = c + 1; r < n; ++r)
    {
      const double f = A[r * n + c] / A[c * n + c];
      for (std::size_t k = c; k < n; ++k)
        A[r * n + k] -= f * A[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (std::size_t r = n; r-- > 0;)
  {
    double s = b[r];
    for (std::size_t k = r + 1; k < n; ++k)
      s -= A[r * n + k] * b[k];
    b[r] = s / A[r * n + r];
  }
  return b;
}
} // namespace test
} // namespace wsplat
#endif
