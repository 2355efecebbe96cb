#include "stwp/global/landmarks.hpp"

#include <algorithm>
#include <cmath>

#include "stwp/core/validation.hpp"

namespace stwp {
namespace {

// Alg. 1 over any trajectory given as state(t, &p, &v, &a) on [0, duration].
template <typename State>
std::vector<Landmark> Walk(double duration, const Vec2& goal, const LandmarkOptions& o,
                           const State& state) {
  std::vector<Landmark> landmarks;
  auto goal_landmark = [&]() {
    Landmark g;
    g.position = goal;
    g.time = duration;
    g.reason = LandmarkReason::kGoal;
    return g;
  };
  if (o.final_goal_only || !(duration > 0.0)) {
    landmarks.push_back(goal_landmark());
    return landmarks;
  }
  Vec2 p = Vec2::Zero(), v = Vec2::Zero(), a = Vec2::Zero();
  state(0.0, &p, &v, &a);
  Vec2 previous_landmark = p;
  double dtheta = 0.0;
  int previous_sign = 0;
  bool have_heading = false, in_gap = false;
  Vec2 last_direction = Vec2::UnitX();  // velocity before a low-speed gap
  const double d_min = o.min_distance;
  auto far_enough = [&](const Vec2& x) {
    return (x - previous_landmark).norm() > d_min && (x - goal).norm() > o.goal_exclusion_distance;
  };
  auto emit = [&](const Vec2& x, double t, LandmarkReason reason) {
    Landmark l;
    l.position = x;
    l.time = t;
    l.turn_angle = dtheta;
    l.reason = reason;
    landmarks.push_back(l);
    previous_landmark = x;
    dtheta = 0.0;
  };
  const int steps = static_cast<int>(std::ceil(duration / o.dt - 1e-9));
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(k * o.dt, duration);
    const double step = k == 0 ? 0.0 : t - std::min((k - 1) * o.dt, duration);
    state(t, &p, &v, &a);
    const double speed = v.norm();
    if (speed < o.min_speed) {
      in_gap = have_heading;
      continue;
    }
    double increment = 0.0;
    if (in_gap) {
      // Heading jump across a stop: counts as a turn of that size.
      increment = std::atan2(Cross(last_direction, v), last_direction.dot(v));
      in_gap = false;
    }
    const double omega = Cross(v, a) / (speed * speed);
    increment += omega * step;
    last_direction = v;
    have_heading = true;
    const double rate = step > 0.0 ? increment / step : omega;
    const int sign = rate > o.omega_deadband ? 1 : (rate < -o.omega_deadband ? -1 : 0);
    if (sign != 0 && previous_sign != 0 && sign != previous_sign) {
      if (o.landmark_on_reversal && std::abs(dtheta) >= o.reversal_min_turn && far_enough(p)) {
        emit(p, t, LandmarkReason::kReversal);
      }
      if (o.reset_on_sign_change) dtheta = 0.0;
    }
    if (sign != 0) previous_sign = sign;
    dtheta += increment;
    if (std::abs(dtheta) > o.delta_theta_threshold && far_enough(p)) {
      emit(p, t, LandmarkReason::kTurn);
    }
  }
  landmarks.push_back(goal_landmark());
  return landmarks;
}

}  // namespace

bool LandmarkOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "LandmarkOptions::");
  if (!IsPositive(dt)) return fail("dt", dt, "> 0");
  if (!IsPositive(delta_theta_threshold)) {
    return fail("delta_theta_threshold", delta_theta_threshold, "> 0");
  }
  if (!IsNonNegative(min_distance)) return fail("min_distance", min_distance, ">= 0");
  if (!IsNonNegative(goal_exclusion_distance)) {
    return fail("goal_exclusion_distance", goal_exclusion_distance, ">= 0");
  }
  if (!IsNonNegative(reversal_min_turn)) {
    return fail("reversal_min_turn", reversal_min_turn, ">= 0");
  }
  if (!IsNonNegative(omega_deadband)) return fail("omega_deadband", omega_deadband, ">= 0");
  if (!IsPositive(min_speed)) return fail("min_speed", min_speed, "> 0");
  return true;
}

std::vector<Landmark> ComputeLandmarks(const UniformBspline& trajectory, const Vec2& goal,
                                       const LandmarkOptions& options) {
  ValidateOrThrow(options, "<input>", "LandmarkOptions", "invalid");
  if (trajectory.empty() || trajectory.degree() < 2) {
    return Walk(0.0, goal, options, [](double, Vec2*, Vec2*, Vec2*) {});
  }
  if (trajectory.degree() != 3) {
    return Walk(trajectory.duration(), goal, options, [&](double t, Vec2* p, Vec2* v, Vec2* a) {
      *p = trajectory.Evaluate(t);
      *v = trajectory.Velocity(t);
      *a = trajectory.Acceleration(t);
    });
  }
  // Cubic: the uniform basis and its derivatives in closed form, per span.
  const Eigen::Matrix2Xd& q = trajectory.control_points();
  const double ts = trajectory.ts();
  const int spans = trajectory.num_control_points() - 3;
  return Walk(trajectory.duration(), goal, options, [&](double t, Vec2* p, Vec2* v, Vec2* a) {
    const double x = std::clamp(t / ts, 0.0, static_cast<double>(spans));
    const int k = std::min(static_cast<int>(x), spans - 1);
    const double u = x - k, u2 = u * u, u3 = u2 * u, w = 1.0 - u;
    const Vec2 q0 = q.col(k), q1 = q.col(k + 1), q2 = q.col(k + 2), q3 = q.col(k + 3);
    *p = (w * w * w * q0 + (3.0 * u3 - 6.0 * u2 + 4.0) * q1 +
          (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) * q2 + u3 * q3) /
         6.0;
    *v = (-w * w * q0 + (3.0 * u2 - 4.0 * u) * q1 + (-3.0 * u2 + 2.0 * u + 1.0) * q2 + u2 * q3) /
         (2.0 * ts);
    *a = (w * q0 + (3.0 * u - 2.0) * q1 + (1.0 - 3.0 * u) * q2 + u * q3) / (ts * ts);
  });
}

std::vector<Landmark> ComputeLandmarks(const PolynomialTrajectory& trajectory, const Vec2& goal,
                                       const LandmarkOptions& options) {
  ValidateOrThrow(options, "<input>", "LandmarkOptions", "invalid");
  return Walk(trajectory.empty() ? 0.0 : trajectory.duration(), goal, options,
              [&](double t, Vec2* p, Vec2* v, Vec2* a) {
                *p = trajectory.Position(t);
                *v = trajectory.Velocity(t);
                *a = trajectory.Acceleration(t);
              });
}

}  // namespace stwp
