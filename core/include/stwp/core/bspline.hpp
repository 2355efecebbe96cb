#pragma once
// Uniform B-spline in 2-D (cubic by default, any degree >= 1 for derivative splines).
//
// With n control points Q_0..Q_{n-1}, degree p and knot span ts, the curve is defined on
// t in [0, (n - p) * ts]; segment k (t in [k ts, (k+1) ts]) depends on Q_k..Q_{k+p}.
// For a cubic, at the knot t = k ts: p = (Q_k + 4 Q_{k+1} + Q_{k+2}) / 6,
// v = (Q_{k+2} - Q_k) / (2 ts), a = (Q_k - 2 Q_{k+1} + Q_{k+2}) / ts^2.
#include <Eigen/Core>
#include <vector>

#include "stwp/core/types.hpp"

namespace stwp {

class UniformBspline {
 public:
  UniformBspline() = default;
  /// Throws InputError when there are fewer than degree+1 control points, degree < 1 or
  /// ts <= 0 / non-finite, or a control point is not finite.
  UniformBspline(Eigen::Matrix2Xd control_points, int degree, double ts);

  int degree() const { return degree_; }
  double ts() const { return ts_; }
  int num_control_points() const { return static_cast<int>(control_points_.cols()); }
  const Eigen::Matrix2Xd& control_points() const { return control_points_; }
  Eigen::Matrix2Xd& mutable_control_points() { return control_points_; }
  double duration() const { return (num_control_points() - degree_) * ts_; }

  /// Position at t (clamped to [0, duration()]).
  Vec2 Evaluate(double t) const;
  /// The derivative spline: degree-1, control points (Q_{i+1} - Q_i) / ts.
  UniformBspline Derivative() const;
  /// Samples at t = 0, dt, 2dt, ..., and always duration().
  std::vector<Vec2> Sample(double dt) const;

  /// Uniform re-timing: new knot span (the path is unchanged, speeds scale by old/new).
  void SetTs(double ts);
  /// Largest norm of the velocity / acceleration control points (a bound on the curve's).
  double MaxVelocityControlNorm() const;
  double MaxAccelerationControlNorm() const;
  /// Slows the spline down uniformly (ts grows) until both control-point norms are within
  /// the limits; returns the factor new_ts / old_ts (1 when already feasible).
  double RetimeToLimits(double v_max, double a_max);

  /// Least-squares cubic fit (EGO style): K >= 2 points at t = k ts give K + 2 control points;
  /// rows for every point's position plus start/end velocity and acceleration.
  static UniformBspline FitCubic(const std::vector<Vec2>& points, double ts, const Vec2& v0,
                                 const Vec2& v1, const Vec2& a0, const Vec2& a1);

 private:
  Eigen::Matrix2Xd control_points_;
  int degree_ = 3;
  double ts_ = 0.1;
};

}  // namespace stwp
