#include "stwp/local/goal_seeking.hpp"

#include "stwp/local/orca.hpp"

namespace stwp {

VelocityCommand GoalSeekingPlanner::Act(const LocalObservation& obs) {
  const Vec2 to_goal = obs.subgoal - obs.robot.position;
  const double dist = to_goal.norm();
  const Vec2 desired = dist > 1e-9 ? Vec2(to_goal / dist * obs.params.v_max) : Vec2::Zero();
  if (obs.params.holonomic) {
    VelocityCommand cmd;
    cmd.velocity = desired;
    cmd.v = desired.norm();
    return cmd;
  }
  return HolonomicToDifferential(desired, obs.robot.yaw, obs.params.v_max, obs.params.omega_max,
                                 heading_gain_);
}

}  // namespace stwp
