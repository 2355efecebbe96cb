#pragma once
// The CrowdNav-style crossing world used to train and to test local planners: a robot and a
// few agents crossing a circle in open space, on the core Simulator's step-wise API. The
// agents walk to the antipodal point of their start with ORCA among themselves and never
// react to the robot (the robot is invisible to them), as in CrowdNav's "invisible" test.
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "stwp/core/navigation.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/local/orca.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp {

struct CircleCrossingOptions {
  int num_agents = 5;           ///< agents on the circle
  double circle_radius = 4.0;   ///< agents start on it, goal = antipodal point [m]
  double agent_radius = 0.3;    ///< [m]
  double agent_speed = 1.0;     ///< agents' preferred speed [m/s] (CrowdNav: 1)
  double position_noise = 0.5;  ///< uniform +- noise on each start coordinate [m]
  double spawn_gap = 0.2;       ///< required surface gap between spawn/goal points [m]
  Vec2 robot_start = Vec2(0.0, -4.0);
  Vec2 robot_goal = Vec2(0.0, 4.0);
  /// Agents avoid each other by ORCA; false = they walk straight through each other.
  bool agents_avoid_each_other = true;
  double time_limit = 25.0;     ///< [s] (CrowdNav: 25 s)
  double goal_tolerance = 0.5;  ///< [m]

  bool IsValid(std::string* error) const;
};

/// A scripted agent (corridor scenes): it walks a -> b -> a -> ... in straight lines at its
/// preferred speed, blind to everyone, like the yoyo obstacles of the experiments.
struct AgentScript {
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  /// It waits at a until the robot comes this close to the middle of a-b [m]; 0 = it walks
  /// from t = 0.
  double trigger_range = 0.0;
  /// Distance along its a-b-a cycle at which it starts [m] (when it walks from t = 0).
  double phase = 0.0;
};

/// One sampled scene.
struct CrossingScene {
  Vec2 start = Vec2::Zero();
  Vec2 goal = Vec2::Zero();
  double start_yaw = 0.0;  ///< facing the goal
  std::vector<CrowdAgent> agents;
  bool agents_avoid_each_other = true;
  double time_limit = 25.0;
  double goal_tolerance = 0.5;
  /// The walls; null = the world's open square.
  std::shared_ptr<const StaticMap> map;
  /// Empty, or one per agent: then every agent follows its script (agents_avoid_each_other
  /// is ignored).
  std::vector<AgentScript> scripts;
};

/// CrowdNav's circle crossing: each agent at a uniformly random angle on the circle plus
/// noise, its goal the antipodal point; starts and goals rejected (and redrawn) when closer
/// than radii + spawn_gap to the robot's start/goal or another agent's start/goal.
CrossingScene MakeCircleCrossing(const CircleCrossingOptions& options, std::mt19937_64* rng);

/// Training scenes: the robot crosses a circle of random radius in a random direction and
/// 1..max_agents agents of random speed cross it too.
struct RandomCrossingOptions {
  int min_agents = 1;
  int max_agents = 5;
  /// Circle radius range [m]; up to 6 m so that goal distances up to ~12 m are seen.
  double min_radius = 2.5, max_radius = 6.0;
  double min_agent_speed = 0.3, max_agent_speed = 1.0;    ///< [m/s]
  double min_agent_radius = 0.2, max_agent_radius = 0.5;  ///< [m]
  double position_noise = 0.5;
  /// The robot starts turned from its goal direction by up to this angle [rad], so that
  /// training sees every heading error (a new subgoal can lie anywhere around the robot).
  double max_heading_offset = 3.14159265358979323846;
  double time_limit = 25.0;
  double goal_tolerance = 0.5;
  bool IsValid(std::string* error) const;
};
CrossingScene MakeRandomCrossing(const RandomCrossingOptions& options, std::mt19937_64* rng);

