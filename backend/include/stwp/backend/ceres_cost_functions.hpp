#pragma once
// The shared cost terms as Ceres cost functions (SPEC §4): N parameter blocks of size 2 (the
// control points a term reads), analytic Jacobians from Term::Evaluate. Public so tests can
// hand them to ceres::GradientChecker.
#include <ceres/cost_function.h>

namespace stwp::backend {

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

}  // namespace stwp::backend
