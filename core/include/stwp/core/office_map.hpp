#pragma once
// stwp's built-in office map (rooms, corridors, doors, furniture) and scenario generators,
// so the main experiment never needs external data.
#include <cstdint>
#include <string>
#include <vector>

#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/scenario.hpp"

namespace stwp {

/// The office map, generated deterministically by code: 30 m x 20 m at 0.05 m cells
/// (600 x 400), origin (0, 0). A 3 m corridor runs the full length between four rooms below
/// and five above; every room opens onto it through a 1.4 m door, two pairs of rooms are
/// joined by 1.0 m doors; tables, desks, shelves, a sofa, a printer and plants furnish it.
/// The committed copy core/data/office/office.yaml + office.pgm is this grid written by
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
  int max_attempts = 400;       ///< leg samples per obstacle before giving up, >= 1
  std::uint64_t seed = 1;
  /// Points no leg may come near (e.g. door centres, OfficeDoors()): a leg keeps
  /// keep_out_radius + radius from each. Empty = none.
  std::vector<Vec2> keep_out;
  double keep_out_radius = 1.0;  ///< [m], >= 0

  /// Returns false and names the first bad field and its bound in *error.
  bool IsValid(std::string* error) const;
};

/// A scenario on `map` (start/goal as given) with N yoyo obstacles placed across the route:
/// the 8-connected shortest path from start to goal on `map` inflated by robot_radius. The
/// obstacles' anchors are spread evenly (with jitter) along the part of the route farther
/// than clear_of_start from start and goal; each leg crosses the route at its anchor at a
/// random angle within 60 degrees of the route normal, has a random length in
/// [min_travel, max_travel] (shortened down to min_travel if needed) and keeps the obstacle
/// disc collision-free on `map`. Each obstacle starts at a random end of its leg. The
/// scenario's `map` field is left empty for the caller. Deterministic in options.seed.
/// Throws InputError for invalid options, a start/goal outside the map or blocked on the
/// inflated map, an unreachable goal, or when an obstacle cannot be placed.
Scenario MakeCrowdScenario(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                           const CrowdOptions& options);

}  // namespace stwp
