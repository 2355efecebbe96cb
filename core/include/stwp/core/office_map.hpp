#pragma once
// stwp's built-in office map (rooms, corridors, doors, furniture) and scenario generators,
// so the main experiment never needs external data.
#include <cstdint>

#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/scenario.hpp"

namespace stwp {

/// The office map, generated deterministically by code (0.05 m cells). The committed copy
/// core/data/office/office.yaml + office.pgm is this grid written by SaveRosMap.
OccupancyGrid MakeOfficeMap();
/// The default long route across the office (start, goal in free space, far apart).
Vec2 OfficeStart();
Vec2 OfficeGoal();

struct CrowdOptions {
  int num_obstacles = 20;
  double speed = 0.5;          ///< [m/s]
  double radius = 0.3;
  double min_travel = 2.0;     ///< yoyo leg length range [m]
  double max_travel = 6.0;
  double clear_of_start = 2.0; ///< no obstacle starts within this of the robot start/goal
  std::uint64_t seed = 1;
};

/// A scenario on `map` (start/goal as given) with N yoyo obstacles placed across the route
/// (legs crossing the straight start-goal corridor), each leg collision-free on `map`.
/// Deterministic in options.seed.
Scenario MakeCrowdScenario(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                           const CrowdOptions& options);

}  // namespace stwp
