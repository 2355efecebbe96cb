#pragma once
// The interfaces between the layers: what a waypoint generator (SUB-WP, SH-WP, ST-WP) sees
// and returns. The simulator drives these; every generator implements WaypointGenerator.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/faults.hpp"
#include "stwp/core/obstacle.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

struct RobotState {
  Vec2 position = Vec2::Zero();
  double yaw = 0.0;
  Vec2 velocity = Vec2::Zero();  ///< world frame
  double omega = 0.0;
};

struct WaypointQuery {
  double time = 0.0;  ///< simulated time [s]
  RobotState robot;
  std::vector<Obstacle> obstacles;          ///< within sensing range only
  double sensing_range = 3.5;               ///< [m]: what is not in `obstacles` is not here
};

/// A named fallback a generator took instead of its normal output, and why: kinds are short
/// snake_case names (docs/reliability.md#faults lists them), counted per episode in
/// EpisodeResult::fallbacks.
struct FallbackNote {
  std::string kind;
  std::string reason;
};

/// What a generator returns each time it is asked.
struct WaypointReport {
  Vec2 subgoal = Vec2::Zero();
  bool subgoal_is_goal = false;
  /// The generator asks the local planner to stop at the subgoal, not to drive through it:
  /// its timed plan waits there (ST-WP). A local planner treats it as it treats the goal.
  bool subgoal_hold = false;
  bool subgoal_changed = false;   ///< differs from the previous call's subgoal
  bool global_replanned = false;  ///< a global plan was (re)computed in this call
  bool mid_replanned = false;     ///< the mid planner ran in this call (ST-WP)
  /// Planning failed in this call and a fallback gave the subgoal (`fallbacks` says which
  /// and why).
  bool planning_failed = false;
  std::string reason;             ///< why the subgoal changed / why a replan happened
  double planning_time_s = 0.0;   ///< wall time spent in this call
  /// Planning stages of this call stopped by their wall-clock safety cap instead of their
  /// work budget (expansions, iterations): only then can the machine's load change the plan.
  int wall_clock_caps = 0;
  double global_time_s = 0.0, frontend_time_s = 0.0, backend_time_s = 0.0;
  std::vector<Vec2> planned_path;  ///< current mid-term (or global) plan, for pictures
  /// Fallbacks taken in this call (empty: the normal path); the subgoal still comes from a
  /// checked plan or from the last fallback listed.
  std::vector<FallbackNote> fallbacks;

  /// The subgoal comes from this call's plan, not from a fallback after a failed plan.
  bool ok() const { return !planning_failed; }
};

class WaypointGenerator {
 public:
  virtual ~WaypointGenerator() = default;
  virtual std::string name() const = 0;
  /// Starts a new episode on `map` from start to goal (plans globally).
  virtual void Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) = 0;
  /// The current subgoal for the robot; called at the generator's own rate.
  virtual WaypointReport Update(const WaypointQuery& query) = 0;
  /// The global path of the current plan (for pictures and SH-WP/SUB-WP), may be empty.
  virtual std::vector<Vec2> GlobalPath() const { return {}; }
  /// The robot has made no progress towards the goal for a while (RunEpisode's detector):
  /// the generator does something about it (replans, picks a detour) and says what, for the
  /// episode's stuck_events. The next Update() reports the new subgoal.
  virtual std::string OnNoProgress(const WaypointQuery& query) {
    (void)query;
    return "none";
  }
  /// Test-only fault injection (core/faults.hpp). RunEpisode sets SimOptions::faults before
  /// every Reset, so a generator reused across episodes never keeps an old plan.
  void SetFaultPlan(const FaultPlan& plan) { faults_ = plan; }
  const FaultPlan& fault_plan() const { return faults_; }

 protected:
  FaultPlan faults_;  ///< empty: no fault
};

/// The generators' last check before a subgoal leaves them (docs/reliability.md#faults):
/// `candidate` is returned when it is finite and the robot disc there is clear of the static
/// map (StaticMap::IsFree), or when it is `goal` (which the simulator validated). Otherwise
/// the previous subgoal when there is one (`previous`, not null) and it passes the same check
/// (fallback "previous_subgoal"), else the robot's own position (fallback "hold_position":
/// the robot stops until a later call has a good subgoal). The fallback and `why` (what
/// produced the candidate) are appended to report->fallbacks.
Vec2 GuardSubgoal(const StaticMap& map, const Vec2& candidate, const Vec2& goal,
                  const Vec2* previous, const Vec2& robot, const std::string& why,
                  WaypointReport* report);
/// Finite, and the robot disc at p is clear of the static map (or p is `goal`).
bool SubgoalAcceptable(const StaticMap& map, const Vec2& p, const Vec2& goal);

/// What a local planner sees each control step. It is fed the subgoal, never the far goal.
struct LocalObservation {
  double time = 0.0;   ///< simulated time [s]
  double dt = 0.1;     ///< control period [s]
  RobotState robot;
  RobotParams params;
  Vec2 subgoal = Vec2::Zero();
  bool subgoal_is_goal = false;
  bool subgoal_hold = false;  ///< WaypointReport::subgoal_hold: stop there, do not pass it
  std::vector<Obstacle> obstacles;          ///< within sensing range only
  const StaticMap* map = nullptr;           ///< the known static map (may be null)
};

/// A velocity command: (v, omega) for a differential-drive robot; `velocity` (world frame)
/// when RobotParams::holonomic. Planners fill both where they can.
struct VelocityCommand {
  double v = 0.0;
  double omega = 0.0;
  Vec2 velocity = Vec2::Zero();
};

class LocalPlanner {
 public:
  virtual ~LocalPlanner() = default;
  virtual std::string name() const = 0;
  /// Starts a new episode; planners with randomness derive it from `seed`.
  virtual void Reset(std::uint64_t seed) { (void)seed; }
  virtual VelocityCommand Act(const LocalObservation& observation) = 0;
  /// A short, human-readable account of the last Act() (recorded in traces, printed by
  /// stwp-run's trace.csv); empty by default.
  virtual std::string Explain() const { return {}; }
};

}  // namespace stwp
