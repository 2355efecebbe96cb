// PlanFrontend: graph build + state-time A* in one call.
#include "stwp/frontend/frontend.hpp"

#include <cmath>

#include "stwp/core/validation.hpp"

namespace stwp {

bool FrontendOptions::IsValid(std::string* error) const {
  if (!NestedValid(graph, "FrontendOptions", "graph", error)) return false;
  return NestedValid(search, "FrontendOptions", "search", error);
}

bool FrontendOptions::IsValidFor(const RobotParams& robot, std::string* error) const {
  if (!robot.IsValid(error) || !IsValid(error)) return false;
  for (std::size_t i = 0; i < search.drive_speeds.size(); ++i) {
    if (search.drive_speeds[i] > robot.v_max) {
      return Fail(error, "StateTimeAStarOptions::drive_speeds[" + std::to_string(i) + "]",
                  search.drive_speeds[i], "<= RobotParams::v_max = " + FormatNumber(robot.v_max));
    }
  }
  return true;
}

FrontendResult PlanFrontend(const FrontendQuery& query, const RobotParams& robot,
                            const FrontendOptions& options, const Budget& budget) {
  Stopwatch total;
  FrontendResult bad;
  std::string error;
  if (!options.IsValidFor(robot, &error)) {
    bad.status = FrontendStatus::kInvalidInput;
    bad.message = error;
    return bad;
  }
  if (!query.robot.position.allFinite() || !std::isfinite(query.robot.yaw)) {
    bad.status = FrontendStatus::kInvalidStart;
    bad.message = "robot pose is not finite";
    return bad;
  }
  if (!query.target.allFinite()) {
    bad.status = FrontendStatus::kInvalidInput;
    bad.message = "target is not finite";
    return bad;
  }
  // Clip the target to the sensing window here (the graph would do the same) so that a
  // clipped target that lands in a wall can be pulled back along the line to free space.
  Vec2 target = query.target;
  bool clipped = false, pulled_back = false;
  const Vec2 offset = target - query.robot.position;
  const double range = robot.sensing_range;
  if (offset.norm() > range) {
    target = query.robot.position + offset * (range / offset.norm());
    clipped = true;
    const StaticMap* map = query.map;
    if (map != nullptr && !map->esdf.empty() &&
        !map->IsFree(target, options.search.wall_clearance)) {
      const double step = 0.5 * map->esdf.resolution();
      const Vec2 dir = -offset.normalized();
      for (double s = step; s < range; s += step) {
        const Vec2 p = target + dir * s;
        if (map->IsFree(p, options.search.wall_clearance)) {
          target = p;
          pulled_back = true;
          break;
        }
      }
    }
  }
  TimedDelaunayGraph graph;
  try {
    graph.Build(query.robot, target, query.obstacles, robot, options.graph);
  } catch (const InputError& e) {
    bad.status = FrontendStatus::kInvalidInput;
    bad.message = e.what();
    return bad;
  }
  const double graph_time_s = total.Seconds();
  const StateTimeAStar search(options.search, robot);
  FrontendResult res = search.Search(graph, query.robot, query.obstacles, query.map, budget);
  res.target_clipped = res.target_clipped || clipped;
  if (pulled_back) res.message += " (clipped target was in a wall: pulled back towards the robot)";
  res.graph_time_s = graph_time_s;
  res.total_time_s = total.Seconds();
  return res;
}

}  // namespace stwp
