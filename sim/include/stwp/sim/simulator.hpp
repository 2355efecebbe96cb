#pragma once
// The 2-D episode simulator (docs/simulator.md): a fixed-step world with the static map, a disc
// robot (differential drive with velocity and acceleration limits, or holonomic), dynamic obstacles
// moving per the scenario model (they never react to the robot), optional trainer-driven
// agents, sensing within range (optionally occluded by walls), and the waypoint generator
// and local planner called at their own rates. Semantics in docs/simulator.md.
//
// Two ways in:
//  * RunEpisode(): one whole episode with a generator (may be null) and a local planner.
//  * Simulator: Reset / Observe / Step, for trainers that drive the world themselves.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/faults.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/core/types.hpp"
#include "stwp/sim/scenario.hpp"
#include "stwp/sim/trace.hpp"

namespace stwp {

struct SimOptions {
  double physics_dt = 0.05;          ///< physics step [s]; > 0 and <= 0.05
  double waypoint_period = 0.1;      ///< waypoint generator period [s]; a multiple of physics_dt
  double local_period = 0.1;         ///< local planner period [s]; a multiple of physics_dt
  double collision_distance = 0.35;  ///< centre-to-surface distance below which a collision
                                     ///< event fires [m]; > 0
  double rearm_distance = 0.5;       ///< a source re-arms once the distance exceeds this [m];
                                     ///< >= collision_distance
  bool occlusion = false;            ///< walls hide dynamic obstacles (ray march on the raw grid)
  bool allow_reverse = false;        ///< differential drive: allow v < 0 (down to -v_max)
  int stop_after_collisions = 0;     ///< end the episode at this many collisions; 0 = never
                                     ///< (the paper's protocol runs to goal or time limit); >= 0
  bool record_trace = false;         ///< fill EpisodeResult::trace
  int trace_every = 1;               ///< physics steps per trace frame; >= 1
  bool catch_planner_exceptions = true;  ///< a throwing planner ends the episode with
                                         ///< kPlannerError instead of propagating
  /// RunEpisode's no-progress detector: when the robot's path distance to the goal (on the
  /// inflated static map) has not fallen by progress_epsilon for this long, a stuck event is
  /// recorded and the generator's OnNoProgress() reacts [s]; 0 = off; >= 0.
  double stuck_after_s = 10.0;
  double progress_epsilon = 0.25;  ///< [m]; > 0
  /// Below this speed the robot counts as standing still (EpisodeResult::max_still_s) [m/s].
  double still_speed = 0.05;
  /// A timeout whose longest standstill lasted at least this long is a frozen timeout
  /// (EpisodeResult::frozen) [s]; > 0.
  double frozen_after_s = 30.0;
  /// RunEpisode ends at t = 0 with kUnreachable when no path joins start and goal on the
  /// inflated static map.
  bool check_reachable = true;
  /// After this many stuck events in a row (no progress in between), RunEpisode ends the
  /// episode with kBlocked when no path joins the robot and the goal around the obstacles
  /// that stand still at that moment; 0 = never; >= 0.
  int blocked_after_stuck = 3;
  // Overrides of the scenario's values; unset = take them from the Scenario (defaults 180 s,
  // 0.5 m, 3.5 m: docs/simulator.md#robot-model).
  std::optional<double> time_limit;      ///< episode limit [s]; > 0
  std::optional<double> goal_tolerance;  ///< [m]; > 0
  std::optional<double> sensing_range;   ///< [m]; > 0
  std::optional<bool> holonomic;         ///< holonomic robot instead of differential drive
  /// Test-only fault injection (core/faults.hpp, docs/reliability.md#faults); empty in every
  /// normal run. The simulator applies kObservationDropout and kObstacleTeleport; RunEpisode
  /// hands the plan to the generator for the others.
  FaultPlan faults;

