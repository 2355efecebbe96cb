#pragma once
// Uniform B-spline in 2-D (cubic by default; any degree >= 0, so that derivative splines down
// to the piecewise-constant jerk of a cubic are themselves UniformBsplines).
//
// With n control points Q_0..Q_{n-1}, degree p and knot span ts, the knots are
// t_j = (j - p) ts, j = 0..n+p, and the curve is defined on t in [0, (n - p) * ts];
// segment k (t in [k ts, (k+1) ts]) depends on Q_k..Q_{k+p}.
// For a cubic, at the knot t = k ts: p = (Q_k + 4 Q_{k+1} + Q_{k+2}) / 6,
// v = (Q_{k+2} - Q_k) / (2 ts), a = (Q_k - 2 Q_{k+1} + Q_{k+2}) / ts^2.
// See docs/core-model.md for the conventions and the fit rows.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "stwp/core/types.hpp"

namespace stwp {

/// The four uniform cubic B-spline basis functions at the local parameter u in [0, 1] of a
/// segment: B(t) = sum_k b_k(u) Q_{s+k} on segment s. The one copy every optimiser uses (the
/// global smoother's and the back-end's terms).
std::array<double, 4> CubicBasis(double u);

/// Row weights of UniformBspline::FitCubic. The defaults weight every row equally (the
/// EGO-Planner fit); raise boundary_weight to enforce the end conditions more strictly.
struct BsplineFitOptions {
  double position_weight = 1.0;  ///< weight of each "pass through point k" row; > 0
  double boundary_weight = 1.0;  ///< weight of the v0, v1, a0, a1 rows; > 0

  /// Returns false and names the first bad field in *error.
  bool IsValid(std::string* error) const;
};

class UniformBspline {
 public:
  UniformBspline() = default;
  /// Throws InputError when degree < 0, there are fewer than degree+1 control points,
  /// ts <= 0 / non-finite, or a control point is not finite.
  UniformBspline(Eigen::Matrix2Xd control_points, int degree, double ts);

  int degree() const { return degree_; }
  double ts() const { return ts_; }
  int num_control_points() const { return static_cast<int>(control_points_.cols()); }
  const Eigen::Matrix2Xd& control_points() const { return control_points_; }
  /// Direct access (optimisers write here); the caller keeps the points finite.
  Eigen::Matrix2Xd& mutable_control_points() { return control_points_; }
  double duration() const { return (num_control_points() - degree_) * ts_; }
  /// True for a default-constructed (empty) spline.
  bool empty() const { return control_points_.cols() == 0; }

  /// Position at t (clamped to [0, duration()]). Throws InputError for a NaN t and
  /// std::logic_error on an empty spline.
  Vec2 Evaluate(double t) const;
  /// First / second derivative at t (clamped like Evaluate); degree >= 1 / >= 2, else
  /// std::logic_error. Equal to Derivative().Evaluate(t) without building the spline.
  Vec2 Velocity(double t) const;
  Vec2 Acceleration(double t) const;
  /// The derivative spline: degree-1, control points (Q_{i+1} - Q_i) / ts, same ts and
  /// same domain [0, duration()]. Needs degree >= 1 (std::logic_error otherwise).
  UniformBspline Derivative() const;
  /// Samples at t = 0, dt, 2dt, ..., and always duration() (a sample closer than 1e-9 dt
  /// to duration() is replaced by it). Throws InputError for dt <= 0 / non-finite or when
  /// more than 10^7 samples would result.
  std::vector<Vec2> Sample(double dt) const;

  /// Uniform re-timing: new knot span (the path is unchanged, speeds scale by old/new,
  /// accelerations by (old/new)^2). Throws InputError for ts <= 0 / non-finite.
  void SetTs(double ts);
  /// Largest norm of the velocity / acceleration control points (an upper bound on the
  /// curve's speed / acceleration norm by the convex-hull property). Need degree >= 1 /
  /// >= 2 (std::logic_error otherwise).
  double MaxVelocityControlNorm() const;
  double MaxAccelerationControlNorm() const;
  /// Slows the spline down uniformly (ts grows) until both control-point norms are within
  /// the limits; returns the factor new_ts / old_ts (1 when already feasible; never < 1).
  /// Needs degree >= 2. Throws InputError for a limit <= 0 / non-finite.
  double RetimeToLimits(double v_max, double a_max);

  /// Least-squares cubic fit (EGO style): K >= 2 points at t = k ts give K + 2 control points;
  /// rows for every point's position plus start/end velocity and acceleration, solved by
  /// column-pivoting Householder QR. Throws InputError for K < 2, ts <= 0, any non-finite
  /// input, or invalid options.
  static UniformBspline FitCubic(const std::vector<Vec2>& points, double ts, const Vec2& v0,
                                 const Vec2& v1, const Vec2& a0, const Vec2& a1);
  static UniformBspline FitCubic(const std::vector<Vec2>& points, double ts, const Vec2& v0,
                                 const Vec2& v1, const Vec2& a0, const Vec2& a1,
                                 const BsplineFitOptions& options);

 private:
  Eigen::Matrix2Xd control_points_;
  int degree_ = 3;
  double ts_ = 0.1;
};

}  // namespace stwp
