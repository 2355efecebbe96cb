#pragma once
// The refinement pipeline both solvers share (docs/backend.md): build the subproblem (pairs,
// dynamic links, terms), solve, rebound on new collisions, double the collision weights when the
// converged curve still collides, then the dense check, re-timing and fallbacks. Derived
// classes only provide one numerical solve.
#include <Eigen/Core>
#include <string>

#include "stwp/backend/refine_options.hpp"
#include "stwp/backend/refine_problem.hpp"
#include "stwp/backend/refine_result.hpp"
#include "stwp/backend/refine_terms.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/solver_status.hpp"

namespace stwp::backend {

/// Everything one numerical solve needs.
struct SolveInput {
  const RefineProblem* problem = nullptr;
  const RefineOptions* options = nullptr;
  const TermList* terms = nullptr;  ///< terms touching a free control point
  ControlLayout layout{0};
  int max_iterations = 0;    ///< for this solve (options and budget combined), >= 1
  double max_seconds = 0.0;  ///< wall clock left in the budget, > 0
};

class BsplineRefiner {
 public:
  virtual ~BsplineRefiner() = default;
  /// "ceres" or "ipopt".
  virtual std::string name() const = 0;
  /// The method used, e.g. "dense_qr" or "ipopt-mumps-exact".
  virtual std::string solver_name() const = 0;

  /// Refines problem.initial. Never throws for a failed or interrupted solve: the result's
  /// status says whether `spline` may be used, and `check` always describes `spline`.
  /// An invalid problem or invalid options give kInvalidInput with the field in `message`.
  /// Not thread-safe: use one refiner per thread.
  RefineResult Refine(const RefineProblem& problem, const Budget& budget = Budget());

  const RefineOptions& refine_options() const { return refine_options_; }

 protected:
  explicit BsplineRefiner(const RefineOptions& options) : refine_options_(options) {}
  /// Solver-specific option check (the shared RefineOptions are checked by Refine()).
  virtual bool SolverOptionsValid(std::string* error) const = 0;
  /// Iteration limit of one solve from the solver's options.
  virtual int max_iterations_per_solve() const = 0;
  /// True when the collision terms are penalties whose weights can be raised (Ceres); false
  /// when they are hard constraints (Ipopt), where only the added pairs matter.
  virtual bool uses_penalty_weights() const = 0;
  /// One solve from *q (2 x n, updated in place; fixed points must not change).
  virtual SolveReport Solve(const SolveInput& input, Eigen::Matrix2Xd* q) = 0;

  void set_refine_options(const RefineOptions& options) { refine_options_ = options; }

 private:
  RefineOptions refine_options_;
  GridPathSearch pair_search_;  // scratch of the pair search, kept between calls
};

/// Constraint violations of control points q against the active constraints (see
/// ConstraintViolation).
ConstraintViolation MeasureViolation(const RefineProblem& problem, const RefineOptions& options,
                                     const ActiveConstraints& active, const Eigen::Matrix2Xd& q);

/// The fallback "one-shot quintic": from the spline's start state (position, velocity,
/// acceleration) to its end position at rest, as a quintic polynomial of duration >= the
/// initial duration and long enough for the limits, fitted as a cubic B-spline at span ts.
UniformBspline QuinticToTarget(const UniformBspline& initial, const KinematicLimits& limits);

}  // namespace stwp::backend
