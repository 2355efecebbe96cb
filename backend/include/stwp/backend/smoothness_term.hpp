#pragma once
// Smoothness term (docs/backend.md#the-problem): the jerk difference of each window of four
// consecutive control points, J_i = Q_{i+3} - 3 Q_{i+2} + 3 Q_{i+1} - Q_i, cost weight * |J_i|^2.
// The difference is left unscaled by ts^3 (as in EGO-Planner), so the weight is independent of the
// knot span.
#include "stwp/core/bspline_terms.hpp"

namespace stwp::backend {

struct SmoothnessTerm {
  static constexpr int kNumPoints = 4;
  static constexpr int kNumResiduals = 2;
  static constexpr const char* kName = "smoothness";

  double weight = 1.0;  ///< lambda_s

  PointCombination<4> Combination() const { return JerkTerm::Combination(); }

  /// The shared JerkTerm (core/bspline_terms.hpp) at scale sqrt(2 weight): r = sqrt(2 weight) J;
  /// jacobians[k] (2 x 2, row-major) = sqrt(2 weight) c_k I; any jacobians[k] may be null.
  /// Always succeeds.
  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    return EvaluateAffineTerm(Combination(), QuadraticResidualScale(weight), q, r, jacobians);
  }
};

}  // namespace stwp::backend
