#pragma once
// How a numerical optimisation ended: one vocabulary for the global smoother's solves
// (SmoothingSummary::solver_status) and the back-end refiner's (RefineResult::solver_status),
// mapped from the banded Levenberg-Marquardt, Ceres or Ipopt
// (docs/core-model.md#b-spline-optimisation-terms).
#include <string>

#include "stwp/core/enum_names.hpp"

namespace stwp {

enum class SolverStatus {
  kNotRun,            ///< nothing was solved (no free control point, or invalid input)
  kConverged,         ///< a convergence tolerance was met
  kIterationLimit,    ///< the iteration limit (options or budget) ended the solve
  kTimeLimit,         ///< the budget's wall clock ended the solve
  kInfeasible,        ///< the constraints could not be satisfied (Ipopt)
  kNumericalFailure,  ///< NaN, divergence, a failed line search or restoration
  kError,             ///< the solver itself failed (bad option, internal error, memory)
};
/// The names of SolverStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<SolverStatus> kSolverStatusNames[] = {
    {SolverStatus::kNotRun, "not_run"},
    {SolverStatus::kConverged, "converged"},
    {SolverStatus::kIterationLimit, "iteration_limit"},
    {SolverStatus::kTimeLimit, "time_limit"},
    {SolverStatus::kInfeasible, "infeasible"},
    {SolverStatus::kNumericalFailure, "numerical_failure"},
    {SolverStatus::kError, "error"},
};
inline const char* ToString(SolverStatus value) { return NameOf(kSolverStatusNames, value); }

/// What one numerical solve reports.
struct SolveReport {
  SolverStatus status = SolverStatus::kNotRun;
  int iterations = 0;
  std::string message;  ///< the solver's own words when it did not converge
  /// The solver returned finite points no worse than it started from (not run, converged or
  /// stopped by a limit); false for infeasible, numerical failure and error.
  bool ok() const {
    return status == SolverStatus::kNotRun || status == SolverStatus::kConverged ||
           status == SolverStatus::kIterationLimit || status == SolverStatus::kTimeLimit;
  }
};

}  // namespace stwp
