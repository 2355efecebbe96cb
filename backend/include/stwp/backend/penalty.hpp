#pragma once
// Penalty helpers shared by every cost term (TEB style): each returns the value together
// with its first and second derivative, so the Ceres residuals, the gradient-only objective
// and the Ipopt callbacks all evaluate the same functions.
//
// Cost convention of the whole back-end: a term is a sum of 1/2 |r|^2 over residual vectors
// r (the Ceres least-squares form), so that the least-squares, L-BFGS and Ipopt objectives
// are numerically the same function of the control points.
#include <cmath>

namespace stwp::backend {

/// A scalar function value with its first and second derivative.
struct Scalar3 {
  double f = 0.0;    ///< value
  double df = 0.0;   ///< first derivative
  double d2f = 0.0;  ///< second derivative
};

/// The EGO-Planner clearance penalty (docs/backend.md#the-problem) on a violation c (positive = too
/// close):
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
inline double ClearanceResidual(double c, double s, double weight, double* dr_dc) {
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

/// Hinge residual for a one-sided quadratic penalty `weight * max(0, e)^2`:
/// returns r = sqrt(2 weight) max(0, e) and dr/de in *dr_de.
inline double HingeResidual(double e, double weight, double* dr_de) {
  if (e <= 0.0) {
    *dr_de = 0.0;
    return 0.0;
  }
  const double k = std::sqrt(2.0 * weight);
  *dr_de = k;
  return k * e;
}

/// Scale factor turning "cost = weight * |x|^2" into a least-squares residual r = k x with
/// 1/2 |r|^2 = weight * |x|^2.
inline double QuadraticResidualScale(double weight) { return std::sqrt(2.0 * weight); }

}  // namespace stwp::backend
