#pragma once
// Static collision term without an ESDF (EGO-Planner style,
// docs/backend.md#collision-pairs-rebound-weight-doubling). A colliding control point Q carries one
// or more {p, v} pairs: p on the surface of the obstacle it is inside, v the unit direction out of
// it (towards a collision-free detour). The distance of Q beyond the plane through p with normal v
// is (Q - p) . v; the violation c = s_f - (Q - p) . v is penalised with ClearancePenalty. Ipopt
// uses the same gap as the linear constraint (Q - p) . v >= s_f.
#include "stwp/core/bspline_terms.hpp"
#include "stwp/core/types.hpp"

namespace stwp::backend {

/// One {p, v} pair attached to a control point.
struct CollisionPair {
  int control_index = -1;  ///< index of the control point in the spline
  Vec2 p = Vec2::Zero();   ///< obstacle surface point [m]
  Vec2 v = Vec2::UnitX();  ///< unit direction out of the obstacle
};

/// (Q - p) . v: the signed distance of Q beyond the pair's plane.
inline double PairGap(const CollisionPair& pair, const Vec2& q) { return (q - pair.p).dot(pair.v); }

struct StaticCollisionTerm {
  static constexpr int kNumPoints = 1;
  static constexpr int kNumResiduals = 1;
  static constexpr const char* kName = "static_collision";

  double weight = 1.0;     ///< lambda_c
  double clearance = 0.5;  ///< s_f [m], > 0
  CollisionPair pair;

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    const double c = clearance - PairGap(pair, Vec2(q[0][0], q[0][1]));
    double dr_dc = 0.0;
    r[0] = ClearancePenaltyResidual(c, clearance, weight, &dr_dc);
    ViolationJacobians<1>({1.0}, dr_dc, pair.v, jacobians);
    return true;
  }
};

}  // namespace stwp::backend
