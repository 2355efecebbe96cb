#pragma once
// Fitness term (optional, docs/backend.md#the-problem): keeps the refined curve near the front-end
// path. For a reference point g at time t in segment s, the curve point B(t) = sum_k b_k(u) Q_{s+k}
// is a fixed combination of four control points; cost weight * |B(t) - g|^2.
#include "stwp/backend/penalty.hpp"
#include "stwp/backend/point_combination.hpp"
#include "stwp/core/bspline.hpp"

namespace stwp::backend {

struct FitnessTerm {
  static constexpr int kNumPoints = 4;
  static constexpr int kNumResiduals = 2;
  static constexpr const char* kName = "fitness";

  double weight = 0.0;            ///< lambda_fit
  std::array<double, 4> basis{};  ///< CubicBasis at the reference time
  Vec2 target = Vec2::Zero();     ///< reference point g

  PointCombination<4> Combination() const { return {basis, target}; }

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    const double k = QuadraticResidualScale(weight);
    const Vec2 e = Combination().Value(q);
    r[0] = k * e.x();
    r[1] = k * e.y();
    if (jacobians != nullptr) {
      for (int i = 0; i < kNumPoints; ++i) {
        if (jacobians[i] == nullptr) continue;
        const double c = k * basis[i];
        jacobians[i][0] = c, jacobians[i][1] = 0.0;
        jacobians[i][2] = 0.0, jacobians[i][3] = c;
      }
    }
    return true;
  }
};

}  // namespace stwp::backend
