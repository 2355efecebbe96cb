#pragma once
// Smoothing and re-timing of the hybrid A* trajectory as a cubic uniform B-spline
// (docs/global.md#smoothing-and-re-timing-bsplinesmoother).
//
// 1. Sample the kinodynamic trajectory uniformly in time (knot span ~ control_point_spacing /
//    v_max) and least-squares fit a cubic B-spline (UniformBspline::FitCubic).
// 2. Fix the first and last three control points so the spline starts exactly at
//    (start, start velocity, zero acceleration) and ends at (end, end velocity, zero
//    acceleration), and optimise the others with Ceres (one residual block per term):
//      jerk        sqrt(lambda_smooth) (Q[i+3] - 3Q[i+2] + 3Q[i+1] - Q[i])
//      clearance   sqrt(lambda_clearance) max(0, safe_distance - d(p(t_j))), d the inflated
//                  ESDF when a map cell is <= r / 4, else the raw ESDF - r (r = robot radius;
//                  centre-based inflation is coarse at fewer cells per radius)
//                  at samples_per_span points per knot span
//      feasibility sqrt(lambda_feasibility) max(0, |V_i| - v_max), max(0, |A_i| - a_max) on
//                  the velocity / acceleration control points.
// 3. Check the result densely (MinSplineDistance: the exact robot-disc clearance against the
//    blocked squares >= min_clearance, inside the map); on failure double lambda_clearance and
//    solve again ("rebound", at most max_rebounds times), then fall back to the unsmoothed fit and
//    finally to a spline whose control points are dense samples of the original trajectory.
// 4. Re-time uniformly (UniformBspline::RetimeToLimits) so the velocity and acceleration
//    control points, and hence the curve, satisfy v_max and a_max.
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/bspline.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/solver_status.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/global/double_integrator.hpp"

namespace stwp {

/// Solver of the smoothing problem. The normal equations are banded: our own Levenberg-
/// Marquardt on the band (chain_least_squares.hpp) is the default; the Ceres trust-region
/// solvers are kept for comparison (for the few hundred unknowns of a global path Eigen's
/// sparse Cholesky is the cheapest of them).
enum class SmootherLinearSolver {
  kBandedLevenbergMarquardt,  ///< SolveChainLeastSquares (banded Cholesky, no Ceres set-up)
  kEigenSparseCholesky,  ///< SPARSE_NORMAL_CHOLESKY with EIGEN_SPARSE
  kSuiteSparseCholesky,  ///< SPARSE_NORMAL_CHOLESKY with SUITE_SPARSE (CHOLMOD)
  kDenseQr,              ///< DENSE_QR (small problems, reference)
};
/// The names of SmootherLinearSolver's values: ToString and FromName read only this table.
inline constexpr EnumName<SmootherLinearSolver> kSmootherLinearSolverNames[] = {
    {SmootherLinearSolver::kBandedLevenbergMarquardt, "banded_lm"},
    {SmootherLinearSolver::kEigenSparseCholesky, "eigen_sparse_cholesky"},
    {SmootherLinearSolver::kSuiteSparseCholesky, "suitesparse_cholesky"},
    {SmootherLinearSolver::kDenseQr, "dense_qr"},
};
inline const char* ToString(SmootherLinearSolver value) {
  return NameOf(kSmootherLinearSolverNames, value);
}

struct BsplineSmootherOptions {
  // The speed limit and the acceleration-norm limit are the robot's v_max and a_max
  // (RobotParams, passed to the constructor), not options.
  double control_point_spacing = 0.3;  ///< target control point spacing at v_max [m], > 0
  double lambda_smooth = 1.0;          ///< jerk weight, >= 0
  double lambda_clearance = 20.0;      ///< clearance weight, > 0
  double lambda_feasibility = 1.0;     ///< velocity / acceleration limit weight, >= 0
  double safe_distance = 0.2;          ///< clearance term active below this d [m] (see above)
  /// Accepted MinSplineDistance [m], >= 0; within a GlobalPlanner at most search.clearance / 2
  /// (which its trajectories keep at samples 2 clearance apart; GlobalPlannerOptions::IsValid
  /// names a larger value, it is not lowered).
  double min_clearance = 0.025;
  int samples_per_span = 3;            ///< clearance samples per knot span, >= 1
  int max_iterations = 20;             ///< solver iterations per solve, >= 1
  double function_tolerance = 1e-4;    ///< relative cost-change tolerance, > 0
  int max_rebounds = 3;                ///< extra solves with doubled lambda_clearance, >= 0
  /// Before fitting, straighten the path: greedy string pulling over the raw path with
  /// segments that keep shortcut_clearance (raw points kept where the path runs closer), each
  /// fit sample moved to the same arc-length fraction of the straightened path, so the
  /// search's speed profile (slow in turns) is kept. Removes the weave that the velocity
  /// lattice of the search leaves on straights.
  bool shortcut = true;
  double shortcut_clearance = 0.1;    ///< exact disc clearance kept by shortcuts [m]
  double shortcut_max_length = 10.0;  ///< longest shortcut segment [m], > 0
  bool optimize = true;               ///< false: fit and re-time only
  SmootherLinearSolver linear_solver = SmootherLinearSolver::kBandedLevenbergMarquardt;

