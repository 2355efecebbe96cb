#pragma once
// The simplest local planner: drive straight at the subgoal, ignoring every obstacle. A
// reference that any avoiding planner must beat.
#include <string>

#include "stwp/core/navigation.hpp"

namespace stwp {

class GoalSeekingPlanner : public LocalPlanner {
 public:
  /// omega = heading_gain * heading error (within +-omega_max); v = v_max * cos(error), >= 0.
  explicit GoalSeekingPlanner(double heading_gain = 2.0) : heading_gain_(heading_gain) {}
  std::string name() const override { return "straight"; }
  VelocityCommand Act(const LocalObservation& observation) override;

 private:
  double heading_gain_;
};

}  // namespace stwp
