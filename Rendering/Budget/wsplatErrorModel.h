// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatErrorModel.h
 * @brief The error of a frame before it is rendered, for every level and grid step, and the
 * cheapest configuration that meets an error budget (no VTK types).
 *
 * Contract. The relative L2 error of the image of level j on a grid of step h against the level-0
 * X-ray P f_0 is modelled as e(j, h)^2 = T_j^2 + G_j(h)^2 + F^2 (F the float rounding floor):
 *
 * - T_j = ||P (f_0 - f_j)|| / ||P f_0||, the dropped details as the view sees them. For the three
 *   lattice axes it is exact: the X-ray of a level along an axis is the 2D spline of its
 *   coefficients summed along that axis (shares included); the level-j one is refined to the
 *   level-0 lattice with the two-scale filter and the energies of the 2D splines are exact (Gram
 *   sequence b^{2n+1}). A view t gets the axis energies weighted by t_a^2 (t in lattice axes),
 *   times the ratio of SpectralLoss for the view to the same weighting of it for the axes: the
 *   projection onto level j in frequency (in-band attenuation, and the images of every input
 *   frequency one coarse period away, each landing where it lands, not at its source), integrated
 *   over the view's plane against the 3D power spectrum of level 0 (its low band from the 3D FFT
 *   of level 2). An oblique plane misses the images of a smooth object that an axis plane
 *   contains, which is most of the direction dependence.
 * - G_j(h) is eq. (10) with the data's spectrum in place of one splat's: with nu = A_j^T w,
 *
 *     G^2 = int E_grid(B^T w) |C_j^(nu)|^2 |beta^(nu)|^2 dw / int |C_j^(nu)|^2 |beta^(nu)|^2 dw
 *
 *   over the screen plane (Fourier slice theorem), B the grid basis (the slice grid of the view,
 *   or h_j I for a screen-aligned grid), E_grid = 1 - prod_a (1 - E(xi_a)) the tensor form of
 *   eq. (11), and |C_j^|^2 the coefficients' power spectrum, taken from the coordinate plane
 *   nearest to each frequency: the 2D FFT of that axis projection (tapered next to the volume's
 *   faces, block-averaged to at most 64 x 64 bins), so that axes of different smoothness (a CT's
 *   slices against its in-plane voxels) keep their own high band (the radial average of the three
 *   planes, Spectrum(), gave the in-plane axes the slices' and put a chest CT's level-0 prediction
 *   6-8x above the measured error), plus the face sheets (FaceSpectrum: the jumps of data that fill
 *   the volume to its faces, on the lines and planes of frequency normal to the faces). Off its
 *   plane k (|nu_k| > 0) the plane's spectrum splits in two (PlaneDensity): the sheet, what runs
 *   through the box along k (a CT's table and field of view along z), |C^|^2 on the plane less
 *   the background at nu_k = 2 pi / N_k (modulated axis sums), over |nu_k| < pi / N_k only,
 *   averaged over each quadrature cell; and the background, scaled off the plane by the axis
 *   profile (AxisProfiles: the high-passed lines along k, by 1D DFT). The plane's value alone
 *   spread the sheet over the whole wedge of frequencies nearest to the plane: a chest CT's
 *   oblique level 0 (parallel, h 1) modelled 7.6e-4 against 1.16e-4 measured, now 2.0e-4 (the
 *   exact 3D spectrum gives 1.17e-4). A parallel
 *   view along a lattice axis on a slice grid of step 1 / M holds the level's X-ray exactly: its G
 *   is scaled by the slices' spread (GridError).
 *
 * The cost of a frame is modelled from the splat count, the stencil size and the grid nodes
 * (constants measured on the 2-core development machine, docs/budget.md; only their ratios
 * matter here). Cost of the model itself: Build about 0.25 s for 192^3 and 0.45 s for a 512 x 512 x 133
 * CT on 2 cores (once per pyramid);
 * ChooseFrame about 40 ms serial for four levels (quadratures of the view's plane per level),
 * so interactive callers re-use a choice while the view direction stays within a few degrees.
 *
 * Thread safety: ErrorModel is immutable after Build; its methods are const.
 */
#ifndef wsplatErrorModel_h
#define wsplatErrorModel_h

#include "wsplatLevelView.h"
#include "wsplatParallel.h"
#include "wsplatScreen.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace wsplat
{
struct PerspectiveCamera;
struct PerspectiveSliceGrid;
class ErrorModel
{
public:
  /// Build from the levels 0..L-1 of one pyramid (their views, shares and lattice origins).
  void Build(const std::vector<LevelView>& levels, const VolumeGeometry& geometry, int splatDegree,
    const ParallelFor& pf = ParallelFor());
  /**
   * The same model for a volume distributed in slabs along its third axis (MPI): `levels` are this
   * process's owned slices of each level (Size[2] = 0 when it owns none), with First in the whole
   * volume's lattice, and `geometry` is the whole volume's. The axis projections and the 3D
   * spectra are summed over the processes with `sum`, their lattice windows agreed with `min`;
   * every process must call it and gets the single-process model.
   */
  void Build(const std::vector<LevelView>& levels, const VolumeGeometry& geometry, int splatDegree,
    const ParallelFor& pf, const std::function<void(std::vector<double>&)>& sum,
    const std::function<void(std::vector<double>&)>& min);

  int Levels() const { return static_cast<int>(this->Axis.size()); }
  /// T_j of a view: the exact axis values weighted by t_a^2, times the ratio of SpectralLoss for
  /// the view to the same weighting of SpectralLoss for the axes.
  double Truncation(int level, const ScreenFrame& frame) const;
  /// The exact axis values weighted by t_a^2 (t the view direction in lattice axes).
  double Truncation(int level, const glm::dvec3& t) const;
  /// T_j of a screen: Truncation(level, Frame) for parallel rays; for a cone beam the RMS of it
  /// over the directions of the rays where the X-ray's energy lies (RayFrames: 2 x 2 nodes, 4 x 4
  /// where the four frames' values differ by more than TruncationRefineRatio).
  /// Structures that lie along the central ray (a CT's table and skin seen edge-on) project
  /// coherently there and not along the rays beside it: on a chest CT (AP, 600 mm) level 1 loses
  /// 5x less energy than the parallel view along the same axis, and a parallel view tilted by 8
  /// degrees shows it too. The loss falls within a degree or two of edge-on, so the rule needs more
  /// nodes than the grid terms: with 2 x 2 the oblique view's frames at +-1 spread came within 2
  /// degrees of the CT's slices (their values 5.8e-3 and 1.5e-2 at level 1) and levels 1-2 were
  /// modelled 2.1x above the measured error (16 frames: 0.9-1.1x).
  double Truncation(int level, const Screen& screen, const ParallelFor& pf = ParallelFor()) const;
  static constexpr double TruncationRefineRatio = 1.5;
  /**
   * The view frames whose average stands for a cone beam's: the rays through the centre of level
   * 0's X-ray energy offset along both screen axes by the nodes of the `nodes`-point Gauss rule of
   * a normal distribution of its spread (2: +-1, weights 1/2; 4: +-0.742 and +-2.334), as a
   * product; each frame keeps the screen's Y made orthogonal to its ray. One frame of weight 1
   * for parallel rays.
   */
  std::vector<std::pair<double, ScreenFrame>> RayFrames(const Screen& screen, int nodes = 2) const;
  /**
   * The loss of the L2 projection onto level j as the view's plane sees it (the direction
   * dependence of T_j): with the incoherent-phase model of the projection in frequency, the error
   * at a frequency w of the plane is the in-band attenuation (1 - |beta^|^2/A)^2 |F0(w)|^2 plus
   * the images |beta^(nu)|^2 |beta^(nu + 2 pi k)|^2 / A(nu)^2 |F0(w + 2 pi k / 2^j)|^2 of the
   * input frequencies one coarse period away (nu = 2^j w, k in {-1, 0, 1}^3 \ 0): an image lands
   * on the plane only where the plane passes near its source, which makes smooth data lose far
   * less along oblique views than along the axes. |F0|^2 is the level-0 spline's 3D power spectrum:
   * at low frequencies from the 3D FFT of a coarse level (LowBand), elsewhere from the 3D FFT of
   * level 0 when it fits 64^3 (FullBand), else the isotropic one.
   */
  double SpectralLoss(int level, const ScreenFrame& frame) const;
  /// |F0(nu)|^2, the power spectrum of the level-0 spline at lattice frequency nu (any, not wrapped).
  double SpectrumAt(const glm::dvec3& nu, const glm::dvec3* spread = nullptr) const;
  /**
   * The face sheets' part of the power spectrum of level j's coefficients at lattice frequency nu
   * of that level: sum over axes a and both faces of |J^(nu_b, nu_c)|^2 Z(nu_a), J the faces' mean
   * coefficients over the FaceZone slices next to them and Z the transform of the zone's profile
   * 1 - W. The planes' spectra (Spectrum) are taken after the taper W, so that a volume the data
   * fill to its faces (a cropped CT, a box of noise) puts the faces' jumps here, on the lines and
   * planes of frequency where they lie, and not into the isotropic spectrum that every view's plane
   * would see. 0 where the data vanish at the faces.
   */
  double FaceSpectrum(int level, const glm::dvec3& nu) const;
  /// Slices of a level next to each face that the taper W (raised cosine) rolls off.
  static constexpr int FaceZone = 4;
  /// T_j along lattice axis a (exact).
  double AxisTruncation(int level, int axis) const;
  /// G_j(h) on the grid of a render: the view's slice grid with steps targets (lattice steps of
  /// level j), or a screen-aligned grid of world step H when `sliceGrid` is false. A parallel view
  /// along a lattice axis on a slice grid of step 1 / M holds the level's X-ray exactly: there the
  /// error falls to the share the slices' spread leaves (SliceCoherence in wsplatErrorModel.cxx), unless
  /// `phaseAverage` asks for eq. (11)'s average over the grid's phases (cone beams, whose slices are
  /// magnified apart).
  double GridError(int level, const ScreenFrame& frame, int gridDegree, double step, bool sliceGrid,
    bool phaseAverage = false) const;
  /// GridErrors of a screen: for a cone beam the RMS over RayFrames, each with eq. (11)'s phase
  /// average (the slices are magnified apart); for parallel rays GridErrors of its frame.
  std::vector<double> PerspectiveGridErrors(int level, const Screen& screen, int gridDegree, const std::vector<double>& steps,
    bool sliceGrid, const ParallelFor& pf = ParallelFor()) const;
  /**
   * The grid term of a screen's frame at grid steps h: for a cone beam the RMS over the splats
   * where the X-ray's energy lies (EnergySplats: magnification m = D / z, the centre weighted 1/4
   * and 1.5 spreads along each axis 1/8 each) of the grid error each sees at its own h / m, as
   * PerspectiveGridErrors at h / GridMagnification; PerspectiveGridErrors for parallel rays.
   */
  std::vector<double> MagnifiedGridErrors(int level, const Screen& screen, int gridDegree, const std::vector<double>& steps,
    bool sliceGrid, const ParallelFor& pf = ParallelFor()) const;
  /// The magnification at which one grid error stands for the RMS of those of the energy splats:
  /// the power mean (sum w m^-p / sum w)^(-1/p), p = 2 (n + 1) for a grid of degree n (its error
  /// falls as (h / m)^(n + 1) below its band); 1 for parallel rays.
  double GridMagnification(const Screen& screen, int gridDegree) const;
  /// GridError for several grid steps at once (the data's spectrum on the view's plane is shared).
  std::vector<double> GridErrors(int level, const ScreenFrame& frame, int gridDegree, const std::vector<double>& steps,
    bool sliceGrid, bool phaseAverage = false) const;
  /// e(j, h) for a screen: Predict on the slice grid for parallel screens; for a perspective one
  /// (wsplatPerspective.h) the grid term of MagnifiedGridErrors, the resampling's and the
  /// neglected terms of the path the renderer takes (Perspective) added.
  /// `pf` runs a cone beam's ray frames (RayFrames) in parallel; the result does not depend on it.
  double Predict(int level, const Screen& screen, int gridDegree, double step, const ParallelFor& pf = ParallelFor()) const;
  /**
   * What the local affine splats of a perspective screen leave out, relative L2 on the image: to
   * fourth order in frequency, (w^T dC w)^2 / 8 + dk4(w) / 24 per splat (dC: the change of
   * covariance the heat step makes to first order only; dk4: the change of the fourth cumulant
   * with the magnification), weighted by the data's power on the view's plane; the worst of the
   * splats where the X-ray's energy lies (the centre and spread of level 0's axis projections,
   * squared), in RMS. 0 for a parallel screen.
   */
  double PerspectiveError(int level, const Screen& screen) const;
  /// The least magnification D / z of the splats where level 0's X-ray energy lies (1 for a
  /// parallel screen; SamplingMargin's pixel; the grid terms take every splat's, MagnifiedGridErrors).
  double EnergyMagnification(const Screen& screen) const;
  /// Whether the renderer draws level j of a perspective screen on the perspective slice grid
  /// (wsplatPerspectiveSlices.h) rather than the cone-beam kernel table, and that grid.
  bool PerspectiveSlices(int level, const Screen& screen, PerspectiveSliceGrid* grid = nullptr) const;
  /**
   * What the perspective slice grid leaves out, relative L2 on the image: what its ray-direction
   * step (H), to second order with the smear's fourth cumulant, leaves of the exact smear, per splat
   * beta^(w . v) / beta^(w . v_0) - (1 - c / 2 + c^2 / 8 + k4 ((w . v)^4 - (w . v_0)^4) / 24),
   * c = w^T dC w (v, v_0: the smear of the ray through the splat and of the reference ray on the
   * screen, dC = (n+1)/12 (v v^T - v_0 v_0^T), k4 = -(n+1)/120), weighted by the data's power on the
   * view's plane (PlanePoints: directional); the splats where the X-ray's energy lies, in RMS.
   * (Until issue 38 the next order's Taylor terms, which the renderer corrects: 5x above the
   * measured floor on a chest CT.)
   */
  double PerspectiveSliceError(int level, const Screen& screen) const;
  /**
   * What resampling the slices onto their unit lattices (wsplatPerspectiveSlices.h, step 1) adds, per
   * grid step h: the slices' splines projected onto a lattice of another step (mu / h against it)
   * lose what an in-plane grid of step h / m would, GridError along the slice axis, and the final
   * grid projection keeps part of it; measured on the blobs 128^3 (D 1.6 widths, levels 0-1, h 1/2
   * and 1): 0.41-0.47 of that in-plane error (level 2: 0.14-0.84), so 0.45 of it, times the share of
   * a phase cycle the resampled lattices drift through where the X-ray's energy lies,
   * min(1, |mu_max - mu_min| / h x its lateral spread): none for a far camera. Zero for parallel
   * screens and the table path.
   */
  std::vector<double> PerspectiveResampleErrors(int level, const Screen& screen, int gridDegree,
    const std::vector<double>& steps) const;
  /// The terms of a perspective screen's e(j, h) besides T_j and G_j(h / m): whether the slice grid
  /// draws it, the neglected terms (PerspectiveSliceError or PerspectiveError) and the floor.
  struct PerspectiveTerms
  {
    bool Slices = false;
    double Neglected = 0, Floor = 0;
  };
  PerspectiveTerms Perspective(int level, const Screen& screen) const;
  /**
   * The factor by which ChooseFrame wants the modelled error below the budget on `screen`: the
   * model gives the image's continuous L2 error, the budget is for its pixels, and where the
   * details lie in few pixels the sampled error strays from the continuous one (a small fog at
   * pixels of 4 voxels: 0.57-1.6x of it as the screen shifts by half a pixel). With N the pixels
   * that carry the error, the participation ratio (sum d^2)^2 / sum d^4 of level 1's axis
   * residuals d in level-0 cells times min(1, cell / pixel area), the sampled energy spreads by
   * about sqrt(2 / N): the margin is sqrt(1 + 2 sqrt(2 / N)) (two spreads), at most 2; 1 without
   * a level 1. MNI template at pixels of 4 voxels: 1.12; the fog: 1.49; 1.03-1.14 at 1 voxel.
   */
  double SamplingMargin(const Screen& screen) const;
  /// Modelled seconds of a frame of level j, grid step h on `screen` (FrameCost).
  double Cost(int level, const Screen& screen, double step) const;
  /// e(j, h) = sqrt(T^2 + G^2 + F^2), F = RoundingFloor.
  double Predict(int level, const ScreenFrame& frame, int gridDegree, double step, bool sliceGrid) const;

  /// The radial power spectrum of level j's coefficients (bins of |nu| over [0, pi sqrt 2]).
  const std::vector<double>& Spectrum(int level) const { return this->Radial[level]; }
  static constexpr int Bins = 96;
  /// F: the float pipeline's own rounding (float slice correlations and image), relative L2 per
  /// frame; measured: two level-0 frames of the blobs at h 1/4 and 1/8 differ by 7.7e-8 where the
  /// grid terms give 2e-8, i.e. about 5.5e-8 each (docs/budget.md).
  static constexpr double RoundingFloor = 5.5e-8;
  /// The kernel table's own error (Q = 32 phases per grid step, bilinear), relative L2 per frame
  /// of the perspective screens that use it; measured: the blobs 128^3 along (0.48, -0.36, 0.8)
  /// give 9.5e-6 with the table and 2.8e-6 with the slice stencils, i.e. about 9e-6 (docs/method.md);
  /// 4x that per level above 1, where the renderer halves Q.
  static constexpr double TableFloor = 9e-6;
  /// The perspective slice grid's own rounding, relative L2 per frame: its float stencil sums pass
  /// through two Gram inverses (the resampled lattices' and the grid's), the first preconditioned
  /// (wsplatPerspectiveSlices.h); measured: the same frame from eight blocks and from the whole
  /// level (their float sums grouped differently) differ by 4.9e-7, i.e. about 3.5e-7 each; 5e-7.
  static constexpr double PerspectiveRoundingFloor = 5e-7;
  /// TableFloor at level j of a perspective screen: 4x per level above 1, where the renderer halves Q.
  static double PerspectiveTableFloor(int level) { return TableFloor * std::ldexp(1.0, 2 * std::max(0, level - 1)); }

private:
  struct PerAxis
  {
    std::array<double, 3> Energy0{ { 0, 0, 0 } };    // ||P_a f_0||^2 (world units)
    std::array<double, 3> EnergyDiff{ { 0, 0, 0 } }; // ||P_a (f_0 - f_j)||^2
  };
  std::vector<PerAxis> Axis;
  std::vector<std::vector<double>> Radial;
  // Per level and axis a: the 2D power spectrum of the axis-a projection (block-averaged to at
  // most 64 x 64 bins over the lattice frequencies of its axes U, V), the directional high band.
  std::vector<std::array<std::vector<float>, 3>> PlanePower;
  // The same of the 3D spectrum at nu_a = +-2 pi / N_a (N_a: the level's size along a), the first
  // zero of the box's transform along a: the power off the plane. What lies on the plane beyond it
  // (PlanePower - PlaneBackground) is a sheet of thickness 2 pi / N_a in nu_a: the structures that
  // run through the box along a (a CT's table and spine along z), which a view at an angle to a
  // sees in a line of its plane only (PlaneDensity).
  std::vector<std::array<std::vector<float>, 3>> PlaneBackground;
  // Per level and axis a: how the power at high in-plane frequencies falls off the plane with nu_a
  // (AxisProfiles; PlaneDensity scales the background by Profile(|nu_a|) / Profile(2 pi / N_a)).
  std::vector<std::array<std::vector<double>, 3>> AxisProfile;
  double OffPlaneDecay(int level, int axis, double nu) const;
  /// |C_j^(nu)|^2 from the plane tables (nu wrapped; spread: the quadrature cell's extent in each
  /// nu_a, over which the sheet is averaged), the face sheets included.
  double DirectionalPower(int level, const glm::dvec3& wrapped, const glm::dvec3& spread) const;
  std::vector<std::array<std::array<int, 2>, 3>> PlaneBins;
  std::vector<std::array<double, 3>> AxisLoss; // SpectralLoss of the three axis views, per level
  // 3D power spectra of coefficients (periodic tables of P[0] x P[1] x P[2] frequencies): LowBand
  // |C_s^|^2 of a coarse level s, the low band of |F0|^2 at a fine frequency resolution; FullBand
  // |C_0^|^2 of level 0 when it fits 64^3 (every other frequency; else the isotropic spectrum).
  struct Band
  {
    std::vector<float> Power;
    std::array<int, 3> P{ { 0, 0, 0 } };
    std::array<int, 3> Log2{ { 0, 0, 0 } };
  } LowBand, FullBand;
  // FaceSpectrum's tables per level: |J^|^2 of the faces low and high along axis a (Power[2 a + side])
  // on periodic P[a][0] x P[a][1] tables of the face's axes (b, c) = (U, V) of axis a; Zone slices.
  // Both[a]: the two faces' tables of axis a added (FaceSpectrum interpolates their sum); Profile[a]:
  // the autocorrelation r_d of the zone's weights 1 - W, so that Z(nu) = r_0 + 2 sum_d r_d cos(d nu).
  struct FaceSheets
  {
    std::array<std::vector<float>, 6> Power;
    std::array<std::vector<float>, 3> Both;
    std::array<std::vector<double>, 3> Profile;
    std::array<std::array<int, 2>, 3> P{ { { { 0, 0 } }, { { 0, 0 } }, { { 0, 0 } } } };
    std::array<int, 3> Zone{ { 0, 0, 0 } };
  };
  std::vector<FaceSheets> Faces;
  double PlaneDensity(int level, const glm::dvec2* a, double wu, double wv, double du, double dv, glm::dvec3& nu) const;
  /// The quadrature of the view's plane for level j's lattice (PlaneNodes) with the data's power
  /// there (PlaneDensity: directional, faces included) times the nodes' weights: (wu, wv, f), f > 0.
  /// The weights of GridErrors and PerspectiveSliceError (PerspectiveError, the kernel table's,
  /// keeps the isotropic spectrum).
  std::vector<std::array<double, 3>> PlanePoints(int level, const ScreenFrame& frame) const;
  /// Faces of every level (zOffsets: each level's first slice here in the whole level; sum set when
  /// distributed: every process must call it).
  void BuildFaceSheets(const std::vector<LevelView>& levels, const std::vector<long long>& zOffsets,
    const std::function<void(std::vector<double>&)>* sum, const ParallelFor& pf);
  /// LowBand, FullBand and AxisLoss (after the faces and the radial spectra; the same arguments).
  void BuildBands(const std::vector<LevelView>& levels, const std::vector<long long>& zOffsets,
    const std::function<void(std::vector<double>&)>* sum, const ParallelFor& pf);
  // |beta^n(x)|^2 and the Gram symbol A(x) = sum_k |beta^n(x + 2 pi k)|^2 tabulated on [0, Range]
  // (even functions; linear interpolation, direct evaluation beyond), for the quadratures above.
  struct Tables
  {
    std::vector<double> Beta2, Gram;
    double Step = 0, Range = 0;
    int Degree = -1;
    double B2(double x) const;
    double A(double x) const;
  } Table;
  glm::dvec3 LatticeDirection(const glm::dvec3& t) const;
  std::vector<std::pair<double, glm::dvec2>> EnergySplats(const PerspectiveCamera& camera, std::vector<double>& weights) const;
  std::vector<std::array<int, 3>> Log2Step;
  std::vector<std::array<std::size_t, 3>> Sizes;
  std::vector<std::array<long long, 3>> Firsts; // lattice index of each level's first coefficient
  VolumeGeometry Geometry;
  glm::dvec3 EnergyCentre{ 0.0 }, EnergySpread{ 0.0 }; // of level 0's X-ray energy, lattice units
  std::array<double, 3> DetailCells{ { 0, 0, 0 } };     // SamplingMargin: level-0 cells of the details
  std::array<double, 3> CellArea{ { 0, 0, 0 } };        // world area of a level-0 cell, per axis view
  int Degree = 3;
};

/// A configuration of a frame and its modelled error and cost.
struct FrameChoice
{
  int Level = 0;
  double Step = 1.0;
  double PredictedError = 0.0;
  double Cost = 0.0; ///< modelled seconds (this machine's constants)
  bool BudgetMet = true; ///< false: no configuration meets the budget; this is the most accurate one
  double SamplingMargin = 1.0; ///< met means PredictedError x SamplingMargin <= budget (ErrorModel::SamplingMargin)
};

/// Modelled seconds of a frame: level j with `coefficients` to splat, `slices` slices, grid step h
/// = P / M (lattice steps; `classes` = P) and `nodes` grid nodes, on `pixels` pixels.
double FrameCost(double coefficients, double slices, double step, double nodes, double pixels, int classes = 1);

/**
 * The one decision of level and grid step from an error budget (the CLI, the mapper and the
 * ParaView representation call it): the cheapest (level, h) among levels [minLevel, maxLevel] and
 * h in {1/4, 1/3, 1/2, 1, 2} (the other snapped steps in [1/4, 2], 2/3, 3/4, 4/3 and 3/2, are
 * slower than the next finer of these and less accurate) whose predicted error is at most
 * `budget`; when none is, the most accurate one with BudgetMet false. Callers pass minLevel 0: a
 * zoomed-out screen's coarse levels are cheaper and win where they meet the budget, so the screen
 * footprint never overrides it. The error is against the level-0 X-ray sampled at the same pixels:
 * a configuration meets the budget when its predicted error times the screen's SamplingMargin does.
 */
FrameChoice ChooseFrame(const ErrorModel& model, const Screen& screen, int gridDegree, int minLevel, int maxLevel,
  double budget, const ParallelFor& pf = ParallelFor());
/// The same with the grid step fixed to `step` (levels only).
FrameChoice ChooseFrame(const ErrorModel& model, const Screen& screen, int gridDegree, int minLevel, int maxLevel,
  double budget, double step, const ParallelFor& pf = ParallelFor());

/**
 * The footprint level of a screen without an error budget: the coarsest level whose voxels its
 * pixels still resolve, floor(log2(pixel / voxel)) with voxel the shortest lattice step of level 0
 * in world units (the columns of LatticeMatrix), and 0 where the pixels are not larger. The mapper
 * (FootprintLevel) and `wsplat render --level auto` under mpirun (Method 1) call it.
 */
int FootprintLevel(const VolumeGeometry& g, double pixel);
} // namespace wsplat
#endif