  bool IsValid(std::string* error) const;
};

/// Which spline was kept.
enum class SmoothingOutcome {
  kSmoothed,       ///< the optimised spline passed the check
  kFitted,         ///< fallback: the unsmoothed least-squares fit passed the check
  kDenseFallback,  ///< fallback: dense-sample control points passed the check
  kFailed,         ///< nothing passed; the dense fallback is returned anyway
};
/// The names of SmoothingOutcome's values: ToString and FromName read only this table.
inline constexpr EnumName<SmoothingOutcome> kSmoothingOutcomeNames[] = {
    {SmoothingOutcome::kSmoothed, "smoothed"},
    {SmoothingOutcome::kFitted, "fitted"},
    {SmoothingOutcome::kDenseFallback, "dense_fallback"},
    {SmoothingOutcome::kFailed, "failed"},
};
inline const char* ToString(SmoothingOutcome value) {
  return NameOf(kSmoothingOutcomeNames, value);
}

struct SmoothingSummary {
  SmoothingOutcome outcome = SmoothingOutcome::kFailed;
  std::string message;
  int shortcut_vertices = 0;   ///< vertices of the straightened path (0 without shortcut)
  int solves = 0;              ///< Ceres solves (1 + rebounds used)
  int iterations = 0;          ///< Ceres iterations over all solves
  /// How the last solve ended (the vocabulary of RefineResult::solver_status too); kNotRun
  /// without optimisation.
  SolverStatus solver_status = SolverStatus::kNotRun;
  double initial_cost = 0.0;   ///< Ceres cost of the fitted spline in the first solve
  double final_cost = 0.0;     ///< Ceres cost at the end of the last solve
  double min_distance = 0.0;   ///< MinSplineDistance of the returned spline [m]
  double retime_factor = 1.0;  ///< new ts / fitted ts
  double time_s = 0.0;
  bool ok() const { return outcome != SmoothingOutcome::kFailed; }
};

/// Dense check of a spline against the rule of the smoother: a certified lower bound of the
/// exact clearance of the robot disc (StaticMap::SquareDistance - robot_radius) over the whole
/// curve: the smallest value at points s = min(half a cell, max(margin, 1 cm)) apart along the
/// curve, minus s / 2. Exact up to s / 2 where below `margin`, else some value >= margin; -inf
/// when a point leaves the map. A result >= 0 means the robot disc overlaps no blocked square
/// anywhere on the curve.
double MinSplineDistance(const StaticMap& map, const UniformBspline& spline, double margin);

class BsplineSmoother {
 public:
  /// Throws InputError for a null map, invalid options or an invalid robot (its v_max and
  /// a_max are the limits; the disc radius is the map's).
  BsplineSmoother(std::shared_ptr<const StaticMap> map, const RobotParams& robot,
                  const BsplineSmootherOptions& options);

  /// Smooths `trajectory` (non-empty). The spline starts at trajectory.Position(0) with the
  /// trajectory's start velocity and ends at its last position with its end velocity.
  UniformBspline Smooth(const PolynomialTrajectory& trajectory, const Budget& budget,
                        SmoothingSummary* summary) const;

  const BsplineSmootherOptions& options() const { return options_; }
  const RobotParams& robot() const { return robot_; }

 private:
  // Replaces the uniform-time samples by their images on the straightened path; returns the
  // number of its vertices.
  int ShortcutSamples(const PolynomialTrajectory& trajectory, std::vector<Vec2>* points) const;

  std::shared_ptr<const StaticMap> map_;
  BsplineSmootherOptions options_;
  RobotParams robot_;
};

}  // namespace stwp
