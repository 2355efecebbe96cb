#pragma once
// Smoothness term (docs/backend.md#the-problem): the jerk difference of each window of four
// consecutive control points, J_i = Q_{i+3} - 3 Q_{i+2} + 3 Q_{i+1} - Q_i, cost weight * |J_i|^2.
// The difference is left unscaled by ts^3 (as in EGO-Planner), so the weight is independent of the
// knot span.
#include "stwp/backend/penalty.hpp"
#include "stwp/backend/point_combination.hpp"

namespace stwp::backend {

struct SmoothnessTerm {
  static constexpr int kNumPoints = 4;
  static constexpr int kNumResiduals = 2;
  static constexpr const char* kName = "smoothness";

  double weight = 1.0;  ///< lambda_s

  PointCombination<4> Combination() const { return {{-1.0, 3.0, -3.0, 1.0}, Vec2::Zero()}; }

  /// r = sqrt(2 weight) J; jacobians[k] (2 x 2, row-major) = sqrt(2 weight) c_k I; any
  /// jacobians[k] may be null. Always succeeds.
  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    const double k = QuadraticResidualScale(weight);
    const PointCombination<4> comb = Combination();
    const Vec2 j = comb.Value(q);
    r[0] = k * j.x();
    r[1] = k * j.y();
    if (jacobians != nullptr) {
      for (int i = 0; i < kNumPoints; ++i) {
        if (jacobians[i] == nullptr) continue;
        const double c = k * comb.coeff[i];
        jacobians[i][0] = c, jacobians[i][1] = 0.0;
        jacobians[i][2] = 0.0, jacobians[i][3] = c;
      }
    }
    return true;
  }
};

}  // namespace stwp::backend
