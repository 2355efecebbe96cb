#pragma once
// Builds waypoint generators and local planners by name, for the experiment binaries.
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/navigation.hpp"

namespace stwp::experiments {

/// Everything an ablation may change about the planners, by name.
struct PlannerSettings {
  std::string backend = "ceres";          ///< ST-WP back-end: ceres | ipopt | none
  std::string ceres_solver = "";          ///< empty = the refiner's default
  bool use_frontend = true;               ///< ST-WP: false = straight initial path
  bool landmarks_final_goal_only = false; ///< paper Alg. 1 off: the mid target is the goal
  /// ST-WP: subgoal candidates at most this far ahead in trajectory time [s]
  /// (SubgoalOptions::max_lead_time); 0 = no limit (SPEC §4); negative = ST-WP's default (3 s).
  double subgoal_lead = -1.0;
  std::string cadrl_weights;              ///< empty = the committed model
  /// Parked obstacles become temporary static obstacles of every generator's global plan
  /// (ObstacleLayerOptions::enabled); false = the paper's set-up.
  bool obstacle_layer = true;
};

/// Known generator names: "st-wp", "sh-wp", "sub-wp", "goal-only". Throws InputError for
/// others.
std::unique_ptr<WaypointGenerator> MakeGenerator(const std::string& name,
                                                 const PlannerSettings& settings);
/// Known local planners: "cadrl", "orca", "straight". Throws InputError for others.
std::unique_ptr<LocalPlanner> MakeLocalPlanner(const std::string& name,
                                               const PlannerSettings& settings);
std::vector<std::string> GeneratorNames();
std::vector<std::string> LocalPlannerNames();

}  // namespace stwp::experiments
