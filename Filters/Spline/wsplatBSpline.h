// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatBSpline.h
 * @brief Centred polynomial B-splines and the direct B-spline transform (no VTK types).
 *
 * Contract: beta^n is the centred B-spline of degree n, the (n+1)-fold
 * convolution of the unit box, supported on (-(n+1)/2, (n+1)/2), with
 * integral 1 and Fourier transform (sin(w/2)/(w/2))^(n+1) (paper eq. (5)).
 * Degrees 0..MaxDegree are supported; degrees above 11 are refused.
 *
 * The direct transform turns samples s(k) into coefficients c(k) of the
 * interpolating spline, sum_k c(k) beta^n(x-k) = s(x) at the integers, with
 * whole-sample symmetric (mirror) extension at both ends, s(-k) = s(k) and
 * s(N-1+k) = s(N-1-k). The causal initialisation sums the mirrored signal
 * over one period (2N-2 samples) or until |z|^k < 1e-19, so it is exact to
 * rounding for every length, unlike the tolerance-based start of
 * vtkImageBSplineInternals. Lines are filtered in double; float data are
 * converted line by line.
 *
 * References: M. Unser, A. Aldroubi, M. Eden, "B-spline signal processing,
 * part I/II", IEEE TSP 41(2), 1993; M. Unser, "Splines: a perfect fit for
 * signal and image processing", IEEE SPM 16(6), 1999.
 *
 * Thread safety: every function is reentrant; the 3D transform runs its lines
 * through the given ParallelFor.
 */
#ifndef wsplatBSpline_h
#define wsplatBSpline_h

#include "wsplatParallel.h"

#include <array>
#include <cstddef>
#include <vector>

namespace wsplat
{
namespace bspline
{
/// Highest degree supported by Value, SampledKernel and Poles.
constexpr int MaxDegree = 11;

/// Centred B-spline beta^n(x), n in [0, MaxDegree]; beta^0 is 1 on (-1/2, 1/2), 1/2 at +-1/2.
double Value(int n, double x);

/// First derivative of beta^n (n >= 1): beta^{n-1}(x+1/2) - beta^{n-1}(x-1/2).
double Derivative(int n, double x);

/// Integral of beta^n from -infinity to x.
double Integral(int n, double x);

/// Fourier transform of beta^n, (sin(w/2)/(w/2))^(n+1), eq. (5).
double FourierTransform(int n, double w);

/// Half-width K of the sampled kernel: b^n(k) is nonzero for |k| <= K = floor(n/2).
int KernelRadius(int n);

/// Sampled kernel b^n(k) = beta^n(k), k = -K..K (index k+K), exact rational values in double.
std::vector<double> SampledKernel(int n);

/// Fourier series of the sampled kernel, B^n(w) = sum_k b^n(k) exp(-i w k) (real, even, > 0).
double SampledKernelFourier(int n, double w);

/// Poles z_i in (-1, 0) of 1/B^n(z), sorted by decreasing |z|; empty for n < 2.
std::vector<double> Poles(int n);

/// Two-scale filter of odd degree n: beta^n(x/2) = sum_k u(k) beta^n(x-k), k = -(n+1)/2..(n+1)/2,
/// u(k) = 2^-n binom(n+1, k+(n+1)/2).
std::vector<double> TwoScaleFilter(int n);

/**
 * In-place direct transform of one line of n samples (mirror boundaries),
 * for a filter with the given poles: c = (b)^{-1} * s where b is the kernel
 * whose poles these are. n == 0 is a no-op, n == 1 leaves the sample as is.
 */
void DirectTransformLine(double* line, std::size_t n, const std::vector<double>& poles);
/// DirectTransformLine on `lanes` lines at once, stored interleaved: sample k of line w at
/// c[k lanes + w] (the same operations per line, in the same order: the same results).
void DirectTransformLines(double* c, std::size_t n, std::size_t lanes, const std::vector<double>& poles);
/**
 * The transpose of DirectTransformLine, in place: with mirror boundaries the interpolation matrix
 * B satisfies B^T = W B W^-1, W = diag(1/2, 1, ..., 1, 1/2) (the sample at either end stands for
 * one element of the (2n-2)-periodic extension, the inner ones for two), so the transpose of
 * c = B^-1 s is W B^-1 W^-1: the end samples doubled, DirectTransformLine, the ends halved.
 */
void DirectTransformLineTransposed(double* line, std::size_t n, const std::vector<double>& poles);

/**
 * In-place separable direct transform of a 3D array (x fastest), every line
 * filtered in double. Axes of length 1 are left alone.
 */
template <class T>
void DirectTransform3D(T* data, const std::array<std::size_t, 3>& dims, int degree,
  const ParallelFor& pf = ParallelFor());

/// Same, with explicit poles (e.g. of b^{2n+1} for a Gram-matrix solve).
template <class T>
void DirectTransform3DPoles(T* data, const std::array<std::size_t, 3>& dims,
  const std::vector<double>& poles, const ParallelFor& pf = ParallelFor());

} // namespace bspline
} // namespace wsplat
#endif
