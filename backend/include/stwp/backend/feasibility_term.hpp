#pragma once
// Feasibility term (docs/backend.md#the-problem): velocity control points (Q_{i+1} - Q_i) / ts and
// acceleration control points (Q_{i+2} - 2 Q_{i+1} + Q_i) / ts^2 above their limits. The penalty is
// on the norm (not per axis), so it bounds the curve's speed through the convex-hull property, and
// it is measured in metres of control-point difference (limit * ts, limit * ts^2), which
// keeps it on the same scale as the jerk differences:
//   cost = weight * max(0, |D| - limit_distance)^2.
// For Ipopt the same combination D becomes the constraint |D|^2 <= limit_distance^2.
// The evaluation is the shared EvaluateNormLimit (core/bspline_terms.hpp) at scale
// sqrt(2 weight); the global smoother uses the same function in m/s units.
#include <cmath>

#include "stwp/core/bspline_terms.hpp"

namespace stwp::backend {

template <int N>
struct DifferenceLimitTerm {
  static constexpr int kNumPoints = N;
  static constexpr int kNumResiduals = 1;

  double weight = 1.0;          ///< lambda_v or lambda_a
  double limit_distance = 0.0;  ///< v_max ts or a_max ts^2 [m]
  PointCombination<N> comb;     ///< the velocity or acceleration difference

  /// |D| - limit_distance (positive = over the limit).
  double Excess(double const* const* q) const { return comb.Value(q).norm() - limit_distance; }

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    return EvaluateNormLimit(comb, limit_distance, QuadraticResidualScale(weight), q, r,
                             jacobians);
  }
};

/// Velocity control point of Q_i, Q_{i+1}, in distance units.
struct VelocityTerm : DifferenceLimitTerm<2> {
  static constexpr const char* kName = "velocity";
  VelocityTerm() { comb.coeff = kVelocityDifference; }
};

/// Acceleration control point of Q_i, Q_{i+1}, Q_{i+2}, in distance units.
struct AccelerationTerm : DifferenceLimitTerm<3> {
  static constexpr const char* kName = "acceleration";
  AccelerationTerm() { comb.coeff = kAccelerationDifference; }
};

}  // namespace stwp::backend
