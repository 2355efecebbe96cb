#pragma once
// The B-spline optimisation layer shared by the global smoother (global/bspline_smoother.hpp)
// and the back-end refiner (backend/refine_terms.hpp): penalty functions, fixed combinations
// of consecutive control points, and the term evaluations with their analytic Jacobians
// (docs/core-model.md#b-spline-optimisation-terms). Plain C++ without Ceres: a term is
// evaluated as `Evaluate(q, r, jacobians)` over N control points q[k] (two doubles each),
// jacobians[k] a row-major (residuals x 2) block, any of them null; the Ceres wrapper is
// stwp/bspline_ceres/term_cost_function.hpp.
//
// Cost convention: a term contributes 1/2 |r|^2 (the least-squares form). The two users scale
// their weights differently, and both scales are named here:
//   QuadraticResidualScale(w)     = sqrt(2 w): 1/2 r^2 = w x^2      (back-end: cost = w |x|^2)
//   HalfQuadraticResidualScale(w) = sqrt(w):   1/2 r^2 = 1/2 w x^2  (global smoother)
#include <array>
#include <cmath>
#include <cstddef>

#include "stwp/core/types.hpp"

namespace stwp {

// --- penalty functions ------------------------------------------------------------------

/// A scalar function value with its first and second derivative.
struct Scalar3 {
  double f = 0.0;    ///< value
  double df = 0.0;   ///< first derivative
  double d2f = 0.0;  ///< second derivative
};

/// The EGO-Planner clearance penalty on a violation c (positive = too close):
///   0 for c <= 0, c^3 for 0 < c <= s, 3 s c^2 - 3 s^2 c + s^3 for c > s.
/// C^2 continuous: at c = s value s^3, slope 3 s^2 and curvature 6 s on both sides. s > 0.
inline Scalar3 ClearancePenalty(double c, double s) {
  Scalar3 out;
  if (c <= 0.0) return out;
  if (c <= s) {
    out.f = c * c * c;
    out.df = 3.0 * c * c;
    out.d2f = 6.0 * c;
  } else {
    out.f = 3.0 * s * c * c - 3.0 * s * s * c + s * s * s;
    out.df = 6.0 * s * c - 3.0 * s * s;
    out.d2f = 6.0 * s;
  }
  return out;
}

/// Square-root (least-squares) form of `weight * ClearancePenalty(c, s)`: returns r with
/// 1/2 r^2 = weight * penalty, and dr/dc in *dr_dc. r and dr/dc are continuous and both
/// vanish at c = 0 (r ~ c^1.5), so Gauss-Newton sees a smooth residual.
inline double ClearancePenaltyResidual(double c, double s, double weight, double* dr_dc) {
  const Scalar3 p = ClearancePenalty(c, s);
  if (p.f <= 0.0) {
    *dr_dc = 0.0;
    return 0.0;
  }
  const double r = std::sqrt(2.0 * weight * p.f);
  // d/dc sqrt(2 w f) = w f' / sqrt(2 w f)
  *dr_dc = weight * p.df / r;
  return r;
}

/// Residual scale k with 1/2 (k x)^2 = weight x^2 (the back-end's weights).
inline double QuadraticResidualScale(double weight) { return std::sqrt(2.0 * weight); }

/// Residual scale k with 1/2 (k x)^2 = 1/2 weight x^2 (the global smoother's weights).
inline double HalfQuadraticResidualScale(double weight) { return std::sqrt(weight); }

/// One-sided (hinge) residual r = scale * max(0, e), dr/de in *dr_de. With
/// scale = QuadraticResidualScale(w) its cost is w max(0, e)^2.
inline double HingeResidual(double e, double scale, double* dr_de) {
  if (e <= 0.0) {
    *dr_de = 0.0;
    return 0.0;
  }
  *dr_de = scale;
  return scale * e;
}

// --- control-point combinations ----------------------------------------------------------

/// A fixed linear combination of consecutive control points, sum_k c_k Q_k - offset: the
/// jerk, velocity and acceleration differences, a curve point (c = CubicBasis(u)).
template <int N>
struct PointCombination {
  std::array<double, N> coeff{};  ///< weight of each of the N consecutive control points
  Vec2 offset = Vec2::Zero();     ///< constant subtracted from the combination

