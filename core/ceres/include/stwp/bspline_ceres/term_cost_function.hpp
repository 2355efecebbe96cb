#pragma once
// The Ceres side of the shared B-spline optimisation layer (stwp/core/bspline_terms.hpp):
// a term as a ceres::CostFunction, and Ceres' termination as a SolverStatus
// (docs/core-model.md#b-spline-optimisation-terms). Header-only; target stwp::bspline_ceres
// (core + Ceres), linked by stwp::global and stwp::backend, so core itself stays Ceres-free.
#include <ceres/cost_function.h>
#include <ceres/types.h>

#include "stwp/core/solver_status.hpp"

namespace stwp {

/// A term (static kNumPoints, kNumResiduals and Evaluate(q, r, jacobians), as in
/// bspline_terms.hpp) as a Ceres cost function over kNumPoints parameter blocks of size 2.
template <class Term>
class TermCostFunction final : public ceres::CostFunction {
 public:
  explicit TermCostFunction(const Term& term) : term_(term) {
    set_num_residuals(Term::kNumResiduals);
    for (int k = 0; k < Term::kNumPoints; ++k) mutable_parameter_block_sizes()->push_back(2);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return term_.Evaluate(parameters, residuals, jacobians);
  }
  const Term& term() const { return term_; }

 private:
  Term term_;
};

/// Ceres' termination type as a SolverStatus; NO_CONVERGENCE is the iteration limit when
/// `iterations` reached `max_iterations`, else the time limit.
inline SolverStatus SolverStatusFromCeres(ceres::TerminationType type, int iterations,
                                          int max_iterations) {
  switch (type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      return SolverStatus::kConverged;
    case ceres::NO_CONVERGENCE:
      return iterations >= max_iterations ? SolverStatus::kIterationLimit
                                          : SolverStatus::kTimeLimit;
    case ceres::FAILURE:
      return SolverStatus::kNumericalFailure;
    case ceres::USER_FAILURE:
      return SolverStatus::kError;
  }
  return SolverStatus::kError;
}

}  // namespace stwp
