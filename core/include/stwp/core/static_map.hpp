#pragma once
// The known static world every planner shares: the raw grid, the grid inflated by the robot
// radius, and the ESDFs of both.
#include <memory>
#include <vector>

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
  /// Exact Euclidean distance from p to the nearest blocked SQUARE of `raw` (a cell that
  /// IsBlocked; the outside of the grid counts as blocked, so it is also bounded by the
  /// distance to the grid edge; 0 inside a blocked square or outside the grid), as far as it
  /// is below `cutoff`: the value is exact when it is < cutoff, and otherwise some lower bound
  /// that is >= cutoff. So SquareDistance(p, c) >= c exactly when the disc of radius c around
  /// p overlaps no blocked square. Unlike the cell-centre ESDF this holds at any resolution.
  /// Cost: O(1) when the bounds below decide, else a scan of the boundary cells within cutoff.
  double SquareDistance(const Vec2& p, double cutoff) const;
  /// The disc of radius `radius` around p overlaps no blocked square (exact; same answer as
  /// SquareDistance(p, radius) >= radius, but stops at the first square found). Radius 0: p
  /// lies in the closed map and not inside the blocked region (SweepClear(p, p, 0)).
  bool DiscClear(const Vec2& p, double radius) const;
  /// The robot disc at p keeps `margin` metres from every blocked square, exactly.
  bool DiscFree(const Vec2& p, double margin = 0.0) const {
    return DiscClear(p, robot_radius + margin);
  }
  /// O(1) bounds of the exact square distance from the raw ESDF's four cell-centre values
  /// around p: at a free centre the ESDF is d - res/2 (d = distance to the nearest blocked
  /// centre), the exact value lies in [d - res/sqrt(2), d - res/2], and it is 1-Lipschitz.
  double SquareDistanceLowerBound(const Vec2& p) const;
  double SquareDistanceUpperBound(const Vec2& p) const;

  /// Blocked cells of `raw` with a free 4-neighbour (only they can hold the blocked point
  /// nearest to a free point), row by row: the x of row iy are
  /// boundary_x[boundary_row_start[iy] .. boundary_row_start[iy + 1]), ascending. Filled by
  /// Build; when empty, the exact queries scan every cell.
  std::vector<int> boundary_row_start;
  std::vector<int> boundary_x;

  /// Robot centre at p keeps `clearance` metres from every wall (surface to surface).
  bool IsFree(const Vec2& p, double clearance = 0.0) const {
    return esdf.Distance(p) - robot_radius >= clearance;
  }
  /// The disc-sweep visibility test, the one every straight clearance / line-of-sight check
  /// uses (docs/core-maps.md#disc-sweep). The disc of `radius` (>= 0) moved along the
  /// straight segment a -> b (both ends included) is clear when the closed capsule it sweeps
  /// (every point within `radius` of the segment) stays inside the closed map rectangle and
  /// does not reach into the inside of the blocked region (the union of the blocked SQUARES
  /// of `raw`). For radius > 0 that is: every disc on the way has SquareDistance >= radius
  /// (touching is clear, the DiscClear rule); for radius 0 the segment must not pass through
  /// a blocked square's inside nor along an edge between two blocked cells (running along a
  /// wall's face or through the corner of two diagonal blocked cells is clear). Exact (closed-form moving-disc-versus-square contacts, no sampling);
  /// fast: conservative O(1) ESDF bounds skip the open stretches, the exact contacts are only
  /// computed for the boundary squares near the stretches the bounds leave open.
  bool SweepClear(const Vec2& a, const Vec2& b, double radius) const;
  /// The end t of the clear prefix: the largest t in [0, 1] such that the disc is clear (as in
  /// SweepClear) at every point of a -> a + t (b - a); 1 exactly when SweepClear(a, b, radius);
  /// -1 when the disc at a itself is not clear (or an input is not finite).
  double SweepClearFraction(const Vec2& a, const Vec2& b, double radius) const;
  /// The clearance a straight look from `from` can ask for: `wanted`, capped at the exact
  /// square distance at `from` (a robot close to a wall still sees along it), never below 0;
  /// so the disc of that radius at `from` is clear and SweepClear decides by the rest.
  double SightClearance(const Vec2& from, double wanted) const;
};

}  // namespace stwp
