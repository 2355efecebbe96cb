#include "stwp/backend/refine_result.hpp"

#include <algorithm>

namespace stwp::backend {

const char* ToString(RefineStatus status) {
  switch (status) {
    case RefineStatus::kSuccess:
      return "success";
    case RefineStatus::kFallbackInitial:
      return "fallback_initial";
    case RefineStatus::kFallbackQuintic:
      return "fallback_quintic";
    case RefineStatus::kFailed:
      return "failed";
    case RefineStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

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

double ConstraintViolation::worst() const {
  return std::max({pair, dynamic, velocity, acceleration});
}

}  // namespace stwp::backend
