#pragma once
// Exact signed Euclidean distance field of an occupancy grid (SPEC §1).
//
// Distances are in metres, measured at cell centres: positive in free cells (distance to the
// nearest blocked cell's boundary, i.e. centre distance minus half a cell), negative inside
// blocked cells (minus the distance to the nearest free cell's boundary). Computed with the
// two-pass 1-D lower envelope of parabolas (Felzenszwalb-Huttenlocher).
#include <vector>

#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

class Esdf {
 public:
  Esdf() = default;
  explicit Esdf(const OccupancyGrid& grid) { Recompute(grid); }

  /// Full recomputation.
  void Recompute(const OccupancyGrid& grid);
  /// Incremental update after the cells in the window [x0, x1] x [y0, y1] (inclusive) of
  /// `grid` changed (inserted or removed obstacles); the result equals Recompute(grid).
  void UpdateWindow(const OccupancyGrid& grid, int x0, int y0, int x1, int y1);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Vec2& origin() const { return origin_; }
  bool empty() const { return dist_.empty(); }

  /// Signed distance at the centre of cell (ix, iy); out-of-bounds cells are blocked.
  double CellDistance(int ix, int iy) const;
  /// Bilinear interpolation of the cell-centre field. Outside the grid the value keeps
  /// falling with the distance to the grid (so outside is always "in obstacle").
  double Distance(const Vec2& p) const;
  /// Distance and its gradient (of the bilinear interpolant).
  double DistanceWithGradient(const Vec2& p, Vec2* gradient) const;

  const std::vector<double>& data() const { return dist_; }  ///< row-major iy*width+ix

 private:
  int width_ = 0, height_ = 0;
  double resolution_ = 0.05;
  Vec2 origin_ = Vec2::Zero();
  std::vector<double> dist_;
  // Internal state for incremental updates (nearest-obstacle indices etc.) lives here.
  std::vector<int> nearest_blocked_;
  std::vector<int> nearest_free_;
};

}  // namespace stwp