  /// sum_k coeff[k] * q[k] - offset, with q[k] pointing at two doubles (x, y).
  Vec2 Value(double const* const* q) const {
    Vec2 s = -offset;
    for (int k = 0; k < N; ++k) s += coeff[k] * Vec2(q[k][0], q[k][1]);
    return s;
  }
};

/// Reads control point k of a 2 x n column-major matrix as a pointer to (x, y).
inline const double* PointPtr(const Eigen::Matrix2Xd& q, int k) { return q.data() + 2 * k; }

/// Jerk difference Q3 - 3 Q2 + 3 Q1 - Q0 (unscaled by ts^3).
inline constexpr std::array<double, 4> kJerkDifference = {-1.0, 3.0, -3.0, 1.0};
/// Velocity difference Q1 - Q0 (divide by ts for the velocity control point).
inline constexpr std::array<double, 2> kVelocityDifference = {-1.0, 1.0};
/// Acceleration difference Q2 - 2 Q1 + Q0 (divide by ts^2 for the acceleration control point).
inline constexpr std::array<double, 3> kAccelerationDifference = {1.0, -2.0, 1.0};

// --- term evaluations ----------------------------------------------------------------------

/// Affine term (jerk, fitness): r = scale (sum_k c_k Q_k - offset), two residuals;
/// jacobians[k] = scale c_k I (2 x 2). Always succeeds.
template <int N>
bool EvaluateAffineTerm(const PointCombination<N>& comb, double scale, double const* const* q,
                        double* r, double** jacobians) {
  const Vec2 e = comb.Value(q);
  r[0] = scale * e.x();
  r[1] = scale * e.y();
  if (jacobians != nullptr) {
    for (int i = 0; i < N; ++i) {
      if (jacobians[i] == nullptr) continue;
      const double c = scale * comb.coeff[i];
      jacobians[i][0] = c, jacobians[i][1] = 0.0;
      jacobians[i][2] = 0.0, jacobians[i][3] = c;
    }
  }
  return true;
}

/// Norm limit (velocity / acceleration feasibility): r = scale max(0, |D| - limit) with
/// D = sum_k c_k Q_k, one residual; jacobians[k] = c_k dr/dD (1 x 2). The penalty is on the
/// norm, not per axis, so it bounds the curve's speed through the convex-hull property.
/// Always succeeds.
template <int N>
bool EvaluateNormLimit(const PointCombination<N>& comb, double limit, double scale,
                       double const* const* q, double* r, double** jacobians) {
  const Vec2 d = comb.Value(q);
  const double norm = d.norm();
  double dr_de = 0.0;
  r[0] = HingeResidual(norm - limit, scale, &dr_de);
  if (jacobians != nullptr) {
    // Active only when norm > limit >= 0, so norm > 0 there.
    const Vec2 g = dr_de > 0.0 ? Vec2(dr_de * d / norm) : Vec2::Zero();
    for (int i = 0; i < N; ++i) {
      if (jacobians[i] == nullptr) continue;
      jacobians[i][0] = comb.coeff[i] * g.x();
      jacobians[i][1] = comb.coeff[i] * g.y();
    }
  }
  return true;
}

/// Chain rule of a one-residual term r(c) whose violation c = safe - d(p) is a distance d at
/// the curve point p = sum_k b_k Q_k: jacobians[k] = -dr/dc b_k grad d(p) (1 x 2).
template <std::size_t N>
void ViolationJacobians(const std::array<double, N>& b, double dr_dc, const Vec2& grad_d,
                        double** jacobians) {
  if (jacobians == nullptr) return;
  for (std::size_t k = 0; k < N; ++k) {
    if (jacobians[k] == nullptr) continue;
    jacobians[k][0] = -dr_dc * b[k] * grad_d.x();
    jacobians[k][1] = -dr_dc * b[k] * grad_d.y();
  }
}

// --- terms used by both optimisers ----------------------------------------------------------

/// Jerk of a window of four control points, r = scale (Q3 - 3 Q2 + 3 Q1 - Q0), two residuals.
/// The back-end's smoothness term (scale QuadraticResidualScale(lambda_s)) and the global
/// smoother's jerk residual (scale HalfQuadraticResidualScale(lambda_smooth)).
struct JerkTerm {
  static constexpr int kNumPoints = 4;
  static constexpr int kNumResiduals = 2;
  double scale = 1.0;  ///< residual scale (see the file comment)

  static PointCombination<4> Combination() { return {kJerkDifference, Vec2::Zero()}; }
  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    return EvaluateAffineTerm(Combination(), scale, q, r, jacobians);
  }
};

/// Velocity or acceleration limit on a control-point difference D = sum_k c_k Q_k,
/// r = scale max(0, |D| - limit) (EvaluateNormLimit). Two named variants of the units:
/// the back-end measures D in metres (c = kVelocityDifference, limit v_max ts; see
/// backend/feasibility_term.hpp), the global smoother in m/s and m/s^2
/// (c = kVelocityDifference / ts, limit v_max; c = kAccelerationDifference / ts^2, limit a_max).
template <int N>
struct NormLimitTerm {
  static constexpr int kNumPoints = N;
  static constexpr int kNumResiduals = 1;
  PointCombination<N> comb;  ///< the velocity or acceleration difference
  double limit = 0.0;        ///< bound on |D|, >= 0
  double scale = 1.0;        ///< residual scale (see the file comment)

  bool Evaluate(double const* const* q, double* r, double** jacobians) const {
    return EvaluateNormLimit(comb, limit, scale, q, r, jacobians);
  }
};

}  // namespace stwp
