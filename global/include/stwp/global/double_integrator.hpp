#pragma once
// The 2-D double integrator of the global planner: p' = v, v' = u
// (docs/global.md#hybrid-a-hybridastar).
//
// - PolynomialTrajectory: a time-parameterised piecewise cubic (constant-input primitives
//   are cubics with a zero cubic term; the analytic shot is a full cubic).
// - MinimumBoundaryValueCost: the closed-form heuristic, min over T of the optimal
//   control-effort-plus-time cost between two states.
// - BoundaryValueCubic: the minimum-effort cubic between two states in a given time.
#include <Eigen/Core>
#include <vector>

#include "stwp/core/types.hpp"

namespace stwp {

/// One polynomial piece p(s) = c0 + c1 s + c2 s^2 + c3 s^3 for local time s in [0, duration].
struct TrajectorySegment {
  Eigen::Matrix<double, 2, 4> coefficients = Eigen::Matrix<double, 2, 4>::Zero();
  double duration = 0.0;

  Vec2 Position(double s) const;
  Vec2 Velocity(double s) const;
  Vec2 Acceleration(double s) const;
  /// The constant-input primitive from (p0, v0) with input u for duration tau.
  static TrajectorySegment ConstantInput(const Vec2& p0, const Vec2& v0, const Vec2& u, double tau);
};

/// Piecewise-cubic trajectory, starting at t = 0.
class PolynomialTrajectory {
 public:
  PolynomialTrajectory() = default;

  void Append(const TrajectorySegment& segment);
  bool empty() const { return segments_.empty(); }
  const std::vector<TrajectorySegment>& segments() const { return segments_; }
  double duration() const { return duration_; }

  /// State at t (clamped to [0, duration()]). An empty trajectory gives zeros.
  Vec2 Position(double t) const;
  Vec2 Velocity(double t) const;
  Vec2 Acceleration(double t) const;
  /// Positions at t = 0, dt, 2 dt, ... and always duration(). dt > 0.
  std::vector<Vec2> Sample(double dt) const;
  /// Arc length, integrated with samples at most `step` seconds apart.
  double Length(double step = 0.01) const;

 private:
  // Segment index and local time for global time t.
  int Locate(double t, double* local) const;
  std::vector<TrajectorySegment> segments_;
  std::vector<double> start_times_;
  double duration_ = 0.0;
};

/// Result of the boundary-value heuristic.
struct BoundaryValueCost {
  double cost = 0.0;      ///< min over T >= t_min of c(T)
  double duration = 0.0;  ///< the minimising T (0 when start and goal states coincide)
};

/// The boundary-value cost (docs/global.md, "Heuristic"):
/// c(T) = 12|dp|^2/T^3 - 12 (v0+v1).dp/T^2 + 4(|v0|^2 + v0.v1 + |v1|^2)/T + rho T, the
/// optimal integral of |u|^2 plus rho T for reaching (p0 + dp, v1) from (p0, v0) in T.
/// Its stationary points are the positive real roots of
/// rho T^4 - 4(|v0|^2 + v0.v1 + |v1|^2) T^2 + 24 (v0+v1).dp T - 36 |dp|^2 = 0; the minimum is
/// taken over those roots that are >= t_min and t_min itself (t_min >= 0).
BoundaryValueCost MinimumBoundaryValueCost(const Vec2& dp, const Vec2& v0, const Vec2& v1,
                                           double rho, double t_min);

/// The minimum-effort (min integral |u|^2) cubic from (p0, v0) to (p1, v1) in time T > 0.
TrajectorySegment BoundaryValueCubic(const Vec2& p0, const Vec2& v0, const Vec2& p1, const Vec2& v1,
                                     double T);

}  // namespace stwp
