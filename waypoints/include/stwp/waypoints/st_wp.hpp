#pragma once
// The ST-WP waypoint generator (paper, docs/waypoints.md#subgoal-selection-and-st-wp): the global
// plan gives landmarks (paper Alg. 1); the current landmark is the mid target; the front-end (timed
// Delaunay graph + state-time A*) finds a timed path towards it among the observed obstacles; the
// back-end refines that path into a smooth, feasible, collision-free B-spline against the static
// map and the obstacles' predictions; the subgoal for the local planner is picked on it.
//
// Replanning (docs/waypoints.md#subgoal-selection-and-st-wp): the mid planner runs at least every
// replan_interval and whenever the robot comes within landmark_reach_radius of the mid target
// (which then advances to the next landmark); the global plan is recomputed on a new goal (Reset)
// or after max_mid_failures consecutive mid-planner failures, when the obstacle layer (parked
// obstacles as temporary static obstacles, global/obstacle_layer.hpp) blocks the plan or
// loses an obstacle the plan went round, and on OnNoProgress.
#include <memory>
#include <string>
#include <vector>

#include "stwp/backend/bspline_refiner.hpp"
#include "stwp/backend/ceres_refiner.hpp"
#include "stwp/backend/ipopt_refiner.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/frontend/frontend.hpp"
#include "stwp/global/global_planner.hpp"
#include "stwp/global/landmarks.hpp"
#include "stwp/waypoints/subgoal_selector.hpp"
#include "stwp/waypoints/waypoint_generators.hpp"

namespace stwp {

/// Which refiner the mid planner uses; kNone hands the front-end path on unrefined.
enum class StwpBackend { kCeres, kIpopt, kNone };
/// The names of StwpBackend's values: ToString and FromName read only this table.
inline constexpr EnumName<StwpBackend> kStwpBackendNames[] = {
    {StwpBackend::kCeres, "ceres"},
    {StwpBackend::kIpopt, "ipopt"},
    {StwpBackend::kNone, "none"},
};
inline const char* ToString(StwpBackend value) { return NameOf(kStwpBackendNames, value); }
/// "ceres" | "ipopt" | "none"; false otherwise.
bool StwpBackendFromString(const std::string& name, StwpBackend* backend);

struct SpatioTemporalWaypointsOptions {
  GlobalPlannerOptions global;  ///< the global plan (start/goal nudged to free space)
  LandmarkOptions landmarks;    ///< paper Alg. 1; final_goal_only is the ablation
  FrontendOptions frontend;     ///< graph + search (the robot is the generator's)
  StwpBackend backend = StwpBackend::kCeres;
  /// When backend == kCeres / kIpopt. The defaults allow at most 2 weight doublings and 5
  /// rebounds (the next cycle comes within replan_interval anyway).
  backend::CeresRefinerOptions ceres;
  backend::IpoptRefinerOptions ipopt;
  /// On the final trajectory; max_lead_time 3 s here (a deviation from the reference rule, which
  /// is max_lead_time = infinity).
  SubgoalOptions subgoal;
  /// false: the initial spline is a straight line to the mid target (ablation).
  bool use_frontend = true;
  double control_point_distance =
      0.4;  ///< knot span ts = this / v_max (docs/backend.md#the-problem) [m]; > 0
  double clearance = 0.5;                   ///< s_f of the refinement [m]; > 0
  double replan_interval = 0.5;             ///< mid replan at least this often [s]; > 0
  double landmark_reach_radius = 1.0;       ///< advance the mid target within this [m]; > 0
  int max_mid_failures = 3;                 ///< consecutive failures before a global replan; >= 1
  double min_global_replan_interval = 2.0;  ///< simulated seconds between global replans; >= 0
  /// A failed mid plan keeps the previous trajectory this long [s]; >= 0.
  double keep_trajectory_s = 2.0;
  /// A subgoal on the trajectory (not the goal) that is no further than this from the robot
  /// [m] because the trajectory's next max_lead_time seconds stay that close (the plan waits
  /// or creeps for a predicted obstacle) is sent as a hold (WaypointReport::subgoal_hold): the
  /// local planner stops there instead of driving through it. 0 = never (every subgoal is a
  /// point to pass); >= 0.
  double hold_distance = 0.0;
  /// Wall-clock safety caps [s]; > 0. The work budgets decide (global_max_expansions, the
  /// front-end's max_expansions, backend_max_iterations), so that results do not depend on
  /// the machine's load; a cap that fires is counted (WaypointReport::wall_clock_caps).
  double global_budget_s = 5.0;                 ///< one global plan
  std::int64_t global_max_expansions = 200000;  ///< of one global plan; >= 1
  double frontend_budget_s = 0.5;               ///< one front-end call
  double backend_budget_s = 0.5;                ///< one refinement
  ObstacleLayerOptions layer;                   ///< parked obstacles (on by default)
  /// Solver iterations of one refinement; >= 1. Bounds the cycle deterministically: a
  /// hopeless refinement stops here and the fallbacks take over.
  std::int64_t backend_max_iterations = 60;

