#include "stwp/global/global_planner.hpp"

#include <algorithm>
#include <cmath>

#include "stwp/core/validation.hpp"
#include "stwp/global/polyline.hpp"

namespace stwp {
bool GlobalPlannerOptions::IsValid(std::string* error) const {
  if (!NestedValid(search, "GlobalPlannerOptions", "search", error)) return false;
  if (!NestedValid(smoothing, "GlobalPlannerOptions", "smoothing", error)) return false;
  // The search keeps robot_radius + clearance at samples <= 2 clearance apart (so the disc
  // itself everywhere); half of it, certified along the whole curve, is the most the smoother
  // may require, so that a spline close to the search's trajectory always passes. (That the
  // clearance term and the shortcuts keep at least min_clearance, the smoother's own IsValid
  // checks.)
  const double most = 0.5 * search.clearance;
  if (!(smoothing.min_clearance <= most)) {
    return Fail(error, "GlobalPlannerOptions.smoothing.min_clearance", smoothing.min_clearance,
                "<= search.clearance / 2 = " + FormatNumber(most));
  }
  if (!IsPositive(path_spacing)) {
    return Fail(error, "GlobalPlannerOptions::path_spacing", path_spacing, "> 0");
  }
  return true;
}

GlobalPlanner::GlobalPlanner(std::shared_ptr<const StaticMap> map,
                             const GlobalPlannerOptions& options, const RobotParams& robot)
    : map_(map),
      options_(ValidateOrThrow(options, "<input>", "GlobalPlannerOptions", "invalid")),
      search_(map, options_.search, robot),
      smoother_(map, robot, options_.smoothing) {}

GlobalPlan GlobalPlanner::Plan(const Vec2& start, const Vec2& goal, const Vec2& start_velocity,
                               const Budget& budget) {
  Stopwatch watch;
  GlobalPlan plan;
  plan.search = search_.Plan(start, start_velocity, goal, budget);
  plan.status = plan.search.status;
  plan.search_time_s = plan.search.time_s;
  plan.message = std::string(ToString(plan.status)) + ": " + plan.search.message;
  if (plan.search.HasTrajectory()) {
    plan.trajectory = smoother_.Smooth(plan.search.trajectory, budget, &plan.smoothing);
    plan.smoothing_time_s = plan.smoothing.time_s;
    plan.message += std::string("; smoothing ") + ToString(plan.smoothing.outcome) + ": " +
                    plan.smoothing.message;
    if (!plan.trajectory.empty()) {
      plan.duration = plan.trajectory.duration();
      // Dense samples (at most a quarter of the spacing apart), then uniform arc length.
      const double speed = std::max(plan.trajectory.MaxVelocityControlNorm(), 1e-9);
      const double dt = std::min(0.25 * options_.path_spacing / speed, plan.duration);
      const std::vector<Vec2> dense = plan.trajectory.Sample(std::max(dt, 1e-6));
      plan.path = ResamplePolyline(dense, options_.path_spacing);
      plan.length = PolylineLength(plan.path);
    }
  }
  plan.total_time_s = watch.Seconds();
  return plan;
}

}  // namespace stwp