/// Corridor scenes for training and testing near walls: a straight corridor with side
/// recesses (doors), the robot driving from one end to the other, obstacles crossing the
/// corridor wall to wall (some waiting until the robot comes near, as the experiments'
/// triggered obstacles), sometimes one walking along it.
struct CorridorCrossingOptions {
  double min_width = 1.6, max_width = 3.0;     ///< corridor width [m]
  double min_length = 10.0, max_length = 16.0;  ///< corridor length [m]
  int min_crossers = 1, max_crossers = 4;      ///< obstacles crossing it
  double min_speed = 0.2, max_speed = 1.0;     ///< obstacle speeds [m/s]
  double min_agent_radius = 0.2, max_agent_radius = 0.4;  ///< [m]
  /// Fraction of crossers that wait until the robot is within trigger_range of their leg's
  /// middle; the others walk from t = 0 from a random point of their cycle.
  double trigger_fraction = 0.5;
  double trigger_range = 3.0;  ///< [m]
  /// Largest offset along the corridor between a crossing leg's two ends (diagonal legs) [m].
  double max_leg_skew = 1.0;
  double along_fraction = 0.3;  ///< scenes with one obstacle walking along the corridor
  int max_doors = 3;            ///< side recesses, 0.9-1.5 m wide, 1-3 m deep
  double max_heading_offset = 1.5707963267948966;  ///< start heading off the goal [rad]
  double resolution = 0.05;                         ///< map cells [m]
  double time_limit = 30.0;
  double goal_tolerance = 0.5;
  bool IsValid(std::string* error) const;
};
/// `robot_radius` builds the map's inflation and keeps spawn points off the robot's start.
CrossingScene MakeCorridorCrossing(const CorridorCrossingOptions& options, double robot_radius,
                                   std::mt19937_64* rng);

struct CrossingWorldOptions {
  /// Simulator settings; the world sets stop_after_collisions = 1 (an episode ends at the
  /// first collision event, as in CrowdNav) unless told otherwise.
  SimOptions sim = DefaultSim();
  OrcaCrowdOptions crowd;       ///< the agents' ORCA
  double map_half_size = 12.0;  ///< the open square world is [-h, h]^2 [m]
  RobotParams
      robot;  ///< the robot (RobotParams defaults, docs/core-model.md#robot-and-world-defaults)

  static SimOptions DefaultSim();
};

/// The step-wise crossing world around core's Simulator.
class CrossingWorld {
 public:
  explicit CrossingWorld(CrossingWorldOptions options = {});

  void Reset(const CrossingScene& scene, std::uint64_t seed);
  const LocalObservation& Observe() { return sim_.Observe(); }
  /// Holds `command` for `duration` (rounded to physics steps; stops at the episode end);
  /// the agents' ORCA runs every physics step. Returns the smallest surface gap to any agent
  /// seen in the interval, minus the collision margin (collision_distance - robot radius).
  double Advance(const VelocityCommand& command, double duration);
  bool done() const { return sim_.done(); }
  const EpisodeResult& result() const { return sim_.result(); }
  const Simulator& sim() const { return sim_; }
  const CrossingScene& scene() const { return scene_; }
  const std::shared_ptr<const StaticMap>& map() const { return map_; }
  /// Smallest surface gap minus margin at the current state.
  double CurrentGap() const;

 private:
  void StepCrowd();

  CrossingWorldOptions options_;
  std::shared_ptr<const StaticMap> map_;
  Simulator sim_;
  CrossingScene scene_;
  std::vector<CrowdAgent> crowd_;
  std::vector<double> travelled_;  ///< scripted agents: distance along their cycle, < 0 = waiting
};

struct CrossingEpisodeOutcome {
  int episode = 0;
  EpisodeStatus status = EpisodeStatus::kRunning;
  bool success = false, collision = false, timeout = false;
  double time = 0.0;          ///< at the end [s]
  double time_to_goal = 0.0;  ///< when success [s]
  double path_length = 0.0;   ///< [m]
  double min_gap = 0.0;       ///< smallest robot-agent surface gap [m]
};

struct CrossingEvalSummary {
  int episodes = 0;
  double success_rate = 0.0, collision_rate = 0.0, timeout_rate = 0.0;
  double mean_time_to_goal = 0.0;  ///< over successful episodes [s]
  double mean_path_length = 0.0;   ///< over successful episodes [m]
  double mean_min_gap = 0.0;       ///< over all episodes [m]
  double wall_time_s = 0.0;       ///< wall time of the whole evaluation
  double mean_act_time_s = 0.0;   ///< wall time per Act() call
  std::vector<CrossingEpisodeOutcome> outcomes;
};

/// Runs `episodes` circle crossings with `planner` acting every sim.local_period; episode e's
/// scene comes from MakeRng(seed, e, "circle-crossing"), so two planners evaluated with the
/// same seed face the same scenes.
CrossingEvalSummary EvaluateCircleCrossing(LocalPlanner* planner,
                                           const CircleCrossingOptions& scene_options,
                                           const CrossingWorldOptions& world_options, int episodes,
                                           std::uint64_t seed);
/// The same over corridor scenes: episode e's scene comes from MakeRng(seed, e,
/// "corridor-crossing"); wall collisions end an episode as collisions do.
CrossingEvalSummary EvaluateCorridorCrossing(LocalPlanner* planner,
                                             const CorridorCrossingOptions& scene_options,
                                             const CrossingWorldOptions& world_options,
                                             int episodes, std::uint64_t seed);

}  // namespace stwp
