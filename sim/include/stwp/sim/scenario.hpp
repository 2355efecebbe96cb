#pragma once
// Scenario model and loader (docs/core-model.md#scenario-model, docs/scenario-format.md): robot
// start/goal, static obstacles, dynamic obstacles moving along waypoints (yoyo / loop / once),
// watchers whose trigger latches the first time the robot comes within range.
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

enum class MotionMode { kYoyo, kLoop, kOnce };
/// The names of MotionMode's values: ToString and FromName read only this table.
inline constexpr EnumName<MotionMode> kMotionModeNames[] = {
    {MotionMode::kYoyo, "yoyo"},
    {MotionMode::kLoop, "loop"},
    {MotionMode::kOnce, "once"},
};
inline const char* ToString(MotionMode value) { return NameOf(kMotionModeNames, value); }
/// "yoyo" | "loop" | "once"; nullopt otherwise.
std::optional<MotionMode> MotionModeFromString(const std::string& s);

struct DynamicObstacle {
  std::string name;        ///< unique, non-empty (the JSON object key)
  double radius = 0.3;     ///< > 0 [m]
  double speed = 0.3;      ///< > 0 [m/s]
  std::vector<Vec2> path;  ///< absolute, >= 2 points; path[0] is the start position
  MotionMode mode = MotionMode::kYoyo;
  std::vector<std::string> triggers;  ///< watcher names; empty = moves from t = 0

  /// Position / velocity `s` seconds after the obstacle started moving, at constant `speed`
  /// along the polyline. s <= 0: at path[0]; velocity is zero for s < 0 and the first leg's
  /// for s = 0 (right-continuous, so is every turn). yoyo: path forward then backward,
  /// repeating; loop: forward, then straight back to path[0], repeating; once: stops at the
  /// last point (velocity zero from then on). A zero-length path stays at path[0].
  /// Throws std::invalid_argument for a NaN s or a path with no points.
  Vec2 PositionAt(double s) const;
  Vec2 VelocityAt(double s) const;
  /// Length of one traversal: the polyline for once, there and back for yoyo, the closed
  /// polygon for loop.
  double CycleLength() const;
};

struct Watcher {
  std::string name;  ///< unique, non-empty
  Vec2 pos = Vec2::Zero();
  double range = 1.0;  ///< > 0
};

struct StaticCircle {
  std::string name;  ///< unique among static obstacles, non-empty
  Vec2 center = Vec2::Zero();
  double radius = 0.5;  ///< > 0 [m]
};
struct StaticPolygon {
  std::string name;            ///< unique among static obstacles, non-empty
  std::vector<Vec2> vertices;  ///< >= 3, finite, non-zero area; either orientation
};

struct Scenario {
  std::string name;
  std::string source;  ///< file it was read from (for messages)
  std::string map;     ///< map YAML path (relative to the scenario file), or
                       ///< "builtin:office"; may be empty (caller supplies)
  Vec2 start = Vec2::Zero();
  double start_yaw = 0.0;
  Vec2 goal = Vec2::Zero();
  int repeats = 1;
  std::uint64_t seed = 0;
  RobotParams robot;
  double time_limit = 180.0;    ///< [s]
  double goal_tolerance = 0.5;  ///< [m]
  std::vector<DynamicObstacle> dynamic_obstacles;
  std::vector<Watcher> watchers;
  std::vector<StaticCircle> static_circles;
  std::vector<StaticPolygon> static_polygons;
};

/// One warning of the lenient loader: something in the file was ignored or approximated.
struct ScenarioWarning {
  std::string file;
  std::string field;    ///< JSON path of the first occurrence, e.g. scenarios[0].robot.color
  std::string value;    ///< the offending value as JSON (may be empty)
  std::string key;      ///< what it is deduplicated on within one file (path without names)
  std::string message;  ///< what was ignored or approximated, and why
  /// "<file>: field '<field>' = <value>: <message>" (" = <value>" only when there is one)
  std::string ToString() const;
};

/// How scenario files are read (docs/scenario-format.md). The stwp format is always strict.
struct ScenarioLoadOptions {
  /// Every warning becomes an InputError (unknown keys, unsupported body types, anything the
  /// arena readers would approximate or skip).
  bool strict = false;
  /// Newer arena formats give pedestrians no size and often no speed: the disc radius [m] and
  /// the speed [m/s] used for them (each use is reported once per file).
  double agent_radius = 0.3;
  double agent_speed = 0.3;
  /// Receives each warning once per (key, file). Unset: LoadScenario / LoadScenarios /
  /// ParseScenarios print "warning: " + ToString() to stderr; LoadScenarioFile and
  /// ParseScenarioFile return them in ScenarioFile::warnings (and call this too when set).
  std::function<void(const ScenarioWarning&)> on_warning = nullptr;

  bool IsValid(std::string* error) const;
};

enum class ScenarioFormat {
  kStwp,          ///< "format": "stwp-scenario-1"
  kArenaClassic,  ///< arena-rosnav 1: top-level "scenarios" array
  kArenaTasks,    ///< Arena-Rosnav task generator: "obstacles" {"dynamic", "static", ...}, "robots"
  kArenaTools,    ///< arena-tools editor: "pedsim_agents", "robot_position", "robot_goal"
};
/// The names of ScenarioFormat's values: ToString and FromName read only this table.
inline constexpr EnumName<ScenarioFormat> kScenarioFormatNames[] = {
    {ScenarioFormat::kStwp, "stwp-scenario-1"},
    {ScenarioFormat::kArenaClassic, "arena-rosnav classic"},
    {ScenarioFormat::kArenaTasks, "arena-rosnav tasks"},
    {ScenarioFormat::kArenaTools, "arena-tools"},
};
inline const char* ToString(ScenarioFormat value) { return NameOf(kScenarioFormatNames, value); }

