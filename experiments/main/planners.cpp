#include "planners.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/core/validation.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/orca.hpp"
#include "stwp/waypoints/st_wp.hpp"
#include "stwp/waypoints/waypoint_generators.hpp"

namespace stwp::experiments {
namespace {

/// Drives straight at the subgoal (turn, then go): the no-avoidance reference policy.
class StraightToSubgoal : public LocalPlanner {
 public:
  std::string name() const override { return "straight"; }
  VelocityCommand Act(const LocalObservation& o) override {
    const Vec2 d = o.subgoal - o.robot.position;
    VelocityCommand c;
    const double dist = d.norm();
    // Slow down only for the final goal; an intermediate subgoal is driven through.
    const double speed =
        o.subgoal_is_goal || o.subgoal_hold ? std::min(o.params.v_max, dist) : o.params.v_max;
    c.velocity = dist > 1e-9 ? Vec2(d / dist * speed) : Vec2::Zero();
    const double err = dist > 1e-9 ? WrapAngle(std::atan2(d.y(), d.x()) - o.robot.yaw) : 0.0;
    c.omega = std::clamp(2.0 * err, -o.params.omega_max, o.params.omega_max);
    c.v = std::abs(err) < 0.5 ? speed * std::cos(err) : 0.0;
    return c;
  }
};

}  // namespace

std::vector<std::string> GeneratorNames() { return {"st-wp", "sh-wp", "sub-wp", "goal-only"}; }
std::vector<std::string> LocalPlannerNames() { return {"cadrl", "orca", "straight"}; }

OrcaPlannerOptions ExperimentOrcaOptions() {
  OrcaPlannerOptions o;
  o.obstacles_reactive = false;  // scenario obstacles ignore the robot (paper protocol)
  return o;
}

SpatioTemporalWaypointsOptions EffectiveStWpOptions(const PlannerSettings& settings) {
  SpatioTemporalWaypointsOptions o = settings.st_wp;
  o.layer.enabled = settings.obstacle_layer;
  if (!StwpBackendFromString(settings.backend, &o.backend)) {
    throw InputError("<flags>", "--backend", settings.backend,
                     "unknown; known: ceres, ipopt, none");
  }
  if (!settings.ceres_solver.empty() &&
      !backend::CeresMethodFromString(settings.ceres_solver, &o.ceres.method)) {
    throw InputError("<flags>", "--ceres-solver", settings.ceres_solver,
                     "unknown; known: dense_qr, dense_normal_cholesky, sparse_normal_cholesky, "
                     "lbfgs, gradient_lbfgs");
  }
  o.use_frontend = settings.use_frontend;
  o.landmarks.final_goal_only = settings.landmarks_final_goal_only;
  if (std::isnan(settings.subgoal_lead) || std::isinf(settings.subgoal_lead)) {
    throw InputError("<flags>", "--subgoal-lead", std::to_string(settings.subgoal_lead),
                     "finite: > 0 seconds, 0 = no limit, < 0 = ST-WP's default");
  }
  if (settings.subgoal_lead == 0.0) {
    o.subgoal.max_lead_time = std::numeric_limits<double>::infinity();
  } else if (settings.subgoal_lead > 0.0) {
    o.subgoal.max_lead_time = settings.subgoal_lead;
  }
  return o;
}

bool PlannerSettings::IsValid(std::string* error) const {
  auto sub = [error](const char* field, const auto& options) {
    std::string why;
    if (options.IsValid(&why)) return true;
    if (error) *error = NestedFieldPath("PlannerSettings", field, why);
    return false;
  };
  SubsamplingWaypointsOptions sub_options = sub_wp;
  SpatialHorizonWaypointsOptions sh_options = sh_wp;
  sub_options.layer.enabled = sh_options.layer.enabled = obstacle_layer;
  if (!sub("sub_wp", sub_options) || !sub("sh_wp", sh_options) || !sub("orca", orca) ||
      !sub("cadrl", cadrl))
    return false;
  try {
    return sub("st_wp", EffectiveStWpOptions(*this));
  } catch (const InputError& e) {
    if (error) *error = std::string("PlannerSettings::") + e.what();
    return false;
  }
}

std::unique_ptr<WaypointGenerator> MakeGenerator(const std::string& name,
                                                 const PlannerSettings& settings,
                                                 const RobotParams& robot) {
  if (name == "goal-only") return std::make_unique<GoalOnly>();
  if (name == "sub-wp") {
    SubsamplingWaypointsOptions o = settings.sub_wp;
    o.layer.enabled = settings.obstacle_layer;
    return std::make_unique<SubsamplingWaypoints>(o, robot);
  }
  if (name == "sh-wp") {
    SpatialHorizonWaypointsOptions o = settings.sh_wp;
    o.layer.enabled = settings.obstacle_layer;
    return std::make_unique<SpatialHorizonWaypoints>(o, robot);
  }
  if (name == "st-wp") {
    return std::make_unique<SpatioTemporalWaypoints>(EffectiveStWpOptions(settings), robot);
  }
  throw InputError("<flags>", "--generators", name, "unknown generator; known: st-wp, sh-wp, sub-wp, goal-only");
}

std::unique_ptr<LocalPlanner> MakeLocalPlanner(const std::string& name,
                                               const PlannerSettings& settings) {
  if (name == "cadrl") {
    return std::make_unique<CadrlPlanner>(
        settings.cadrl_weights.empty() ? DefaultCadrlModelPath() : settings.cadrl_weights,
        settings.cadrl);
  }
  if (name == "orca") {
    return std::make_unique<OrcaPlanner>(settings.orca);
  }
  if (name == "straight") return std::make_unique<StraightToSubgoal>();
  throw InputError("<flags>", "--local", name, "unknown local planner; known: cadrl, orca, straight");
}

}  // namespace stwp::experiments
