#pragma once
// The two baseline waypoint generators of the experiment (docs/waypoints.md). Both pick the subgoal
// from the global path alone, ignoring dynamic obstacles.
//
// SUB-WP (SubsamplingWaypoints): waypoints every `spacing` metres of arc length along the
// global path, plus the goal. The current waypoint advances when the robot comes within
// `reach_radius` of it; within `goal_radius` of the goal the subgoal is the goal. The global
// path is planned only on Reset (a new goal).
//
// SH-WP (SpatialHorizonWaypoints): the subgoal is the point of the dense global path furthest
// along it whose distance from the robot lies in (horizon - tolerance, horizon + tolerance);
// the goal within `goal_radius`. When no point qualifies the global path is replanned from
// the robot's position (at most once per min_replan_interval).
//
// Both plan on the static map plus the obstacle layer (obstacle_layer.hpp: parked obstacles
// as temporary static obstacles), replan when a parked obstacle blocks the plan or leaves,
// and replan from the robot's position on OnNoProgress.
//
// GoalOnly: the final goal and nothing else (the reference arm "are waypoints needed?").
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/navigation.hpp"
#include "stwp/global/global_planner.hpp"
#include "stwp/waypoints/obstacle_layer.hpp"

namespace stwp {

/// Options for the global plans both baselines make (start/goal nudging on by default, since
/// a replan starts wherever the robot happens to be).
GlobalPlannerOptions DefaultBaselinePlannerOptions();

struct SubsamplingWaypointsOptions {
  GlobalPlannerOptions planner = DefaultBaselinePlannerOptions();
  double spacing = 3.0;            ///< waypoint spacing along the path [m], > 0
  double reach_radius = 1.2;       ///< advance when this close to the current waypoint [m], > 0
  double goal_radius = 3.0;        ///< the goal becomes the subgoal within this distance [m], >= 0
  /// Wall-clock safety cap of one global plan [s], > 0; the expansion limit is the budget
  /// that decides (the cap fires only on an overloaded machine, and is counted).
  double planning_budget_s = 5.0;
  std::int64_t planning_max_expansions = 200000;  ///< expansion limit of one plan, > 0
  ObstacleLayerOptions layer;                     ///< parked obstacles (on by default)

  bool IsValid(std::string* error) const;
};

class SubsamplingWaypoints : public WaypointGenerator {
 public:
  /// Throws InputError for invalid options or robot (the global plan's limits; maps passed
  /// to Reset must be built for robot.radius).
  explicit SubsamplingWaypoints(const SubsamplingWaypointsOptions& options = {},
                                const RobotParams& robot = RobotParams());

  std::string name() const override { return "SUB-WP"; }
  void Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) override;
  WaypointReport Update(const WaypointQuery& query) override;
  std::vector<Vec2> GlobalPath() const override { return plan_.path; }
  std::string OnNoProgress(const WaypointQuery& query) override;

  const GlobalPlan& plan() const { return plan_; }
  const std::vector<Vec2>& waypoints() const { return waypoints_; }
  int current_index() const { return current_; }
  const ObstacleLayer& layer() const { return planner_.layer(); }

 private:
  // Plans from `from` at simulated `time` and lays the waypoints along the new path; returns
  // a reason text.
  std::string Replan(const Vec2& from, double time);

  SubsamplingWaypointsOptions options_;
  LayeredGlobalPlanner planner_;
  GlobalPlan plan_;
  Vec2 goal_ = Vec2::Zero();
  std::vector<Vec2> waypoints_;
  int current_ = 0;
  bool has_episode_ = false;
  bool planned_in_reset_ = false;
  double reset_planning_time_s_ = 0.0;
  bool has_previous_ = false;
  Vec2 previous_subgoal_ = Vec2::Zero();
  std::string pending_reason_;  // set by OnNoProgress, reported by the next Update
  double pending_time_s_ = 0.0;
  int pending_caps_ = 0;
  std::vector<FallbackNote> pending_fallbacks_;  // of plans made outside Update
};

