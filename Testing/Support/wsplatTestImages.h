// SPDX-License-Identifier: BSD-3-Clause
// Image comparisons shared by the kernel tests.
#ifndef wsplatTestImages_h
#define wsplatTestImages_h

#include <cmath>
#include <vector>

namespace wsplat
{
namespace test
{
/// ||a - b||_2 / ||b||_2 over the pixels (float or double images).
template <class A, class B>
inline double RelL2(const std::vector<A>& a, const std::vector<B>& b)
{
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    num += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    den += double(b[i]) * b[i];
  }
  return std::sqrt(num / den);
}
} // namespace test
} // namespace wsplat
#endif
