#pragma once
// Scenario model and loader (SPEC §1): robot start/goal, static obstacles, dynamic obstacles
// moving along waypoints (yoyo / loop / once), watchers whose trigger latches the first time
// the robot comes within range.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

enum class MotionMode { kYoyo, kLoop, kOnce };
const char* ToString(MotionMode m);
/// "yoyo" | "loop" | "once"; nullopt otherwise.
std::optional<MotionMode> MotionModeFromString(const std::string& s);

struct DynamicObstacle {
  std::string name;
  double radius = 0.3;              ///< > 0
  double speed = 0.3;               ///< > 0 [m/s]
  std::vector<Vec2> path;           ///< absolute; path[0] is the start position
  MotionMode mode = MotionMode::kYoyo;
  std::vector<std::string> triggers;  ///< watcher names; empty = moves from t = 0

  /// Position / velocity `s` seconds after the obstacle started moving (s <= 0: at start).
  /// yoyo: path forward then backward, repeating; loop: back to path[0] and again;
  /// once: stops at the last point.
  Vec2 PositionAt(double s) const;
  Vec2 VelocityAt(double s) const;
};

struct Watcher {
  std::string name;
  Vec2 pos = Vec2::Zero();
  double range = 1.0;  ///< > 0
};

struct StaticCircle {
  std::string name;
  Vec2 center = Vec2::Zero();
  double radius = 0.5;
};
struct StaticPolygon {
  std::string name;
  std::vector<Vec2> vertices;
};

struct Scenario {
  std::string name;
  std::string source;                 ///< file it was read from (for messages)
  std::string map;                    ///< map YAML path (relative to the scenario file), or
                                      ///< "builtin:office"; may be empty (caller supplies)
  Vec2 start = Vec2::Zero();
  double start_yaw = 0.0;
  Vec2 goal = Vec2::Zero();
  int repeats = 1;
  std::uint64_t seed = 0;
  RobotParams robot;
  double time_limit = 180.0;          ///< [s]
  double goal_tolerance = 0.5;        ///< [m]
  std::vector<DynamicObstacle> dynamic_obstacles;
  std::vector<Watcher> watchers;
  std::vector<StaticCircle> static_circles;
  std::vector<StaticPolygon> static_polygons;
};

/// Reads either format, detected by content: arena-rosnav (top-level "scenarios" array; the
/// first, or `index`, scenario) or stwp's own (top-level "format": "stwp-scenario-1").
/// Throws InputError naming file, field and value for every malformed or out-of-range field.
Scenario LoadScenario(const std::string& path, int index = 0);
/// All scenarios of an arena-rosnav file (or the single one of an stwp file).
std::vector<Scenario> LoadScenarios(const std::string& path);
/// Parses from a JSON string; `source` is used in messages.
std::vector<Scenario> ParseScenarios(const std::string& json_text, const std::string& source);
/// Writes stwp's own format.
void SaveScenario(const Scenario& scenario, const std::string& path);

/// Throws InputError when start or goal lies outside the map or in a blocked cell of `map`,
/// or an obstacle/watcher is malformed.
void ValidateScenario(const Scenario& scenario, const OccupancyGrid& map);
/// Rasterises the scenario's static circles and polygons into `grid`.
void ApplyStaticObstacles(const Scenario& scenario, OccupancyGrid* grid);

/// Obstacle motion with latched watcher triggers, as functions of time. Update() must be
/// called with non-decreasing t; queries for any t >= 0 afterwards are pure.
class ScenarioClock {
 public:
  explicit ScenarioClock(const Scenario& scenario);
  /// Latches every watcher whose range contains `robot` at time t.
  void Update(double t, const Vec2& robot);
  bool IsTriggered(const std::string& watcher) const;
  /// Time obstacle i starts moving: 0 without triggers; the earliest latch time of any of its
  /// watchers; +inf while none has fired.
  double ActivationTime(int i) const;
  Vec2 Position(int i, double t) const;
  Vec2 Velocity(int i, double t) const;
  int num_obstacles() const { return static_cast<int>(obstacles_.size()); }
  const DynamicObstacle& obstacle(int i) const { return obstacles_[i]; }

 private:
  std::vector<DynamicObstacle> obstacles_;
  std::vector<Watcher> watchers_;
  std::vector<double> latch_time_;  ///< per watcher, +inf until triggered
};

}  // namespace stwp
