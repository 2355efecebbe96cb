#pragma once
// Per-step record of a simulated episode, for pictures and offline inspection
// (docs/simulator.md#trace-episodetrace-savetrace--loadtrace).
//
// Stored as flat arrays (structure of arrays) so recording a frame appends a fixed number of
// values and never builds per-frame containers. Frame k's obstacle positions are
// obstacle_xy[k * num_obstacles() .. (k + 1) * num_obstacles() - 1].
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

/// Kind of thing the robot came too close to.
enum class CollisionSource { kWall, kObstacle, kAgent };
/// The names of CollisionSource's values: ToString and FromName read only this table.
inline constexpr EnumName<CollisionSource> kCollisionSourceNames[] = {
    {CollisionSource::kWall, "wall"},
    {CollisionSource::kObstacle, "obstacle"},
    {CollisionSource::kAgent, "agent"},
};
inline const char* ToString(CollisionSource value) { return NameOf(kCollisionSourceNames, value); }

/// One collision event (docs/simulator.md#collision-events: counted once, re-armed past the re-arm
/// distance).
struct CollisionEvent {
  double time = 0.0;             ///< simulated time [s]
  Vec2 position = Vec2::Zero();  ///< robot centre at the event
  CollisionSource source = CollisionSource::kWall;
  int index = -1;         ///< obstacle / agent index; -1 for walls
  double distance = 0.0;  ///< centre-to-surface distance at the event [m]
};

/// A snapshot of the generator's planned path, recorded when it changes.
struct PlanSnapshot {
  double time = 0.0;
  std::vector<Vec2> path;
};

/// A subgoal the generator switched to.
struct SubgoalChange {
  double time = 0.0;
  Vec2 subgoal = Vec2::Zero();
  bool is_goal = false;
};

/// One waypoint generator call (WaypointReport), recorded at every call.
struct GeneratorCall {
  double time = 0.0;             ///< simulated time of the query [s]
  Vec2 subgoal = Vec2::Zero();   ///< the subgoal it returned
  bool subgoal_is_goal = false;
  bool ok = true;                ///< false: planning failed and a fallback was used
  bool subgoal_changed = false;
  bool global_replanned = false;
  bool mid_replanned = false;
  int wall_clock_caps = 0;
  std::string reason;            ///< WaypointReport::reason
  // Wall-clock [s]; not deterministic, so not written by TraceToJson.
  double planning_time_s = 0.0, global_time_s = 0.0, frontend_time_s = 0.0;
  double backend_time_s = 0.0;
};

/// One local planner call: its simulated time and wall-clock duration (not deterministic, so
/// not written by TraceToJson).
struct LocalCall {
  double time = 0.0;
  double wall_time_s = 0.0;
  /// What the local planner says of this decision (LocalPlanner::Explain), e.g. CADRL's
  /// chosen action, its value and the walls' vetoes; empty when it says nothing.
  std::string note;
};

struct EpisodeTrace {
  // Static description of the episode.
  std::string scenario;  ///< scenario name
  Vec2 start = Vec2::Zero(), goal = Vec2::Zero();
  double robot_radius = 0.3;
  double goal_tolerance = 0.5;
  double sensing_range = 3.5;            ///< [m]
  std::vector<double> obstacle_radius;  ///< one per dynamic obstacle, then one per agent
  std::vector<int> obstacle_is_agent;   ///< 1 for trainer-driven agents, 0 for scenario ones
  std::vector<Vec2> watcher_pos;        ///< scenario watchers
  std::vector<double> watcher_range;

  // Per frame.
  std::vector<double> time;    ///< [s]
  std::vector<Vec2> robot_xy;  ///< robot centre
  std::vector<double> robot_yaw;
  std::vector<double> robot_speed;  ///< |velocity| [m/s]
  std::vector<Vec2> robot_velocity;  ///< world frame [m/s]
  std::vector<double> robot_omega;   ///< [rad/s]
  std::vector<Vec2> subgoal;        ///< current subgoal (the goal when there is none yet)
  std::vector<Vec2> obstacle_xy;    ///< num_obstacles() per frame

  // Events.
  std::vector<SubgoalChange> subgoals;
  std::vector<PlanSnapshot> plans;
  std::vector<CollisionEvent> collisions;
  std::vector<Vec2> global_path;  ///< the generator's global path at the start, may be empty
  std::vector<GeneratorCall> generator_calls;  ///< every generator call, in order
  std::vector<LocalCall> local_calls;          ///< every local planner call, in order

  int num_frames() const { return static_cast<int>(time.size()); }
  int num_obstacles() const { return static_cast<int>(obstacle_radius.size()); }
  const Vec2& ObstacleAt(int frame, int obstacle) const {
    return obstacle_xy[static_cast<std::size_t>(frame) * obstacle_radius.size() +
                       static_cast<std::size_t>(obstacle)];
  }
  bool empty() const { return time.empty(); }
};

/// JSON text of a trace (format in docs/simulator.md, "format": "stwp-trace-1"), without the
/// wall-clock timings of the calls: a pure function of the episode.
std::string TraceToJson(const EpisodeTrace& trace);
/// Parses TraceToJson's output; throws InputError naming `source`, the field and the value.
EpisodeTrace TraceFromJson(const std::string& json_text, const std::string& source = "<input>");
void SaveTrace(const EpisodeTrace& trace, const std::string& path);
EpisodeTrace LoadTrace(const std::string& path);

}  // namespace stwp
