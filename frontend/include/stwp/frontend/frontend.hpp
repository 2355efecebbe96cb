#pragma once
// Mid-planner front-end (docs/frontend.md): a timed Delaunay triangle graph of the observed
// obstacles searched by a state-time A*. One call, PlanFrontend(), turns the robot state, the mid
// target (current landmark) and the observed obstacles into a timed path the back-end
// refines.
//
// Time convention: every time in this header is measured from the query instant, i.e. the
// instant the obstacles were observed (t = 0). Obstacle i is predicted at
// position_i + velocity_i * t for every t >= 0, also beyond the graph horizon.
#include <string>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"
#include "stwp/frontend/state_time_astar.hpp"
#include "stwp/frontend/timed_delaunay_graph.hpp"

namespace stwp {

/// Everything PlanFrontend needs for one planning cycle.
struct FrontendQuery {
  RobotState robot;  ///< start pose (velocity is not used)
  /// Mid target. Clipped to the sensing window along the line from the robot; with a map, a
  /// clipped target that falls into a wall is pulled back along that line to free space.
  Vec2 target = Vec2::Zero();
  std::vector<Obstacle> obstacles;          ///< observed at t = 0, constant velocity
  const StaticMap* map = nullptr;           ///< walls; null = no static map
};

/// Options of the whole front-end: the graph and the search. The robot (radius, v_max,
/// omega_max, sensing_range) is not an option: PlanFrontend takes it.
struct FrontendOptions {
  TimedDelaunayGraphOptions graph;  ///< horizon, slice step, frame points
  StateTimeAStarOptions search;     ///< speeds, safety distances, sampling, pool

  /// Returns false and names the first bad field (with its value and bound) in *error.
  bool IsValid(std::string* error) const;
  /// IsValid, the robot's IsValid, and every drive speed <= robot.v_max.
  bool IsValidFor(const RobotParams& robot, std::string* error) const;
};

/// Graph build + search in one call for `robot`. Never throws for bad input: invalid options,
/// an invalid robot or non-finite values come back as FrontendStatus::kInvalidInput /
/// kInvalidStart with a message. The budget bounds the wall time (graph build included) and
/// the number of expansions; when it runs out the best path found so far is returned
/// (kTimeout).
FrontendResult PlanFrontend(const FrontendQuery& query, const RobotParams& robot,
                            const FrontendOptions& options, const Budget& budget = Budget());

}  // namespace stwp
