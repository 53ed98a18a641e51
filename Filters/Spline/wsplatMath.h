// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatMath.h
 * @brief Small shared numerics of every stage (no VTK types): pi, integer division rounded down,
 * and tabulated Gauss-Legendre rules.
 *
 * GaussRuleOf(n) is the n-point Gauss-Legendre rule on [-1, 1] (n in [1, 8], exact for
 * polynomials of degree 2n - 1), from tables to 20 digits. GaussLegendre(n) in wsplatLineKernels.h
 * computes rules of up to 64 points instead.
 *
 * Thread safety: constants and pure functions.
 */
#ifndef wsplatMath_h
#define wsplatMath_h

namespace wsplat
{
constexpr double Pi = 3.14159265358979323846;

/// floor(a / b) for b > 0.
inline long long FloorDiv(long long a, long long b)
{
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
/// ceil(a / b) for b > 0.
inline long long CeilDiv(long long a, long long b)
{
  return -FloorDiv(-a, b);
}
/// a mod b in [0, b) for b > 0.
inline long long FloorMod(long long a, long long b)
{
  return a - b * FloorDiv(a, b);
}

/// Nodes X and weights W of an N-point Gauss-Legendre rule on [-1, 1].
struct GaussRule
{
  int N;
  double X[8], W[8];
};

/// The n-point rule, n in [1, 8].
inline const GaussRule& GaussRuleOf(int n)
{
  static const GaussRule rules[8] = {
    { 1, { 0 }, { 2 } },
    { 2, { -0.57735026918962576451, 0.57735026918962576451 }, { 1, 1 } },
    { 3, { -0.77459666924148337704, 0, 0.77459666924148337704 },
      { 0.55555555555555555556, 0.88888888888888888889, 0.55555555555555555556 } },
    { 4,
      { -0.86113631159405257522, -0.33998104358485626480, 0.33998104358485626480,
        0.86113631159405257522 },
      { 0.34785484513745385737, 0.65214515486254614263, 0.65214515486254614263,
        0.34785484513745385737 } },
    { 5,
      { -0.90617984593866399280, -0.53846931010568309104, 0, 0.53846931010568309104,
        0.90617984593866399280 },
      { 0.23692688505618908751, 0.47862867049936646804, 0.56888888888888888889,
        0.47862867049936646804, 0.23692688505618908751 } },
    { 6,
      { -0.93246951420315202781, -0.66120938646626451366, -0.23861918608319690863,
        0.23861918608319690863, 0.66120938646626451366, 0.93246951420315202781 },
      { 0.17132449237917034504, 0.36076157304813860757, 0.46791393457269104739,
        0.46791393457269104739, 0.36076157304813860757, 0.17132449237917034504 } },
    { 7,
      { -0.94910791234275852453, -0.74153118559939443986, -0.40584515137739716691, 0,
        0.40584515137739716691, 0.74153118559939443986, 0.94910791234275852453 },
      { 0.12948496616886969327, 0.27970539148927666790, 0.38183005050511894495,
        0.41795918367346938776, 0.38183005050511894495, 0.27970539148927666790,
        0.12948496616886969327 } },
    { 8,
      { -0.96028985649753623168, -0.79666647741362673959, -0.52553240991632898582,
        -0.18343464249564980494, 0.18343464249564980494, 0.52553240991632898582,
        0.79666647741362673959, 0.96028985649753623168 },
      { 0.10122853629037625915, 0.22238103445337447054, 0.31370664587788728734,
        0.36268378163157143168, 0.36268378163157143168, 0.31370664587788728734,
        0.22238103445337447054, 0.10122853629037625915 } },
  };
  return rules[n - 1];
}
} // namespace wsplat

#endif
