#include "stwp/waypoints/subgoal_selector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/core/validation.hpp"

namespace stwp {

bool SubgoalOptions::IsValid(std::string* error) const {
  if (!Positive(sample_dt, "SubgoalOptions::sample_dt", error) ||
      !Positive(tolerance, "SubgoalOptions::tolerance", error) ||
      !NonNegative(goal_radius, "SubgoalOptions::goal_radius", error) ||
      !NonNegative(line_of_sight_margin, "SubgoalOptions::line_of_sight_margin", error)) {
    return false;
  }
  if (!(max_lead_time > 0.0)) {
    return Fail(error, "SubgoalOptions::max_lead_time", max_lead_time, "> 0 (inf: no limit)");
  }
  if (!(std::isfinite(horizon) && horizon > tolerance)) {
    return Fail(error, "SubgoalOptions::horizon", horizon, "> tolerance");
  }
  return true;
}

SubgoalSelector::SubgoalSelector(const SubgoalOptions& options)
    : options_(ValidateOrThrow(options, "<options>", "SubgoalOptions")) {}

Subgoal SubgoalSelector::Select(const UniformBspline& spline, const Vec2& robot, const Vec2& goal,
                                double from_time, const StaticMap* map) const {
  Subgoal out;
  if (!robot.allFinite() || !goal.allFinite() || std::isnan(from_time) || spline.empty() ||
      !spline.control_points().allFinite()) {
    out.point = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    out.reason = SubgoalReason::kInvalidInput;
    out.message = spline.empty() ? "empty spline"
                                 : "non-finite robot, goal, from_time or control point";
    return out;
  }
  if ((goal - robot).norm() <= options_.goal_radius) {
    out.point = goal;
    out.reason = SubgoalReason::kGoal;
    return out;
  }
  const double duration = spline.duration();
  const int all_steps = static_cast<int>(std::ceil(duration / options_.sample_dt - 1e-9));
  const double lo = options_.horizon - options_.tolerance;
  const double hi = options_.horizon + options_.tolerance;
  auto time_of = [&](int k) { return std::min(k * options_.sample_dt, duration); };
  auto in_annulus = [&](const Vec2& p) {
    const double d = (p - robot).norm();
    return d > lo && d < hi;
  };
  int first = 0;
  while (first < all_steps && time_of(first) < from_time) ++first;
  // Candidates end at the trajectory's end, or max_lead_time ahead of the robot's place on it.
  int steps = all_steps;
  while (steps > first && time_of(steps) > from_time + options_.max_lead_time + 1e-9) --steps;
  const bool capped = steps < all_steps;
  if (map == nullptr || !options_.require_line_of_sight) {
    // Walk backwards: the first sample in the annulus is the furthest one.
    for (int k = steps; k >= first; --k) {
      const Vec2 p = spline.Evaluate(time_of(k));
      if (in_annulus(p)) {
        out.point = p;
        out.time = time_of(k);
        out.reason = SubgoalReason::kAnnulus;
        return out;
      }
    }
    out.time = time_of(steps);
    out.point = spline.Evaluate(out.time);
    out.reason = capped ? SubgoalReason::kVisible : SubgoalReason::kLastSample;
    return out;
  }
  // The visible prefix from the robot's current place on the trajectory, for the robot's disc
  // plus the margin (or a disc as large as the robot's own clearance, when smaller).
  const double clearance =
      map->SightClearance(robot, map->robot_radius + options_.line_of_sight_margin);
  // A look never has to keep more clearance than the trajectory itself keeps up to the
  // sample: a refined path may pass a wall closer than robot radius + margin (it only has to
  // keep the robot's disc off it), and demanding more of the look along it froze the robot on
  // a subgoal at its own position.
  // It still keeps the robot's disc off the walls (unless the robot itself is closer).
  const double floor = std::min(map->robot_radius, clearance);
  double path_clearance = clearance;
  int best = -1, last_visible = -1;
  for (int k = first; k <= steps; ++k) {
    const Vec2 p = spline.Evaluate(time_of(k));
    path_clearance = std::min(path_clearance, map->SquareDistance(p, path_clearance));
    if (!map->SweepClear(robot, p, std::max(floor, path_clearance))) break;
    last_visible = k;
    if (in_annulus(p)) best = k;
  }
  const int pick = best >= 0 ? best : (last_visible >= 0 ? last_visible : first);
  out.time = time_of(pick);
  out.point = spline.Evaluate(out.time);
  out.reason = best >= 0                                    ? SubgoalReason::kAnnulus
               : !capped && last_visible == steps && last_visible >= 0 ? SubgoalReason::kLastSample
                                                            : SubgoalReason::kVisible;
  return out;
}

}  // namespace stwp
