#pragma once
// The one dynamic-obstacle type of the pipeline (docs/core-model.md#obstacle): a disc moving
// at constant velocity. The simulator keeps its true state in it, the robot observes it, the
// front-end and back-end predict with it, and the local planners (CADRL's other agents,
// ORCA's self and neighbours) read it. Types that are more than a moving disc hold one.
#include "stwp/core/types.hpp"

namespace stwp {

struct Obstacle {
  int id = -1;                   ///< stable across calls; -1 when nothing names it
  Vec2 position = Vec2::Zero();  ///< centre at t = 0 (the observation instant) [m]
  Vec2 velocity = Vec2::Zero();  ///< world frame [m/s], held constant for prediction
  double radius = 0.3;           ///< disc radius [m], > 0 for a real obstacle
  /// ORCA: the obstacle takes its share of the avoidance (a reactive agent). False for
  /// everything the simulator reports (scripted obstacles and trainer-driven agents ignore
  /// the robot), for wall discs and for a crowd's external discs; OrcaPlanner sets it from
  /// OrcaPlannerOptions::obstacles_reactive, a crowd for its own members.
  bool reactive = false;

  /// Centre t seconds after the observation, at constant velocity.
  Vec2 PositionAt(double t) const { return position + t * velocity; }
};

}  // namespace stwp
