#pragma once
// Dynamic-obstacle clearance (our addition to EGO-Planner, SPEC §4). Control point Q_j is
// associated with the time t_j of its Greville abscissa ((j - 1) ts for a cubic, clamped to
// the curve's domain); obstacle i is predicted at o_i(t_j) = p_i + v_i t_j (constant
// velocity). With the safe distance D = r_robot + r_i + margin, the violation
// c = D - |Q_j - o_i(t_j)| is penalised with ClearancePenalty. Ipopt uses the smooth form
// |Q_j - o_i(t_j)|^2 >= D^2 as a nonlinear constraint.
#include <algorithm>

#include "stwp/backend/penalty.hpp"
#include "stwp/core/types.hpp"

namespace stwp::backend {

/// Greville time of control point j of a uniform cubic B-spline with n points and span ts.
inline double ControlPointTime(int j, int n, double ts) {
  return std::clamp((j - 1) * ts, 0.0, (n - 3) * ts);
}

struct DynamicClearanceTerm {
  static constexpr int kNumPoints = 1;
  static constexpr int kNumResiduals = 1;
  static constexpr const char* kName = "dynamic_clearance";

  double weight = 1.0;           ///< lambda_d
  double safe_distance = 0.7;    ///< D [m], > 0
  double penalty_scale = 0.5;    ///< s of ClearancePenalty [m], > 0
  Vec2 obstacle = Vec2::Zero();  ///< predicted obstacle centre o_i(t_j)

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    const Vec2 d = Vec2(q[0][0], q[0][1]) - obstacle;
    const double dist = d.norm();
    const double c = safe_distance - dist;
    double dr_dc = 0.0;
    r[0] = ClearanceResidual(c, penalty_scale, weight, &dr_dc);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      // At dist = 0 the direction is undefined; any unit vector is a valid subgradient.
      const Vec2 u = dist > 1e-12 ? Vec2(d / dist) : Vec2::UnitX();
      jacobians[0][0] = -dr_dc * u.x();
      jacobians[0][1] = -dr_dc * u.y();
    }
    return true;
  }
};

}  // namespace stwp::backend
