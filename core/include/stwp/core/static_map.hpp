#pragma once
// The known static world every planner shares: the raw grid, the grid inflated by the robot
// radius, and the ESDFs of both.
#include <memory>

#include "stwp/core/esdf.hpp"
#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

struct StaticMap {
  OccupancyGrid raw;       ///< map + scenario static obstacles
  OccupancyGrid inflated;  ///< raw dilated by the robot radius (disc)
  Esdf esdf;               ///< ESDF of raw: clearance of the robot centre = esdf - radius
  Esdf esdf_inflated;      ///< ESDF of inflated: >= 0 means the robot disc is collision-free
  double robot_radius = 0.3;

  static std::shared_ptr<const StaticMap> Build(OccupancyGrid raw, double robot_radius);
  /// Robot centre at p keeps `clearance` metres from every wall (surface to surface).
  bool IsFree(const Vec2& p, double clearance = 0.0) const {
    return esdf.Distance(p) - robot_radius >= clearance;
  }
  /// The disc of radius `clearance` swept from a to b stays clear of the raw map: the raw
  /// ESDF is >= clearance at half-cell samples of the segment after a (a itself is where the
  /// look starts and is not tested).
  bool SegmentClear(const Vec2& a, const Vec2& b, double clearance) const;
  /// The clearance a straight look from `from` can ask for: `wanted`, capped at the raw ESDF
  /// at `from` (a robot close to a wall still sees along it), and never below 0.
  double SightClearance(const Vec2& from, double wanted) const;
};

}  // namespace stwp
