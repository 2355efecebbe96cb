#include "planners.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/backend/st_wp.hpp"
#include "stwp/global/waypoint_generators.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/orca.hpp"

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
    const double speed = o.subgoal_is_goal ? std::min(o.params.v_max, dist) : o.params.v_max;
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

std::unique_ptr<WaypointGenerator> MakeGenerator(const std::string& name,
                                                 const PlannerSettings& settings) {
  if (name == "goal-only") return std::make_unique<GoalOnly>();
  if (name == "sub-wp") {
    SubsamplingWaypointsOptions o;
    o.layer.enabled = settings.obstacle_layer;
    return std::make_unique<SubsamplingWaypoints>(o);
  }
  if (name == "sh-wp") {
    SpatialHorizonWaypointsOptions o;
    o.layer.enabled = settings.obstacle_layer;
    return std::make_unique<SpatialHorizonWaypoints>(o);
  }
  if (name == "st-wp") {
    backend::SpatioTemporalWaypointsOptions o;
    o.layer.enabled = settings.obstacle_layer;
    if (!backend::StwpBackendFromString(settings.backend, &o.backend)) {
      throw InputError("<flags>", "--backend", settings.backend, "unknown; known: ceres, ipopt, none");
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
    return std::make_unique<backend::SpatioTemporalWaypoints>(o);
  }
  throw InputError("<flags>", "--generators", name, "unknown generator; known: st-wp, sh-wp, sub-wp, goal-only");
}

std::unique_ptr<LocalPlanner> MakeLocalPlanner(const std::string& name,
                                               const PlannerSettings& settings) {
  if (name == "cadrl") {
    return std::make_unique<CadrlPlanner>(
        settings.cadrl_weights.empty() ? DefaultCadrlModelPath() : settings.cadrl_weights);
  }
  if (name == "orca") {
    OrcaPlannerOptions o;
    o.obstacles_reactive = false;  // scenario obstacles ignore the robot (paper protocol)
    return std::make_unique<OrcaPlanner>(o);
  }
  if (name == "straight") return std::make_unique<StraightToSubgoal>();
  throw InputError("<flags>", "--local", name, "unknown local planner; known: cadrl, orca, straight");
}

}  // namespace stwp::experiments