  /// Returns false and names the first bad field and the violated bound in *error.
  bool IsValid(std::string* error) const;
};

/// The robot of an episode: the scenario's, with the options' sensing_range and holonomic
/// overrides applied where set. The one value the simulator drives and every planner of the
/// episode is constructed with (docs/core-model.md#robot-and-world-defaults). Not validated.
RobotParams EffectiveRobot(const Scenario& scenario, const SimOptions& options);

enum class EpisodeStatus {
  kRunning,             ///< not finished (step-wise API only)
  kSuccess,             ///< goal reached within the limit with < 2 collisions
  kTooManyCollisions,   ///< goal reached within the limit, but with >= 2 collisions
  kTimeout,             ///< time limit reached before the goal
  kStoppedOnCollision,  ///< SimOptions::stop_after_collisions reached
  kInvalidScenario,     ///< bad scenario / map / robot parameters (see message)
  kInvalidStart,        ///< the start is outside the map, in a wall or in a static obstacle
  kInvalidGoal,         ///< the goal is outside the map, in a wall or in a static obstacle
  kUnreachable,         ///< no path joins start and goal on the inflated static map
  kBlocked,             ///< stuck, and obstacles standing still close every way to the goal
  kInvalidCommand,      ///< the local planner returned a non-finite command
  kPlannerError,        ///< a planner threw (see message)
};
/// The names of EpisodeStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<EpisodeStatus> kEpisodeStatusNames[] = {
    {EpisodeStatus::kRunning, "running"},
    {EpisodeStatus::kSuccess, "success"},
    {EpisodeStatus::kTooManyCollisions, "too_many_collisions"},
    {EpisodeStatus::kTimeout, "timeout"},
    {EpisodeStatus::kStoppedOnCollision, "stopped_on_collision"},
    {EpisodeStatus::kInvalidScenario, "invalid_scenario"},
    {EpisodeStatus::kInvalidStart, "invalid_start"},
    {EpisodeStatus::kInvalidGoal, "invalid_goal"},
    {EpisodeStatus::kUnreachable, "unreachable"},
    {EpisodeStatus::kBlocked, "blocked"},
    {EpisodeStatus::kInvalidCommand, "invalid_command"},
    {EpisodeStatus::kPlannerError, "planner_error"},
};
inline const char* ToString(EpisodeStatus value) { return NameOf(kEpisodeStatusNames, value); }

/// Wall-clock timings [s] of the planning stages, one sample per call (not deterministic).
struct StageTimings {
  Summary global;                  ///< WaypointReport::global_time_s over generator calls
  Summary frontend;                ///< WaypointReport::frontend_time_s
  Summary backend;                 ///< WaypointReport::backend_time_s
  Summary generator;               ///< WaypointReport::planning_time_s (whole generator call)
  Summary local;                   ///< LocalPlanner::Act
  double generator_reset_time_s = 0.0;  ///< WaypointGenerator::Reset (the initial global plan)
  double episode_wall_time_s = 0.0;     ///< whole episode, simulator included
  double simulator_wall_time_s = 0.0;   ///< physics + sensing + bookkeeping only
};

/// One fallback a waypoint generator took (WaypointReport::fallbacks), with its time.
struct FallbackEvent {
  double time = 0.0;  ///< simulated time of the generator call [s]
  std::string kind;
  std::string reason;
};

/// One firing of RunEpisode's no-progress detector.
struct StuckEvent {
  double time = 0.0;              ///< simulated time [s]
  Vec2 position = Vec2::Zero();   ///< robot centre
  double distance_to_goal = 0.0;  ///< path distance on the inflated map [m]
  double since_progress_s = 0.0;  ///< seconds without progress when it fired
  std::string reaction;           ///< what the generator did (WaypointGenerator::OnNoProgress)
};

struct EpisodeResult {
  EpisodeStatus status = EpisodeStatus::kRunning;
  std::string message;
  std::string scenario;       ///< scenario name
  std::string generator;      ///< WaypointGenerator::name(), "none" when null
  std::string local_planner;  ///< LocalPlanner::name(), "external" for the step-wise API
  std::uint64_t seed = 0;

