#include "stwp/global/double_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/global/polynomial_roots.hpp"

namespace stwp {

Vec2 TrajectorySegment::Position(double s) const {
  const auto& c = coefficients;
  return c.col(0) + s * (c.col(1) + s * (c.col(2) + s * c.col(3)));
}

Vec2 TrajectorySegment::Velocity(double s) const {
  const auto& c = coefficients;
  return c.col(1) + s * (2.0 * c.col(2) + 3.0 * s * c.col(3));
}

Vec2 TrajectorySegment::Acceleration(double s) const {
  const auto& c = coefficients;
  return 2.0 * c.col(2) + 6.0 * s * c.col(3);
}

TrajectorySegment TrajectorySegment::ConstantInput(const Vec2& p0, const Vec2& v0, const Vec2& u,
                                                   double tau) {
  TrajectorySegment segment;
  segment.coefficients.col(0) = p0;
  segment.coefficients.col(1) = v0;
  segment.coefficients.col(2) = 0.5 * u;
  segment.duration = tau;
  return segment;
}

void PolynomialTrajectory::Append(const TrajectorySegment& segment) {
  start_times_.push_back(duration_);
  segments_.push_back(segment);
  duration_ += segment.duration;
}

int PolynomialTrajectory::Locate(double t, double* local) const {
  t = std::clamp(t, 0.0, duration_);
  // Last segment whose start time is <= t.
  const auto it = std::upper_bound(start_times_.begin(), start_times_.end(), t);
  int index = static_cast<int>(it - start_times_.begin()) - 1;
  index = std::clamp(index, 0, static_cast<int>(segments_.size()) - 1);
  *local = std::min(t - start_times_[index], segments_[index].duration);
  return index;
}

Vec2 PolynomialTrajectory::Position(double t) const {
  if (segments_.empty()) return Vec2::Zero();
  double s = 0.0;
  const int i = Locate(t, &s);
  return segments_[i].Position(s);
}

Vec2 PolynomialTrajectory::Velocity(double t) const {
  if (segments_.empty()) return Vec2::Zero();
  double s = 0.0;
  const int i = Locate(t, &s);
  return segments_[i].Velocity(s);
}

Vec2 PolynomialTrajectory::Acceleration(double t) const {
  if (segments_.empty()) return Vec2::Zero();
  double s = 0.0;
  const int i = Locate(t, &s);
  return segments_[i].Acceleration(s);
}

std::vector<Vec2> PolynomialTrajectory::Sample(double dt) const {
  std::vector<Vec2> samples;
  if (segments_.empty() || !(dt > 0.0)) return samples;
  const int n = static_cast<int>(std::floor(duration_ / dt + 1e-9));
  samples.reserve(n + 2);
  for (int k = 0; k <= n; ++k) samples.push_back(Position(k * dt));
  if (duration_ - n * dt > 1e-9 * dt) samples.push_back(Position(duration_));
  return samples;
}

double PolynomialTrajectory::Length(double step) const {
  double length = 0.0;
  for (const TrajectorySegment& segment : segments_) {
    const int n = std::max(1, static_cast<int>(std::ceil(segment.duration / step)));
    Vec2 previous = segment.Position(0.0);
    for (int k = 1; k <= n; ++k) {
      const Vec2 p = segment.Position(segment.duration * k / n);
      length += (p - previous).norm();
      previous = p;
    }
  }
  return length;
}

BoundaryValueCost MinimumBoundaryValueCost(const Vec2& dp, const Vec2& v0, const Vec2& v1,
                                           double rho, double t_min) {
  const double vv = v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm();
  const double vd = (v0 + v1).dot(dp);
  const double dd = dp.squaredNorm();
  auto cost = [&](double T) {
    const double inv = 1.0 / T;
    return ((12.0 * dd * inv - 12.0 * vd) * inv + 4.0 * vv) * inv + rho * T;
  };
  BoundaryValueCost best;
  best.cost = std::numeric_limits<double>::infinity();
  t_min = std::max(0.0, t_min);
  if (t_min > 0.0) {
    best.cost = cost(t_min);
    best.duration = t_min;
  }
  // Stationary points: f(T) = rho T^4 - 4 vv T^2 + 24 vd T - 36 dd = 0 (c'(T) = f(T) / T^4).
  // Fast exact path: for T >= sqrt(4 vv / (6 rho)) f is convex, so f(t_min) >= 0 and
  // f'(t_min) >= 0 there mean f > 0, c increasing on (t_min, inf): the minimum is at t_min.
  if (t_min > 0.0 && 6.0 * rho * t_min * t_min >= 4.0 * vv) {
    const double t2 = t_min * t_min;
    const double f = ((rho * t2 - 4.0 * vv) * t_min + 24.0 * vd) * t_min - 36.0 * dd;
    const double df = (4.0 * rho * t2 - 8.0 * vv) * t_min + 24.0 * vd;
    if (f >= 0.0 && df >= 0.0) return best;
  }
  // Ascending coefficients of f.
  const double coefficients[5] = {-36.0 * dd, 24.0 * vd, -4.0 * vv, 0.0, rho};
  double roots[4];
  const int n = RealPolynomialRoots(coefficients, 4, roots);
  for (int i = 0; i < n; ++i) {
    const double T = roots[i];
    if (T <= 0.0 || T < t_min) continue;
    const double c = cost(T);
    if (c < best.cost) {
      best.cost = c;
      best.duration = T;
    }
  }
  if (!std::isfinite(best.cost)) {
    // Only when start and goal states coincide (dd = vv = 0 and t_min = 0): nothing to do.
    best.cost = 0.0;
    best.duration = 0.0;
  }
  return best;
}

TrajectorySegment BoundaryValueCubic(const Vec2& p0, const Vec2& v0, const Vec2& p1, const Vec2& v1,
                                     double T) {
  const Vec2 dp = p1 - p0;
  TrajectorySegment segment;
  segment.coefficients.col(0) = p0;
  segment.coefficients.col(1) = v0;
  segment.coefficients.col(2) = (3.0 * dp - (2.0 * v0 + v1) * T) / (T * T);
  segment.coefficients.col(3) = (-2.0 * dp + (v0 + v1) * T) / (T * T * T);
  segment.duration = T;
  return segment;
}

}  // namespace stwp