struct SpatialHorizonWaypointsOptions {
  GlobalPlannerOptions planner = DefaultBaselinePlannerOptions();
  double horizon = 3.0;      ///< H [m], > tolerance
  double tolerance = 1.0;    ///< the annulus is (H - tol, H + tol) [m], > 0
  double goal_radius = 3.0;  ///< the goal becomes the subgoal within this distance [m], >= 0
  double min_replan_interval = 1.0;  ///< simulated seconds between replans, >= 0
  /// Only path points after the robot's progress point (the nearest path point, searched
  /// forward from the last one) count, so the subgoal never jumps back along the path.
  bool forward_only = true;
  /// Arc-length window [m] in which the progress point may move forward per call, > 0.
  double progress_window = 6.0;
  /// Deviation from the reference rule (false there,
  /// docs/waypoints.md#deviations-from-the-reference-design-and-the-paper): the subgoal is taken
  /// from the part of the path ahead that the robot can see (the visible prefix: up to the first
  /// path point hidden by the raw map). Without it the furthest annulus point can lie behind a
  /// wall, e.g. on the other leg of a U-turn. When the visible prefix has no annulus point (at a
  /// corner) the subgoal is its last point. Replanning still follows the reference rule: only when
  /// no path point ahead lies in the annulus at all.
  bool require_line_of_sight = true;
  /// A path point is in line of sight when the robot's disc, swept along the segment from the
  /// robot to it, keeps this margin from the raw map [m], >= 0: the raw ESDF along the
  /// segment is at least map.robot_radius + line_of_sight_margin (0.3 + 0.1 = 0.4 m by
  /// default), or the robot's own ESDF distance when that is smaller (so a robot already
  /// close to a wall still sees along it). A thin ray would let the subgoal be seen past a
  /// door jamb that the robot cannot drive past in a straight line.
  double line_of_sight_margin = 0.1;
  /// Wall-clock safety cap of one global plan [s], > 0 (see SubsamplingWaypointsOptions).
  double planning_budget_s = 5.0;
  std::int64_t planning_max_expansions = 200000;  ///< expansion limit of one plan, > 0
  ObstacleLayerOptions layer;                     ///< parked obstacles (on by default)

  bool IsValid(std::string* error) const;
};

class SpatialHorizonWaypoints : public WaypointGenerator {
 public:
  /// Throws InputError for invalid options.
  explicit SpatialHorizonWaypoints(const SpatialHorizonWaypointsOptions& options = {},
                                   const RobotParams& robot = RobotParams());

  std::string name() const override { return "SH-WP"; }
  void Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) override;
  WaypointReport Update(const WaypointQuery& query) override;
  std::vector<Vec2> GlobalPath() const override { return plan_.path; }
  std::string OnNoProgress(const WaypointQuery& query) override;

  const GlobalPlan& plan() const { return plan_; }
  int replans() const { return replans_; }
  const ObstacleLayer& layer() const { return planner_.layer(); }

 private:
  enum class Pick { kNone, kAnnulus, kVisibleFallback };
  // The subgoal's path index and how it was chosen (index -1 with kNone).
  Pick FindSubgoal(const Vec2& robot, int* index);
  // Returns the planner's note (what the obstacle layer did), may be empty.
  std::string Replan(const Vec2& from, const Vec2& velocity, double time);

  SpatialHorizonWaypointsOptions options_;
  LayeredGlobalPlanner planner_;
  std::shared_ptr<const StaticMap> map_;  // the map the current plan was made on
  GlobalPlan plan_;
  Vec2 goal_ = Vec2::Zero();
  int progress_ = 0;
  int replans_ = 0;
  double last_replan_time_ = -1e300;
  bool has_episode_ = false;
  bool pending_reset_plan_ = false;
  double reset_planning_time_s_ = 0.0;
  bool has_previous_ = false;
  Vec2 previous_subgoal_ = Vec2::Zero();
  std::string pending_reason_;  // set by OnNoProgress, reported by the next Update
  double pending_time_s_ = 0.0;
  int pending_caps_ = 0;
  int caps_ = 0;  // wall-clock caps of the plans made in this call
};

/// The final goal as the only subgoal: the local planner alone finds the way.
class GoalOnly : public WaypointGenerator {
 public:
  std::string name() const override { return "goal-only"; }
  void Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) override;
  WaypointReport Update(const WaypointQuery& query) override;

 private:
  Vec2 goal_ = Vec2::Zero();
  bool first_ = true;
};

}  // namespace stwp
