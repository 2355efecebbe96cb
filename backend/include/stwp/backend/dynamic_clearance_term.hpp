#pragma once
// Dynamic-obstacle clearance (our addition to EGO-Planner, docs/backend.md#the-problem). At sample
// times t_m of the spline (every ts / samples_per_span) the curve point B(t_m) = sum_k b_k(u)
// Q_{s+k} is a fixed combination of the four control points of its segment s; obstacle i is
// predicted at o_i(t_m) = p_i + v_i t_m (constant velocity). With the safe distance D = r_robot +
// r_i + margin, the violation c = D - |B(t_m) - o_i(t_m)| is penalised with ClearancePenalty. Ipopt
// uses the smooth form |B(t_m) - o_i(t_m)|^2 >= D^2.
//
// Deviation from the reference design (docs/backend.md#deviations-from-the-reference-design),
// which puts the residual on the control point Q_j at its Greville
// time: the control point is up to a third of a span away from where the robot is at that
// time, which let moving obstacles slip between the samples; the curve point is exact.
#include <algorithm>
#include <array>
#include <cmath>

#include "stwp/backend/fitness_term.hpp"
#include "stwp/core/bspline_terms.hpp"

namespace stwp::backend {

/// Where sample m of a uniform cubic B-spline with n control points lies: segment (first
/// control point of its window) and local parameter.
struct SplineSample {
  double time = 0.0;
  int segment = 0;
  double u = 0.0;
};
inline SplineSample SampleAt(int m, int n, double ts, int samples_per_span) {
  SplineSample s;
  s.time = std::min(m * ts / samples_per_span, (n - 3) * ts);
  const double x = s.time / ts;
  s.segment = std::clamp(static_cast<int>(std::floor(x)), 0, n - 4);
  s.u = std::clamp(x - s.segment, 0.0, 1.0);
  return s;
}
/// Number of samples (m = 0 .. count - 1) over the whole spline.
inline int NumSamples(int n, int samples_per_span) { return (n - 3) * samples_per_span + 1; }

struct DynamicClearanceTerm {
  static constexpr int kNumPoints = 4;
  static constexpr int kNumResiduals = 1;
  static constexpr const char* kName = "dynamic_clearance";

  double weight = 1.0;            ///< lambda_d
  double safe_distance = 0.7;     ///< D [m], > 0
  double penalty_scale = 0.5;     ///< s of ClearancePenalty [m], > 0
  std::array<double, 4> basis{};  ///< CubicBasis(u) of the sample
  Vec2 obstacle = Vec2::Zero();   ///< predicted obstacle centre o_i(t_m)

  /// B(t_m) - o_i(t_m).
  PointCombination<4> Combination() const { return {basis, obstacle}; }

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    const Vec2 d = Combination().Value(q);
    const double dist = d.norm();
    double dr_dc = 0.0;
    r[0] = ClearancePenaltyResidual(safe_distance - dist, penalty_scale, weight, &dr_dc);
    if (jacobians != nullptr) {
      // At dist = 0 the direction is undefined; any unit vector is a valid subgradient.
      const Vec2 u = dist > 1e-12 ? Vec2(d / dist) : Vec2::UnitX();
      ViolationJacobians(basis, dr_dc, u, jacobians);
    }
    return true;
  }
};

}  // namespace stwp::backend
