#pragma once
// ESDF clearance term (the alternative to collision pairs, docs/backend.md#the-problem): the
// control point's clearance from the walls is esdf(Q) - r_robot (the ESDF of the raw map, so the
// robot disc is exact, not cell-inflated); the violation c = s_f - clearance is penalised with
// ClearancePenalty. Needs no A*, but it pushes towards the nearest surface rather than
// towards a detour, so a straight line through a wide obstacle can stall half-way.
#include "stwp/core/bspline_terms.hpp"
#include "stwp/core/esdf.hpp"

namespace stwp::backend {

struct EsdfClearanceTerm {
  static constexpr int kNumPoints = 1;
  static constexpr int kNumResiduals = 1;
  static constexpr const char* kName = "esdf_clearance";

  double weight = 1.0;         ///< lambda_esdf
  double clearance = 0.5;      ///< s_f [m], > 0
  double robot_radius = 0.3;   ///< subtracted from the raw ESDF [m]
  const Esdf* esdf = nullptr;  ///< raw map ESDF; must outlive the term

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    Vec2 grad = Vec2::Zero();
    const double d = esdf->DistanceWithGradient(Vec2(q[0][0], q[0][1]), &grad);
    if (!std::isfinite(d) || !grad.allFinite()) return false;
    const double c = clearance - (d - robot_radius);
    double dr_dc = 0.0;
    r[0] = ClearancePenaltyResidual(c, clearance, weight, &dr_dc);
    ViolationJacobians<1>({1.0}, dr_dc, grad, jacobians);
    return true;
  }
};

}  // namespace stwp::backend