  /// Defaults: the baselines' global planner options (start/goal nudging).
  SpatioTemporalWaypointsOptions();
  bool IsValid(std::string* error) const;
  /// IsValid, and the parts that depend on the robot (the robot itself, the front-end's
  /// drive speeds <= robot.v_max).
  bool IsValidFor(const RobotParams& robot, std::string* error) const;
};

/// True when `spline` has control points and every one is finite.
bool FiniteSpline(const UniformBspline& spline);

/// What the last mid-planner run did (for reports, pictures and benchmarks).
struct MidPlanReport {
  bool ran = false;
  bool checked_trajectory = false;  ///< a trajectory came out and passed its check
  std::string reason;               ///< why it ran / why it failed
  Vec2 target = Vec2::Zero();  ///< the mid target (current landmark)
  FrontendStatus frontend_status = FrontendStatus::kInvalidInput;
  backend::RefineStatus refine_status = backend::RefineStatus::kInvalidInput;
  double frontend_time_s = 0.0, backend_time_s = 0.0, subgoal_time_s = 0.0;
  int frontend_points = 0;
  int refine_iterations = 0;

  /// The run produced a checked trajectory (`reason` says why not).
  bool ok() const { return checked_trajectory; }
};

class SpatioTemporalWaypoints : public WaypointGenerator {
 public:
  /// The one robot of every stage (global plan, front-end, refinement limits, sensing
  /// window; the radius of the map passed to Reset must be robot.radius). Throws InputError
  /// for invalid options or robot.
  explicit SpatioTemporalWaypoints(
      const SpatioTemporalWaypointsOptions& options = SpatioTemporalWaypointsOptions(),
      const RobotParams& robot = RobotParams());
  ~SpatioTemporalWaypoints() override;

  std::string name() const override { return "ST-WP"; }
  /// Plans globally (the plan is reported by the first Update) and computes the landmarks.
  /// Throws InputError for a null map.
  void Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) override;
  WaypointReport Update(const WaypointQuery& query) override;
  std::vector<Vec2> GlobalPath() const override { return plan_.path; }
  std::string OnNoProgress(const WaypointQuery& query) override;
  const ObstacleLayer& layer() const { return planner_->layer(); }

  const SpatioTemporalWaypointsOptions& options() const { return options_; }
  const RobotParams& robot() const { return robot_; }
  const GlobalPlan& plan() const { return plan_; }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  int current_landmark() const { return current_; }
  /// The current mid-term trajectory (spline time 0 = when it was planned); may be empty.
  const UniformBspline& trajectory() const { return trajectory_; }
  double trajectory_time() const { return trajectory_time_; }
  const MidPlanReport& last_mid_plan() const { return mid_; }
  const backend::RefineResult& last_refine() const { return refine_; }
  const FrontendResult& last_frontend() const { return frontend_; }
  int global_replans() const { return global_replans_; }

  /// One mid-planner run for `query` towards `target` (front-end, back-end), without the
  /// replanning rules: what a benchmark of the ST-WP cycle times. Fills last_*().
  bool PlanMid(const WaypointQuery& query, const Vec2& target);

 private:
  void PlanGlobal(const Vec2& from, const Vec2& velocity, double time);
  double knot_span() const { return options_.control_point_distance / robot_.v_max; }

  SpatioTemporalWaypointsOptions options_;
  RobotParams robot_;
  std::shared_ptr<const StaticMap> map_;
  std::unique_ptr<LayeredGlobalPlanner> planner_;
  std::unique_ptr<backend::BsplineRefiner> refiner_;
  SubgoalSelector selector_;
  GlobalPlan plan_;
  std::vector<Landmark> landmarks_;
  Vec2 goal_ = Vec2::Zero();
  int current_ = 0;
  bool has_episode_ = false;
  bool report_global_ = false;  // the Reset plan is reported by the next Update
  double pending_global_time_s_ = 0.0;
  double last_global_time_ = -1e300;
  int global_replans_ = 0;
  int mid_failures_ = 0;
  bool has_trajectory_ = false;
  UniformBspline trajectory_;
  double trajectory_time_ = -1e300;  // simulated time the trajectory was planned at
  double last_mid_time_ = -1e300;
  MidPlanReport mid_;
  backend::RefineResult refine_;
  FrontendResult frontend_;
  bool has_previous_subgoal_ = false;
  Vec2 previous_subgoal_ = Vec2::Zero();
  int caps_ = 0;                // wall-clock caps since the last report
  std::string pending_reason_;  // set by OnNoProgress, reported by the next Update
  std::vector<FallbackNote> fallbacks_;  // taken since the last report
};

}  // namespace stwp