  bool success =
      false;  ///< the paper (docs/simulator.md#metrics-episoderesult-episoderesulttojson): goal
              ///< reached with < 2 collisions
  /// The authors' evaluation script's rule: goal reached with < 3 collisions.
  bool success_lt3 = false;
  bool reached_goal = false;  ///< within goal tolerance before the limit (any collisions)
  int collisions = 0;         ///< collision events (all sources)
  int wall_collisions = 0;
  int obstacle_collisions = 0;         ///< scenario obstacles and agents
  double time = 0.0;                   ///< simulated time at the end [s]
  std::optional<double> time_to_goal;  ///< [s], when reached_goal
  double path_length = 0.0;            ///< robot centre path [m]
  double min_clearance = 0.0;          ///< min surface-to-surface gap to walls and obstacles [m]
                                       ///< (centre-to-surface distance - robot radius)
  double min_wall_clearance = 0.0;
  double min_obstacle_clearance = 0.0;  ///< +inf without obstacles
  double final_distance_to_goal = 0.0;  ///< [m]
  int subgoal_count = 0;                ///< times the subgoal position changed (the first counts)
  int global_replans = 0;               ///< reports with global_replanned
  int mid_replans = 0;                  ///< reports with mid_replanned
  int generator_failures = 0;           ///< reports that are not ok()
  int generator_calls = 0;
  int local_calls = 0;
  int physics_steps = 0;
  std::vector<CollisionEvent> collision_events;
  std::vector<StuckEvent> stuck_events;  ///< RunEpisode's no-progress detector
  double max_still_s = 0.0;  ///< longest time below SimOptions::still_speed [s]
  bool frozen = false;       ///< a timeout with max_still_s >= SimOptions::frozen_after_s
  /// Planning calls whose wall-clock safety cap was reached (WaypointReport::wall_clock_caps):
  /// the outcome may then depend on the machine's load.
  int wall_clock_caps = 0;
  /// Fallbacks the generator took, counted per kind (every one), and the first
  /// kMaxFallbackEvents of them with time and reason.
  std::map<std::string, int> fallbacks;
  std::vector<FallbackEvent> fallback_events;
  static constexpr int kMaxFallbackEvents = 50;
  FaultPlan faults;  ///< the faults injected (SimOptions::faults; empty normally)

  StageTimings timings;  ///< wall-clock; excluded from the deterministic JSON
  EpisodeTrace trace;    ///< filled when SimOptions::record_trace

  /// The episode ran to a navigation outcome (kSuccess, kTooManyCollisions, kTimeout,
  /// kStoppedOnCollision, kBlocked). Not ok: it could not start (kInvalidScenario,
  /// kInvalidStart, kInvalidGoal, kUnreachable), a planner failed (kInvalidCommand,
  /// kPlannerError; `message` says why) or it is still kRunning. A different question from
  /// `success` (the paper's metric: did the robot reach the goal with < 2 collisions).
  bool ok() const;
};

/// JSON of the metrics ("fallbacks": {kind: count}, "fallback_events"; "faults" only when
/// faults were injected). Without timings the text is a pure function of (scenario, map,
/// planners, options, seed): byte-identical across runs.
std::string EpisodeResultToJson(const EpisodeResult& result, bool include_timings = true,
                                int indent = 2);

/// The step-wise world. Typical trainer loop:
///   sim.Reset(scenario, map, seed);
///   while (!sim.done()) { cmd = policy(sim.Observe()); sim.Step(cmd); }
/// Subgoal defaults to the goal; SetSubgoal / ApplyWaypointReport change it.
class Simulator {
 public:
  /// Throws InputError when !options.IsValid().
  explicit Simulator(const SimOptions& options = SimOptions());

  /// Starts an episode at t = 0. Throws InputError for an invalid scenario (start or goal
  /// outside the map or blocked, bad robot parameters) or a null/empty map.
  void Reset(const Scenario& scenario, std::shared_ptr<const StaticMap> map, std::uint64_t seed);

  // --- Trainer-driven agents (e.g. ORCA crowds). They are sensed and collided with like
  // scenario obstacles (ids after the scenario's), move with their velocity each physics
  // step, and never react by themselves. Add them after Reset.
  /// AddAgent and SetAgent throw InputError for a non-finite state or a radius <= 0.
  int AddAgent(const Vec2& position, const Vec2& velocity, double radius = 0.3);
  void SetAgent(int index, const Vec2& position, const Vec2& velocity);
  void SetAgentVelocity(int index, const Vec2& velocity);
  int num_agents() const { return static_cast<int>(agents_.size()); }
  const Obstacle& agent(int index) const { return agents_[index]; }

  // --- Subgoal.
  void SetSubgoal(const Vec2& subgoal, bool is_goal, bool hold = false);
  /// Sets the subgoal from a generator report and records its metrics and timings.
  void ApplyWaypointReport(const WaypointReport& report);
  /// Records one local planner call and its wall time (for the timing summary); `note`
  /// (LocalPlanner::Explain) is kept in the trace.
  void RecordLocalPlanningTime(double seconds, std::string note = {});

  // --- Stepping. A command is held until the next call. Both are no-ops once done().
  /// One physics step.
  void StepPhysics(const VelocityCommand& command);
  /// One local-planner period (local_period / physics_dt physics steps), stopping early
  /// when the episode ends.
  void Step(const VelocityCommand& command);
  /// Ends the episode with `status` (kInvalidCommand, kPlannerError, ...) and `message`.
  void Abort(EpisodeStatus status, const std::string& message);

