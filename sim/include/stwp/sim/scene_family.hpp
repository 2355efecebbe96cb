#pragma once
// A seeded family of generated scenes (maps + arena-rosnav scenarios) of several kinds:
// office floors, open fields with clutter, warehouses with aisles, mazes and campuses. Each
// scene is a pure function of (kind, seed, options). The family is a broad test of
// generality, not a place to tune: docs/scenes.md states its rules.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/occupancy_grid.hpp"
#include "stwp/sim/office_map.hpp"
#include "stwp/sim/scenario.hpp"

namespace stwp {

enum class SceneKind {
  kOffice,     ///< rooms on both sides of corridors, doors between rooms and corridors
  kField,      ///< open field with boxes and round clutter
  kWarehouse,  ///< rows of racks with aisles between them, a loading zone at the front
  kMaze,       ///< a braided grid maze (corridors of one width, some loops)
  kCampus,     ///< open ground with trees and single-room buildings with one or two doors
};
constexpr int kNumSceneKinds = 5;
/// The names of SceneKind's values: ToString and FromName read only this table.
inline constexpr EnumName<SceneKind> kSceneKindNames[] = {
    {SceneKind::kOffice, "office"},
    {SceneKind::kField, "field"},
    {SceneKind::kWarehouse, "warehouse"},
    {SceneKind::kMaze, "maze"},
    {SceneKind::kCampus, "campus"},
};
inline const char* ToString(SceneKind value) { return NameOf(kSceneKindNames, value); }
/// "office" | "field" | "warehouse" | "maze" | "campus"; nullopt otherwise.
std::optional<SceneKind> SceneKindFromString(const std::string& s);
/// Every kind, in enum order.
std::vector<SceneKind> AllSceneKinds();

/// What a dynamic obstacle of a scene does; its name in the scenario starts with
/// ToString(role) (the arena format has no field for it).
enum class ObstacleRole {
  kCross,   ///< yoyo across the route (placed by MakeCrowd); a watcher on the route or none
  kAlong,   ///< yoyo along the route (head-on and overtaking encounters)
  kLoop,    ///< a rectangular loop beside or over the route
  kDoor,    ///< parked in a door / passage on the route; its watcher on the route before it
  kParked,  ///< parked in a door / passage; its watcher far from the route: never triggered
};
constexpr int kNumObstacleRoles = 5;
/// The names of ObstacleRole's values: ToString and FromName read only this table.
inline constexpr EnumName<ObstacleRole> kObstacleRoleNames[] = {
    {ObstacleRole::kCross, "cross"},
    {ObstacleRole::kAlong, "along"},
    {ObstacleRole::kLoop, "loop"},
    {ObstacleRole::kDoor, "door"},
    {ObstacleRole::kParked, "parked"},
};
inline const char* ToString(ObstacleRole value) { return NameOf(kObstacleRoleNames, value); }

/// A straight corridor piece: free space of about `width` across the axis a-b, bounded on
/// both sides by walls or racks (door gaps in offices excepted).
struct SceneCorridor {
  std::string name;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();  ///< axis end points
  double width = 2.0;                       ///< [m] clear width
};

struct SceneFamilyOptions {
  double resolution = 0.05;  ///< [m] cell size, in [0.02, 0.2]
  /// Map extent range [m]; every kind draws its width and height from these (a kind may
  /// round them to its own pitch, staying inside the range). 10 <= min <= max <= 200.
  double min_width = 20.0, max_width = 80.0;
  double min_height = 20.0, max_height = 40.0;
  /// Route length range [m], measured along FindGridPath on the map inflated by
  /// robot_radius. 0 < min <= max.
  double min_route = 20.0, max_route = 80.0;
  double robot_radius = 0.3;  ///< [m] > 0
  int min_obstacles = 5;      ///< dynamic obstacles per scene, 0 <= min <= max
  int max_obstacles = 30;
  double obstacle_radius = 0.3;             ///< [m] > 0
  double min_speed = 0.2, max_speed = 1.0;  ///< [m/s] each obstacle's speed, 0 < min <= max
  double min_door = 0.9, max_door = 1.5;    ///< [m] door widths, 2 x obstacle_radius < min <= max
  double min_corridor = 1.6, max_corridor = 3.0;  ///< [m] corridor / aisle widths, 0 < min <= max
  /// [m] watcher ranges (cross obstacles, door obstacles), 0 < min <= max.
  double min_trigger_range = 2.0, max_trigger_range = 4.0;
  /// [m] obstacle paths and parking spots keep this (+ obstacle radius) from start and goal.
  double clear_of_start = 1.5;
  /// [m] start and goal keep this clearance from walls (robot surface to wall), >= 0.
  double start_clearance = 0.3;
  /// Deliberately bad scenes for tests: never-triggered obstacles may park in a door on the
  /// route without an alternative way round, so the scene may be unsolvable. Never set by
  /// the stwp-scenes binary.
  bool allow_blocking = false;
  int max_layout_attempts = 30;  ///< layouts tried per scene before giving up, >= 1

