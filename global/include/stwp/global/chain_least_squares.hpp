#pragma once
// Levenberg-Marquardt for nonlinear least squares over a chain of 2-D points (the control
// points of a spline) whose residual terms each touch at most four consecutive points.
//
// The normal matrix J^T J of such a problem is banded (half-bandwidth 7 in scalars), so each
// trust-region step costs O(points): the terms are evaluated straight into the band, which is
// factorised by a banded Cholesky. For the few hundred unknowns of a global path this is one
// to two orders of magnitude cheaper than a general sparse solver, whose per-solve set-up
// (symbolic analysis, block structures) dominates at this size.
//
// The method: minimise F(x) = 1/2 sum r_i(x)^2 over the free points. Columns of J are scaled
// once, at the start, by 1 / (1 + |column|) (Jacobi scaling); a step solves
// (J^T J + diag(J^T J) / radius) dx = -J^T r in the scaled variables (diagonal clamped to
// [1e-6, 1e32]); the step is taken when the actual decrease is at least 1e-3 of the decrease
// the linear model predicts, and the radius grows by 1 / max(1/3, 1 - (2 q - 1)^3) for gain
// ratio q; a rejected step divides it by a factor that doubles with every rejection in a row.
// Stops after max_iterations steps (taken or not), when a taken step changes the cost by at
// most function_tolerance * cost, when the gradient's max norm is below gradient_tolerance,
// when a step is below 1e-8 relative to x, or after max_seconds.
#include <limits>
#include <string>
#include <vector>

#include <ceres/cost_function.h>

#include "stwp/core/solver_status.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

/// One residual term: `function` reads points first .. first + k - 1 (k parameter blocks of
/// size 2, k <= 4). Not owned.
struct ChainTerm {
  const ceres::CostFunction* function = nullptr;
  int first = 0;
  /// The residuals are affine in the points (constant Jacobian, e.g. the jerk): their part of
  /// J^T J is accumulated once per solve instead of at every step.
  bool linear = false;
};

struct ChainLeastSquaresOptions {
  int max_iterations = 20;             ///< trust-region steps, >= 1
  double function_tolerance = 1e-4;    ///< relative cost change that ends the solve, > 0
  double gradient_tolerance = 1e-10;   ///< max-norm of the gradient that ends it, >= 0
  double max_seconds = std::numeric_limits<double>::infinity();  ///< wall-clock cap
};

struct ChainLeastSquaresSummary {
  /// kConverged (function, gradient or parameter tolerance, or a collapsed trust region),
  /// kIterationLimit, kTimeLimit, or kNumericalFailure (a residual not finite at the start, a
  /// Jacobian not finite later).
  SolverStatus status = SolverStatus::kNotRun;
  int iterations = 0;         ///< steps tried (taken or rejected) + 1 for the start
  int steps_taken = 0;
  double initial_cost = 0.0;  ///< F at the start
  double final_cost = 0.0;    ///< F at the returned points
  std::string message;
  /// The points hold a finite solution no worse than the start (SolveReport::ok's rule).
  bool ok() const { return SolveReport{status, iterations, message}.ok(); }
};

/// Optimises the points with index in [free_begin, free_end) of *points (a 2 x n matrix);
/// the others are held constant. Every term must touch at most four consecutive points.
/// A term whose Evaluate returns false makes that trial point invalid (step rejected; at the
/// start: kNumericalFailure).
ChainLeastSquaresSummary SolveChainLeastSquares(const std::vector<ChainTerm>& terms,
                                                int free_begin, int free_end,
                                                const ChainLeastSquaresOptions& options,
                                                Eigen::Matrix2Xd* points);

}  // namespace stwp