  // --- State and observations (valid after Reset).
  bool done() const { return result_.status != EpisodeStatus::kRunning; }
  double time() const { return static_cast<double>(step_) * options_.physics_dt; }
  int step_index() const { return step_; }
  const RobotState& robot() const { return robot_; }
  const RobotParams& robot_params() const { return params_; }
  const Scenario& scenario() const { return scenario_; }
  const std::shared_ptr<const StaticMap>& map() const { return map_; }
  const SimOptions& options() const { return options_; }
  double time_limit() const { return time_limit_; }
  double goal_tolerance() const { return goal_tolerance_; }
  const Vec2& subgoal() const { return subgoal_; }
  /// Every scenario obstacle then every agent, true state at the current time.
  const std::vector<Obstacle>& AllObstacles() const { return all_obstacles_; }
  /// What the local planner sees now: obstacles within sensing range (and line of sight
  /// when occlusion is on), subgoal, robot state. The reference stays valid until the next
  /// call to a non-const method.
  const LocalObservation& Observe();
  /// What the waypoint generator sees now.
  const WaypointQuery& ObserveForGenerator();
  /// True when `to` is visible from `from`: the segment passes through no blocked raw square
  /// and stays in the map (StaticMap::SweepClear with radius 0).
  bool LineOfSight(const Vec2& from, const Vec2& to) const;
  /// Centre-to-surface distance from the robot centre to the nearest wall (raw ESDF).
  double WallDistance() const;

  /// Metrics so far; final once done(). Timings are summarised on done().
  const EpisodeResult& result() const { return result_; }
  /// Moves the result out (after done()); the simulator must be Reset before reuse.
  EpisodeResult TakeResult();

 private:
  void UpdateObstacles();
  void Sense(std::vector<Obstacle>* out) const;
  void IntegrateRobot(const VelocityCommand& command);
  void CheckCollisions();
  void RecordFrame();
  void Finish(EpisodeStatus status, const std::string& message);

  SimOptions options_;
  Scenario scenario_;
  std::shared_ptr<const StaticMap> map_;
  std::unique_ptr<ScenarioClock> clock_;
  RobotParams params_;
  double time_limit_ = 180.0, goal_tolerance_ = 0.5;
  int local_every_ = 2, waypoint_every_ = 2;  ///< periods in physics steps

  int step_ = 0;
  bool started_ = false;  ///< the t = 0 state has been checked and recorded
  RobotState robot_;
  double v_ = 0.0;  ///< signed forward speed (differential drive)
  double still_s_ = 0.0;  ///< current run below still_speed [s]
  Vec2 subgoal_ = Vec2::Zero();
  bool subgoal_is_goal_ = true;
  bool subgoal_hold_ = false;
  bool have_subgoal_ = false;
  std::vector<Obstacle> agents_;
  std::vector<Obstacle> all_obstacles_;
  std::vector<char> armed_;  ///< per source: [0] walls, then obstacles, then agents
  LocalObservation observation_;
  WaypointQuery query_;

  std::vector<double> t_global_, t_frontend_, t_backend_, t_generator_, t_local_;
  double sim_wall_s_ = 0.0;
  EpisodeResult result_;
};

/// The episode's static map: `base` with the scenario's static circles and polygons
/// rasterised in (ApplyStaticObstacles), inflated and distance-transformed for the
/// scenario robot's radius.
std::shared_ptr<const StaticMap> BuildEpisodeMap(const OccupancyGrid& base,
                                                 const Scenario& scenario);

/// Runs one episode: the generator (if any) every waypoint_period, the local planner every
/// local_period, physics every physics_dt, until goal / time limit / abort. `generator` may
/// be null: the subgoal is then the goal. The local planner is Reset with a seed derived
/// from `seed`. Never throws for a bad scenario: the result has kInvalidStart, kInvalidGoal,
/// kUnreachable (SimOptions::check_reachable) or kInvalidScenario, at t = 0. With
/// SimOptions::stuck_after_s > 0 the no-progress detector runs at every generator call.
/// Throws InputError for invalid options, std::invalid_argument (a programming error) for a
/// null local planner.
EpisodeResult RunEpisode(const Scenario& scenario, std::shared_ptr<const StaticMap> map,
                         WaypointGenerator* generator, LocalPlanner* local_planner,
                         const SimOptions& options, std::uint64_t seed);

}  // namespace stwp
