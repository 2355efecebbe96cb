#pragma once
// The shared cost terms as Ceres cost functions (SPEC §4): N parameter blocks of size 2 (the
// control points a term reads), analytic Jacobians from Term::Evaluate. Public so tests can
// hand them to ceres::GradientChecker.
#include <ceres/cost_function.h>

#include <algorithm>
#include <array>
#include <vector>

#include "stwp/backend/refine_terms.hpp"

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

/// Every window term (jerk, velocity, acceleration, fitness, dynamic) within the four
/// control points Q_w..Q_{w+3}, as one residual block: the same residuals as the separate
/// TermCostFunctions, stacked, so Ceres handles a third of the blocks.
class WindowCostFunction final : public ceres::CostFunction {
 public:
  explicit WindowCostFunction(int first_index) : first_(first_index) {
    for (int k = 0; k < 4; ++k) mutable_parameter_block_sizes()->push_back(2);
  }
  /// Adds a term whose points all lie in the window.
  template <class Term>
  void Add(const PlacedTerm<Term>& placed) {
    Entry e;
    e.offset = placed.index[0] - first_;
    e.row = num_residuals();
    e.eval = [](const void* term, double const* const* q, double* r, double** j) {
      return static_cast<const Term*>(term)->Evaluate(q, r, j);
    };
    e.num_points = Term::kNumPoints;
    e.num_residuals = Term::kNumResiduals;
    e.term = &placed.term;
    entries_.push_back(e);
    set_num_residuals(num_residuals() + Term::kNumResiduals);
  }
  bool empty() const { return entries_.empty(); }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int rows = num_residuals();
    if (jacobians != nullptr) {
      for (int b = 0; b < 4; ++b) {
        if (jacobians[b] != nullptr) std::fill(jacobians[b], jacobians[b] + 2 * rows, 0.0);
      }
    }
    double local[4][8];
    double* local_ptr[4];
    for (const Entry& e : entries_) {
      double** jac = nullptr;
      if (jacobians != nullptr) {
        for (int k = 0; k < e.num_points; ++k) {
          local_ptr[k] = jacobians[e.offset + k] != nullptr ? local[k] : nullptr;
        }
        jac = local_ptr;
      }
      if (!e.eval(e.term, parameters + e.offset, residuals + e.row, jac)) return false;
      if (jac == nullptr) continue;
      for (int k = 0; k < e.num_points; ++k) {
        double* dst = jacobians[e.offset + k];
        if (dst == nullptr) continue;
        std::copy(local[k], local[k] + 2 * e.num_residuals, dst + 2 * e.row);
      }
    }
    return true;
  }

 private:
  struct Entry {
    int offset = 0;  // first point of the term within the window
    int row = 0;     // first residual row
    int num_points = 0;
    int num_residuals = 0;
    const void* term = nullptr;  // points into the TermList, which outlives the solve
    bool (*eval)(const void*, double const* const*, double*, double**) = nullptr;
  };
  int first_;
  std::vector<Entry> entries_;
};

}  // namespace stwp::backend
