#pragma once
// stwp's built-in office map (rooms, corridors, doors, furniture) and scenario generators,
// so the main experiment never needs external data.
#include <cstdint>
#include <string>
#include <vector>

#include "stwp/core/occupancy_grid.hpp"
#include "stwp/sim/scenario.hpp"

namespace stwp {

/// The office map, generated deterministically by code: 30 m x 20 m at 0.05 m cells
/// (600 x 400), origin (0, 0). A 3 m corridor runs the full length between four rooms below
/// and five above; every room opens onto it through a 1.4 m door, two pairs of rooms are
/// joined by side doors (B1-B2 1.0 m, T4-T5 1.4 m); tables, desks, shelves, a sofa, a
/// printer and plants furnish it. No gap on the default route is narrower than 1.4 m.
/// The committed copy sim/data/office/office.yaml + office.pgm is this grid written by
/// SaveRosMap.
OccupancyGrid MakeOfficeMap();
/// The default long route across the office: from the bottom-left room, through its door,
/// along the corridor and into the top-right room (start, goal in free space, far apart).
Vec2 OfficeStart();
Vec2 OfficeGoal();

/// A door gap of the office map.
struct OfficeDoor {
  std::string name;
  Vec2 center = Vec2::Zero();   ///< middle of the gap, on the wall's centre line
  Vec2 across = Vec2::UnitY();  ///< unit vector through the door (wall normal)
  double width = 1.0;           ///< [m] clear width of the gap
};
/// Every door of MakeOfficeMap().
std::vector<OfficeDoor> OfficeDoors();

struct CrowdOptions {
  int num_obstacles = 20;   ///< >= 0
  double speed = 0.5;       ///< [m/s] > 0
  double radius = 0.3;      ///< [m] obstacle disc, > 0
  double min_travel = 2.0;  ///< yoyo leg length range [m], 0 < min <= max
  double max_travel = 6.0;
  double clear_of_start = 2.0;  ///< [m] no leg comes within this of the robot start/goal, >= 0
  double robot_radius = 0.3;    ///< [m] inflation for the route search, >= 0
  int max_attempts = 400;       ///< leg samples per obstacle and route interval, >= 1
  std::uint64_t seed = 1;
  /// Points no leg may come near: a leg keeps keep_out_radius + radius from each. The
  /// experiment passes the centres of the doors the route goes through
  /// (DoorsOnRoute(OfficeDoors(), CrowdRoute(...))). Empty = none.
  std::vector<Vec2> keep_out;
  double keep_out_radius = 1.0;  ///< [m], >= 0
  /// Watchers (paper §IV: "the obstacles are triggered only when the robot is nearby"): each
  /// obstacle gets its own watcher at the point where its leg crosses the route and waits at
  /// its start until the robot first comes within trigger_range of that point. 0 = no
  /// watchers, every obstacle moves from t = 0. The default is the median watcher range of
  /// the arena-rosnav map1 scenarios (ranges 2-5 m). >= 0.
  double trigger_range = 3.0;
  /// An obstacle that cannot be placed in its own route interval may go to another one
  /// (nearest first), but no interval holds more than this many obstacles. >= 1.
  int max_per_interval = 2;
  /// [m] The route the legs cross is the shortest path on the map inflated by
  /// robot_radius + route_clearance (robot_radius alone when that closes the way): like a
  /// robot's, it keeps off the walls where there is room, so an obstacle disc fits wherever
  /// the route is (a route hugging a wall at robot_radius leaves no room for a leg to cross
  /// it). The default keeps the office's 1.4 m doors open (1.4 > 2 x 0.55). >= 0.
  double route_clearance = 0.25;

  /// Returns false and names the first bad field and its bound in *error.
  bool IsValid(std::string* error) const;
};

/// What MakeCrowd did: the scenario and how many of the requested obstacles it placed.
struct CrowdScenario {
  Scenario scenario;
  int requested = 0;  ///< options.num_obstacles
  int placed = 0;     ///< scenario.dynamic_obstacles.size()
  /// Placed obstacles whose anchor is not in their own route interval (moved to a neighbour).
  int moved = 0;
  std::vector<Vec2> route;    ///< the route the legs cross (CrowdRoute)
  double route_length = 0.0;  ///< [m] its length
  /// [m] the inflation it was searched with: robot_radius + route_clearance, or robot_radius
  /// when the wider inflation closed the way.
  double route_inflation = 0.0;
  /// Arc-length span of the route the obstacles are spread over (clear of start and goal),
  /// split into `requested` equal intervals.
  double span_begin = 0.0, span_end = 0.0;
  /// Per placed obstacle (same order as scenario.dynamic_obstacles): arc length of its anchor
  /// (where its leg crosses the route) and the route interval that anchor lies in.
  std::vector<double> anchor_arc;
  std::vector<int> interval;
  /// One message per obstacle that could not be placed (empty when placed == requested).
  std::vector<std::string> failures;
};

/// The route MakeCrowd places obstacles across (see CrowdOptions::route_clearance): the
/// 8-connected shortest path as world points; empty when the goal is unreachable. Throws
/// InputError for invalid options.
std::vector<Vec2> CrowdRoute(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                             const CrowdOptions& options);
/// The doors whose gap (the segment of length width across center) the route polyline
/// crosses, in the order of `doors`.
std::vector<OfficeDoor> DoorsOnRoute(const std::vector<OfficeDoor>& doors,
                                     const std::vector<Vec2>& route);

/// A scenario on `map` (start/goal as given) with N yoyo obstacles placed across the route
/// (CrowdRoute). The
/// part of the route farther than clear_of_start + radius from start and goal is split into
/// N intervals of equal arc length; obstacle k is anchored at a random point of interval k
/// (or, when max_attempts legs fail there, of the nearest interval that holds fewer than
/// max_per_interval obstacles). Its leg crosses the route at the anchor at a random angle
/// within 60 degrees of the route normal, has a random length in [min_travel, max_travel]
/// (shortened down to min_travel if needed), keeps the obstacle disc collision-free on `map`,
/// keeps clear of start, goal and the keep-out points. Each obstacle starts at
/// a random end of its leg and, with trigger_range > 0, waits for its watcher (at the
/// anchor). The scenario's `map` field is left empty for the caller. Deterministic in
/// options.seed. An obstacle that fits nowhere is not placed and is reported in
/// CrowdScenario::failures. Throws InputError for invalid options, a start/goal outside
/// the map or blocked on the inflated map, or an unreachable goal.
CrowdScenario MakeCrowd(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                        const CrowdOptions& options);
/// MakeCrowd(...).scenario; throws InputError (field num_obstacles) when fewer than
/// options.num_obstacles obstacles could be placed.
Scenario MakeCrowdScenario(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                           const CrowdOptions& options);

}  // namespace stwp
