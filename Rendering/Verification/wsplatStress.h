// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatStress.h
 * @brief Numerical stress cases of the pyramid and the splat engine (no VTK types).
 *
 * Each case renders awkward input and compares the image with an independent reference or an
 * invariant (closed form, mass conservation, linearity, scale invariance, view reversal), and
 * returns the worst relative error of its class. Used by the unit tests (small sizes) and by
 * `wsplat stress` (a larger sweep, printed as a table).
 */
#ifndef wsplatStress_h
#define wsplatStress_h

#include "wsplatParallel.h"

#include <string>
#include <vector>

namespace wsplat
{
namespace stress
{
struct Result
{
  std::string Class;  ///< case class, e.g. "shape", "direction"
  std::string Case;   ///< the worst case of the class
  std::string Check;  ///< what was compared
  double Worst = 0;   ///< worst relative error found
  double Tolerance = 0; ///< the threshold the tests apply
  int Count = 0;      ///< cases run
  /// Cases left out because no screen of the harness resolves them (pixels coarser than half the
  /// projected lattice step, or more than 1280 pixels across), counted so that none goes unseen.
  int LeftOut = 0;
  std::string LeftOutCases; ///< their names, "; "-separated (the first 8)
};

struct Options
{
  int Scale = 1;          ///< 1: test sizes; larger: bigger volumes and denser sweeps
  ParallelFor Parallel;
};

/// Run every case class.
std::vector<Result> RunAll(const Options& options);

/// The case classes one by one.
Result Directions(const Options& o);   ///< dense sphere, axes, planes, 1e-15..1e-6 rad, reversal
Result Shapes(const Options& o);       ///< 1x1x1, 1xNxN, 2x3x5, primes, thin slabs, 1:100, origin 1e6
Result Values(const Options& o);       ///< constant, +-1e30, 1e-30, denormals, 1e8 + noise
Result Parameters(const Options& o);   ///< h 1/16..16, every level, every grid degree, both methods
Result Linearity(const Options& o);    ///< linearity and shift consistency
Result Accumulation(const Options& o); ///< float against double accumulation, 1024-deep sums
} // namespace stress
} // namespace wsplat
#endif
