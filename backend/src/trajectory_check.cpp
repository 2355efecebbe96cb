#include "stwp/backend/trajectory_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace stwp::backend {

namespace {

/// Position and velocity of a spline at increasing times. A cubic (every refined spline)
/// is turned into one power-basis polynomial per segment, evaluated by Horner's rule: the
/// same values as UniformBspline::Evaluate / Velocity up to rounding, at a fraction of the
/// cost of locating the segment and running the basis for every sample.
class SplineSampler {
 public:
  explicit SplineSampler(const UniformBspline& spline) : spline_(spline) {
    cubic_ = spline.degree() == 3 && spline.num_control_points() >= 4;
    if (!cubic_) return;
    const Eigen::Matrix2Xd& q = spline.control_points();
    const int segments = spline.num_control_points() - 3;
    coeff_.resize(segments);
    for (int k = 0; k < segments; ++k) {
      const Vec2 p0 = q.col(k), p1 = q.col(k + 1), p2 = q.col(k + 2), p3 = q.col(k + 3);
      coeff_[k] = {(p0 + 4.0 * p1 + p2) / 6.0, (p2 - p0) / 2.0, (p0 - 2.0 * p1 + p2) / 2.0,
                   (p3 - p0) / 6.0 + (p1 - p2) / 2.0};
    }
    inv_ts_ = 1.0 / spline.ts();
  }
  void At(double t, Vec2* x, Vec2* v) const {
    if (!cubic_) {
      *x = spline_.Evaluate(t);
      *v = spline_.Velocity(t);
      return;
    }
    const int segments = static_cast<int>(coeff_.size());
    const double s = std::clamp(t * inv_ts_, 0.0, static_cast<double>(segments));
    const int k = std::min(static_cast<int>(s), segments - 1);
    const double u = s - k;
    const std::array<Vec2, 4>& c = coeff_[k];
    *x = c[0] + u * (c[1] + u * (c[2] + u * c[3]));
    *v = (c[1] + u * (2.0 * c[2] + u * 3.0 * c[3])) * inv_ts_;
  }

 private:
  const UniformBspline& spline_;
  bool cubic_ = false;
  double inv_ts_ = 0.0;
  std::vector<std::array<Vec2, 4>> coeff_;
};

}  // namespace

std::string TrajectoryCheck::Describe() const {
  if (!checked) return "not checked";
  if (ok()) return "ok";
  std::ostringstream out;
  const char* sep = "";
  if (!wall_free) {
    out << sep << "wall collision at t=" << first_wall_hit_time << " s (clearance "
        << min_wall_clearance << " m)";
    sep = "; ";
  }
  if (!obstacle_free) {
    out << sep << "obstacle collision at t=" << first_obstacle_hit_time << " s (clearance "
        << min_obstacle_clearance << " m)";
    sep = "; ";
  }
  if (!velocity_ok) {
    out << sep << "speed " << max_speed << " m/s over the limit";
    sep = "; ";
  }
  if (!acceleration_ok)
    out << sep << "acceleration " << max_acceleration << " m/s^2 over the limit";
  return out.str();
}

TrajectoryCheck CheckTrajectory(const UniformBspline& spline, const RefineProblem& problem,
                                const TrajectoryCheckOptions& options) {
  TrajectoryCheck check;
  check.checked = true;
  check.wall_free = true;
  check.obstacle_free = true;
  check.min_wall_clearance = std::numeric_limits<double>::infinity();
  check.min_obstacle_clearance = std::numeric_limits<double>::infinity();
  const StaticMap& map = *problem.map;
  const double r = map.robot_radius;
  const double duration = spline.duration();
  const double vbound = std::max(spline.MaxVelocityControlNorm(), 1e-9);
  const double dt = std::max(
      1e-4, std::min({options.max_sample_dt, options.max_sample_spacing / vbound, spline.ts()}));
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / dt)));
  const size_t num_obs = problem.obstacles.size();
  // While the start overlaps something, collisions are ignored until it is first left.
  bool wall_escaping = false;
  std::vector<char> obstacle_escaping(num_obs, 0);
  const SplineSampler sampler(spline);
  Vec2 x, velocity;
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(duration, k * (duration / steps));
    sampler.At(t, &x, &velocity);
    ++check.samples;
    const double wall = map.esdf.Distance(x) - r;
    const bool wall_hit = !(wall >= options.wall_margin);  // NaN counts as a hit
    if (k == 0 && wall_hit && options.ignore_initial_overlap) {
      wall_escaping = true;
      check.start_overlap = true;
    }
    if (!wall_hit) wall_escaping = false;
    if (!wall_escaping) {
      check.min_wall_clearance = std::min(check.min_wall_clearance, wall);
      if (wall_hit && check.wall_free) {
        check.wall_free = false;
        check.first_wall_hit_time = t;
      }
    }
    for (size_t i = 0; i < num_obs; ++i) {
      const Obstacle& obs = problem.obstacles[i];
      const double d = (x - obs.PositionAt(t)).norm() - r - obs.radius;
      const bool hit = !(d >= options.obstacle_margin);
      if (k == 0 && hit && options.ignore_initial_overlap) {
        obstacle_escaping[i] = 1;
        check.start_overlap = true;
      }
      if (!hit) obstacle_escaping[i] = 0;
      if (obstacle_escaping[i]) continue;
      check.min_obstacle_clearance = std::min(check.min_obstacle_clearance, d);
      if (hit && check.obstacle_free) {
        check.obstacle_free = false;
        check.first_obstacle_hit_time = t;
      }
    }
    check.max_speed = std::max(check.max_speed, velocity.norm());
  }
  // The acceleration of a cubic is piecewise linear: its norm peaks at the knots.
  const int knots = static_cast<int>(std::round(duration / spline.ts()));
  for (int k = 0; k <= knots; ++k) {
    const double t = std::min(duration, k * spline.ts());
    check.max_acceleration = std::max(check.max_acceleration, spline.Acceleration(t).norm());
  }
  const double slack = 1.0 + options.limit_tolerance;
  check.velocity_ok = check.max_speed <= problem.limits.v_max * slack;
  check.acceleration_ok = check.max_acceleration <= problem.limits.a_max * slack;
  return check;
}

}  // namespace stwp::backend
