#pragma once
// Builds waypoint generators and local planners by name, for the experiment binaries.
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/navigation.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/orca.hpp"
#include "stwp/waypoints/st_wp.hpp"
#include "stwp/waypoints/waypoint_generators.hpp"

namespace stwp::experiments {

/// The ORCA options of the experiments: scenario obstacles ignore the robot (paper protocol).
OrcaPlannerOptions ExperimentOrcaOptions();

/// Everything an ablation may change about the planners, by name: the shorthand settings
/// below (one flag each), and every module's options in full (--set planners.<arm>.<field>,
/// experiments/main/options.hpp). A shorthand owns its field: backend, ceres_solver,
/// use_frontend, landmarks_final_goal_only, subgoal_lead and obstacle_layer replace
/// st_wp.backend, st_wp.ceres.method, st_wp.use_frontend, st_wp.landmarks.final_goal_only,
/// st_wp.subgoal.max_lead_time and every arm's layer.enabled.
struct PlannerSettings {
  std::string backend = "ceres";          ///< ST-WP back-end: ceres | ipopt | none
  std::string ceres_solver = "";          ///< empty = the refiner's default
  bool use_frontend = true;               ///< ST-WP: false = straight initial path
  bool landmarks_final_goal_only = false; ///< paper Alg. 1 off: the mid target is the goal
  /// ST-WP: subgoal candidates at most this far ahead in trajectory time [s]
  /// (SubgoalOptions::max_lead_time); 0 = no limit (the reference rule,
  /// docs/waypoints.md#subgoal-selection-and-st-wp); negative = ST-WP's default (3 s).
  double subgoal_lead = -1.0;
  std::string cadrl_weights;              ///< empty = the committed model
  /// Parked obstacles become temporary static obstacles of every generator's global plan
  /// (ObstacleLayerOptions::enabled); false = the paper's set-up.
  bool obstacle_layer = true;
  SubsamplingWaypointsOptions sub_wp;                 ///< SUB-WP
  SpatialHorizonWaypointsOptions sh_wp;               ///< SH-WP
  SpatioTemporalWaypointsOptions st_wp;      ///< ST-WP (see the shorthands above)
  OrcaPlannerOptions orca = ExperimentOrcaOptions();  ///< --local orca
  CadrlOptions cadrl;                                 ///< --local cadrl

  /// The module options' own IsValid, the shorthands' names, and st_wp after the shorthands.
  bool IsValid(std::string* error) const;
};

/// The ST-WP options the settings give: st_wp with the shorthands applied. Throws InputError
/// naming the flag for an unknown backend or Ceres solver or a non-finite subgoal_lead.
SpatioTemporalWaypointsOptions EffectiveStWpOptions(const PlannerSettings& settings);

/// Known generator names: "st-wp", "sh-wp", "sub-wp", "goal-only", for `robot` (the
/// episode's: EffectiveRobot(scenario, sim); its map must be built for robot.radius). Throws
/// InputError for other names, invalid options or an invalid robot.
std::unique_ptr<WaypointGenerator> MakeGenerator(const std::string& name,
                                                 const PlannerSettings& settings,
                                                 const RobotParams& robot);
/// Known local planners: "cadrl", "orca", "straight". Throws InputError for others.
std::unique_ptr<LocalPlanner> MakeLocalPlanner(const std::string& name,
                                               const PlannerSettings& settings);
std::vector<std::string> GeneratorNames();
std::vector<std::string> LocalPlannerNames();

}  // namespace stwp::experiments
