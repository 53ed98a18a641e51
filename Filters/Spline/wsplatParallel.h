// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatParallel.h
 * @brief Threading hook of the WaveletSplat kernels (no VTK types).
 *
 * The kernels split their work into a fixed number of independent chunks and
 * call a ParallelFor to run them. The chunking never depends on the number of
 * threads, so every result is bit-identical for any thread count. The default
 * hook runs serially; the VTK classes install one that uses vtkSMPTools.
 *
 * Thread safety: a ParallelFor must call body(begin, end) on disjoint ranges
 * that cover [0, n) exactly once each.
 */
#ifndef wsplatParallel_h
#define wsplatParallel_h

#include <cstddef>
#include <functional>

namespace wsplat
{
using ParallelBody = std::function<void(std::size_t begin, std::size_t end)>;
using ParallelFor = std::function<void(std::size_t n, const ParallelBody& body)>;

/// Serial ParallelFor: body(0, n).
inline void SerialFor(std::size_t n, const ParallelBody& body)
{
  if (n > 0)
  {
    body(0, n);
  }
}

/// Run through `pf` when set, serially otherwise.
inline void RunParallel(const ParallelFor& pf, std::size_t n, const ParallelBody& body)
{
  if (pf)
  {
    pf(n, body);
  }
  else
  {
    SerialFor(n, body);
  }
}
} // namespace wsplat
#endif
