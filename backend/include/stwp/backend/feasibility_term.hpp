#pragma once
// Feasibility term (docs/backend.md#the-problem): velocity control points (Q_{i+1} - Q_i) / ts and
// acceleration control points (Q_{i+2} - 2 Q_{i+1} + Q_i) / ts^2 above their limits. The penalty is
// on the norm (not per axis), so it bounds the curve's speed through the convex-hull property, and
// it is measured in metres of control-point difference (limit * ts, limit * ts^2), which
// keeps it on the same scale as the jerk differences:
//   cost = weight * max(0, |D| - limit_distance)^2.
// For Ipopt the same combination D becomes the constraint |D|^2 <= limit_distance^2.
#include <cmath>

#include "stwp/backend/penalty.hpp"
#include "stwp/backend/point_combination.hpp"

namespace stwp::backend {

template <int N>
struct NormLimitTerm {
  static constexpr int kNumPoints = N;
  static constexpr int kNumResiduals = 1;

  double weight = 1.0;          ///< lambda_v or lambda_a
  double limit_distance = 0.0;  ///< v_max ts or a_max ts^2 [m]
  PointCombination<N> comb;     ///< the velocity or acceleration difference

  /// |D| - limit_distance (positive = over the limit).
  double Excess(double const* const* q) const { return comb.Value(q).norm() - limit_distance; }

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    const Vec2 d = comb.Value(q);
    const double norm = d.norm();
    double dr_de = 0.0;
    r[0] = HingeResidual(norm - limit_distance, weight, &dr_de);
    if (jacobians != nullptr) {
      // Active only when norm > limit_distance >= 0, so norm > 0 there.
      const Vec2 g = dr_de > 0.0 ? Vec2(dr_de * d / norm) : Vec2::Zero();
      for (int i = 0; i < N; ++i) {
        if (jacobians[i] == nullptr) continue;
        jacobians[i][0] = comb.coeff[i] * g.x();
        jacobians[i][1] = comb.coeff[i] * g.y();
      }
    }
    return true;
  }
};

/// Velocity control point of Q_i, Q_{i+1}, in distance units.
struct VelocityTerm : NormLimitTerm<2> {
  static constexpr const char* kName = "velocity";
  VelocityTerm() { comb.coeff = {-1.0, 1.0}; }
};

/// Acceleration control point of Q_i, Q_{i+1}, Q_{i+2}, in distance units.
struct AccelerationTerm : NormLimitTerm<3> {
  static constexpr const char* kName = "acceleration";
  AccelerationTerm() { comb.coeff = {1.0, -2.0, 1.0}; }
};

}  // namespace stwp::backend