  /// Returns false and names the first bad field and its bound in *error.
  bool IsValid(std::string* error) const;
};

/// Planned and placed obstacles per role, and one message per obstacle that could not be
/// placed (nothing is dropped silently).
struct SceneSummary {
  int requested = 0;  ///< obstacles drawn for the scene, in [min_obstacles, max_obstacles]
  /// Per role (index = ObstacleRole). An obstacle of another role that does not fit is
  /// replaced by a cross obstacle beyond the planned ones, so placed_total() reaches
  /// `requested` unless a cross obstacle fails too.
  std::array<int, kNumObstacleRoles> planned{};
  std::array<int, kNumObstacleRoles> placed{};
  std::vector<std::string> failures;
  int doors = 0;      ///< doors of the layout
  int corridors = 0;  ///< corridor pieces of the layout
  int clutter = 0;    ///< furniture, racks' pallets, trees and boxes placed
  int planned_total() const;
  int placed_total() const;
  /// One line, e.g. "12/12 obstacles (cross 5/5, along 3/3, ...); 9 doors; 2 corridors".
  std::string Brief() const;
};

enum class SceneStatus { kOk, kNoLayout };
/// The names of SceneStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<SceneStatus> kSceneStatusNames[] = {
    {SceneStatus::kOk, "ok"},
    {SceneStatus::kNoLayout, "no_layout"},
};
inline const char* ToString(SceneStatus value) { return NameOf(kSceneStatusNames, value); }

struct GeneratedScene {
  SceneStatus status = SceneStatus::kNoLayout;
  std::string message;  ///< why not kOk
  SceneKind kind = SceneKind::kOffice;
  std::uint64_t seed = 0;
  OccupancyGrid grid;  ///< the static map (every static obstacle is in it)
  /// Start, goal, dynamic obstacles and watchers; `map` is "map.yaml" (as WriteScene writes
  /// it), no static obstacles (they are in the grid).
  Scenario scenario;
  std::vector<ObstacleRole> roles;  ///< per scenario.dynamic_obstacles entry
  std::vector<OfficeDoor> doors;    ///< real doors (offices, campus buildings)
  /// Parking spots that are not doors: maze passages and warehouse aisle mouths.
  std::vector<OfficeDoor> passages;
  std::vector<SceneCorridor> corridors;
  std::vector<Vec2> route;  ///< FindGridPath on the inflated map, start to goal
  double route_length = 0.0;
  /// The route with every never-triggered (kParked) obstacle as a static disc: the way the
  /// robot has to take (the obstacles of the other roles are laid along it). The route
  /// itself when no parked obstacle is on it, else a route on a 0.1 m copy of the inflated
  /// grid (a little longer than the exact one); its length is at most max_route. Empty only
  /// with allow_blocking, when the parked obstacles close every way.
  std::vector<Vec2> blocked_route;
  double blocked_route_length = 0.0;
  SceneSummary summary;
  int layout_attempts = 0;  ///< layouts tried
  double time_s = 0.0;  ///< generation wall time (not part of the scene)
  bool ok() const { return status == SceneStatus::kOk; }
};

/// Generates one scene. Deterministic in (kind, seed, options), bit for bit. Tries up to
/// max_layout_attempts layouts until one has a start and goal with a route in
/// [min_route, max_route]; status kNoLayout (with a message) otherwise. Throws InputError for
/// invalid options.
GeneratedScene GenerateScene(SceneKind kind, std::uint64_t seed,
                             const SceneFamilyOptions& options = SceneFamilyOptions());

/// Scene i of a family: kind kinds[i % kinds.size()], seed DeriveSeed(family_seed, i,
/// "scene"), name "<kind>_<iii>".
std::uint64_t SceneSeed(std::uint64_t family_seed, int index);
std::string SceneName(SceneKind kind, int index);

/// The obstacles of `scene` whose role is kParked as static circles (radius = obstacle
/// radius, at their start), e.g. for ApplyStaticObstacles.
std::vector<StaticCircle> NeverTriggeredDiscs(const GeneratedScene& scene);

/// The scenario as a classic arena-rosnav file (top-level "scenarios" with one entry; keys
/// in a fixed order; absolute waypoints; no stwp-only keys), which LoadScenario reads back
/// to the same scenario (doubles exact). Throws InputError for a scenario that fails
/// ValidateScenarioStructure.
std::string ArenaScenarioJson(const Scenario& scenario);
/// A picture of the scene: map, route (and detour), doors, obstacle paths and start discs
/// by role, watchers, start and goal; a legend in the top-left corner unless `legend` is
/// false.
std::string SceneSvg(const GeneratedScene& scene, const std::string& title, double width_px = 900.0,
                     bool legend = true);
/// The SVG colour of a role in SceneSvg.
const char* SceneRoleColor(ObstacleRole role);

/// Writes `dir`/map.yaml + map.pgm (SaveRosMap), scenario.json (ArenaScenarioJson, scene_name
/// = scene.scenario.name) and scene.svg (SceneSvg, unless svg is false), creating `dir`.
/// Throws InputError on a scene that is not ok or an I/O error.
void WriteScene(const GeneratedScene& scene, const std::string& dir, bool svg = true);

/// One line of a family's index.json.
struct SceneIndexEntry {
  std::string name;  ///< directory below the family directory
  SceneKind kind = SceneKind::kOffice;
  std::uint64_t seed = 0;
  double width = 0.0, height = 0.0, resolution = 0.0;  ///< [m], [m], [m per cell]
  double route_length = 0.0, blocked_route_length = 0.0;
  int obstacles = 0;
  double min_speed = 0.0, max_speed = 0.0;
  std::array<int, kNumObstacleRoles> roles{};
  std::vector<std::string> failures;
};
SceneIndexEntry MakeIndexEntry(const GeneratedScene& scene, const std::string& name);
/// index.json of a family: {"format": "stwp-scenes-1", "family_seed", "scenes": [...]}.
std::string SceneIndexJson(const std::vector<SceneIndexEntry>& entries, std::uint64_t family_seed);

}  // namespace stwp