/// Everything one file gave: its scenarios, the format detected, and the warnings.
struct ScenarioFile {
  ScenarioFormat format = ScenarioFormat::kStwp;
  std::vector<Scenario> scenarios;
  std::vector<ScenarioWarning> warnings;  ///< one per (key, file), in file order
};

/// Reads any of the formats, detected by content: stwp's own (top-level "format":
/// "stwp-scenario-1"), arena-rosnav classic (top-level "scenarios"; the first, or `index`,
/// scenario), the newer Arena-Rosnav task format ("obstacles" / "robots") or arena-tools'
/// ("pedsim_agents"). Throws InputError naming file, field (a JSON path such as
/// scenarios[0].dynamic_obstacles.dynamic_obs_3.obstacle_radius) and value for every missing,
/// duplicated, mistyped, non-finite or out-of-range field. Unknown keys of the arena formats
/// are warnings (errors with options.strict); of the stwp format, errors.
/// docs/scenario-format.md describes the formats.
Scenario LoadScenario(const std::string& path, int index = 0,
                      const ScenarioLoadOptions& options = {});
/// All scenarios of a file (the single one of an stwp or newer-format file).
std::vector<Scenario> LoadScenarios(const std::string& path,
                                    const ScenarioLoadOptions& options = {});
/// LoadScenarios, returning the warnings as data instead of printing them.
ScenarioFile LoadScenarioFile(const std::string& path, const ScenarioLoadOptions& options = {});
/// Parses from a JSON string; `source` is used in messages and as Scenario::source.
std::vector<Scenario> ParseScenarios(const std::string& json_text, const std::string& source,
                                     const ScenarioLoadOptions& options = {});
/// ParseScenarios, returning the warnings as data instead of printing them.
ScenarioFile ParseScenarioFile(const std::string& json_text, const std::string& source,
                               const ScenarioLoadOptions& options = {});
/// stwp's own format as a JSON string (what SaveScenario writes); ParseScenarios of it gives
/// back an equal scenario (every double exact). Throws InputError for a scenario that fails
/// the structural checks of ValidateScenario (including empty or duplicate names).
std::string SerializeScenario(const Scenario& scenario);
/// Writes stwp's own format. Throws InputError (file = path) on a bad scenario or I/O error.
void SaveScenario(const Scenario& scenario, const std::string& path);
/// Scenario::map resolved against the directory of Scenario::source: "" stays "",
/// "builtin:..." and absolute paths are returned unchanged.
std::string ResolveMapPath(const Scenario& scenario);

/// Structural checks only (no map): finite numbers, radii / speeds / ranges / time limit /
/// goal tolerance > 0, repeats >= 1, valid RobotParams, paths of >= 2 points, polygons of
/// >= 3 vertices with non-zero area, non-empty unique names, every trigger names a watcher.
/// Throws InputError (file = scenario.source) with stwp-format field paths.
void ValidateScenarioStructure(const Scenario& scenario);
/// ValidateScenarioStructure, then: throws InputError (field robot.start_pos /
/// robot.goal_pos) when start or goal lies outside `map`, in a blocked (occupied or unknown)
/// cell of it, or inside one of the scenario's static obstacles.
void ValidateScenario(const Scenario& scenario, const OccupancyGrid& map);
/// Rasterises the scenario's static circles and polygons into `grid` (occupied cells, via
/// OccupancyGrid::FillCircle / FillPolygon).
void ApplyStaticObstacles(const Scenario& scenario, OccupancyGrid* grid);

/// Obstacle motion with latched watcher triggers, as functions of time. A watcher latches
/// the first time Update() sees the robot within its range (distance <= range) and stays
/// latched. An obstacle with triggers waits at path[0] until the first of its watchers
/// latches; one without triggers moves from t = 0. Update() must be called with
/// non-decreasing t; Position/Velocity are pure functions of t given the latches so far (an
/// obstacle whose watchers have not fired is predicted to keep waiting).
class ScenarioClock {
 public:
  /// Runs ValidateScenarioStructure (InputError on a malformed scenario).
  explicit ScenarioClock(const Scenario& scenario);
  /// Latches every watcher whose range contains `robot` at time t. Throws
  /// std::invalid_argument for a non-finite t / robot or t earlier than the previous call.
  void Update(double t, const Vec2& robot);
  /// Throws std::out_of_range for an unknown watcher name.
  bool IsTriggered(const std::string& watcher) const;
  /// Latch time of a watcher (+inf while not triggered); std::out_of_range if unknown.
  double LatchTime(const std::string& watcher) const;
  /// Time obstacle i starts moving: 0 without triggers; the earliest latch time of any of its
  /// watchers; +inf while none has fired.
  double ActivationTime(int i) const;
  Vec2 Position(int i, double t) const;
  Vec2 Velocity(int i, double t) const;
  int num_obstacles() const { return static_cast<int>(obstacles_.size()); }
  const DynamicObstacle& obstacle(int i) const { return obstacles_[i]; }
  int num_watchers() const { return static_cast<int>(watchers_.size()); }
  const Watcher& watcher(int j) const { return watchers_[j]; }

 private:
  std::vector<DynamicObstacle> obstacles_;
  std::vector<Watcher> watchers_;
  std::vector<double> latch_time_;               ///< per watcher, +inf until triggered
  std::vector<std::vector<int>> trigger_index_;  ///< per obstacle, watcher indices
  double last_update_ = -std::numeric_limits<double>::infinity();
};

}  // namespace stwp
