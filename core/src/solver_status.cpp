#include "stwp/core/solver_status.hpp"

namespace stwp {

const char* ToString(SolverStatus status) {
  switch (status) {
    case SolverStatus::kNotRun:
      return "not_run";
    case SolverStatus::kConverged:
      return "converged";
    case SolverStatus::kIterationLimit:
      return "iteration_limit";
    case SolverStatus::kTimeLimit:
      return "time_limit";
    case SolverStatus::kInfeasible:
      return "infeasible";
    case SolverStatus::kNumericalFailure:
      return "numerical_failure";
    case SolverStatus::kError:
      return "error";
  }
  return "unknown";
}

}  // namespace stwp
