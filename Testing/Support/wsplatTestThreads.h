// SPDX-License-Identifier: BSD-3-Clause
// A ParallelFor on n std::threads, for the kernel tests' thread-count invariance checks.
#ifndef wsplatTestThreads_h
#define wsplatTestThreads_h

#include "wsplatParallel.h"

#include <thread>
#include <vector>

namespace wsplat
{
namespace test
{
/// Runs body on n threads, each on a contiguous share of [0, count).
inline ParallelFor Threads(int n)
{
  return [n](std::size_t count, const ParallelBody& body) {
    std::vector<std::thread> th;
    for (int t = 0; t < n; ++t)
      th.emplace_back([&, t] {
        const std::size_t b = count * t / n, e = count * (t + 1) / n;
        if (b < e)
          body(b, e);
      });
    for (auto& x : th)
      x.join();
  };
}
} // namespace test
} // namespace wsplat
#endif
