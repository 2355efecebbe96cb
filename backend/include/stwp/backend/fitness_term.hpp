#pragma once
// Fitness term (optional, docs/backend.md#the-problem): keeps the refined curve near the front-end
// path. For a reference point g at time t in segment s, the curve point B(t) = sum_k b_k(u) Q_{s+k}
// is a fixed combination of four control points; cost weight * |B(t) - g|^2.
#include "stwp/core/bspline.hpp"
#include "stwp/core/bspline_terms.hpp"

namespace stwp::backend {

struct FitnessTerm {
  static constexpr int kNumPoints = 4;
  static constexpr int kNumResiduals = 2;
  static constexpr const char* kName = "fitness";

  double weight = 0.0;            ///< lambda_fit
  std::array<double, 4> basis{};  ///< CubicBasis at the reference time
  Vec2 target = Vec2::Zero();     ///< reference point g

  PointCombination<4> Combination() const { return {basis, target}; }

  /// EvaluateAffineTerm (core/bspline_terms.hpp) at scale sqrt(2 weight).
  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    return EvaluateAffineTerm(Combination(), QuadraticResidualScale(weight), q, r, jacobians);
  }
};

}  // namespace stwp::backend
