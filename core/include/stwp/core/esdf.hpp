#pragma once
// Exact signed Euclidean distance field of an occupancy grid (docs/core-maps.md#esdf).
//
// Distances are in metres, measured at cell centres: positive in free cells (distance to the
// nearest blocked cell's boundary, i.e. centre distance minus half a cell), negative inside
// blocked cells (minus the distance to the nearest free cell's boundary). Computed with the
// two-pass 1-D lower envelope of parabolas (Felzenszwalb-Huttenlocher) in exact integer
// arithmetic on squared cell distances; the only rounding is the final sqrt.
//
// Both signs come from ONE transform: the nearest blocked cell of a free cell is always
// reached before leaving the free cell's run (in a column for the first pass, in a row for
// the second), bounded by the blocked cells at the run's ends; likewise for blocked cells.
// So each pass works run by run on a single array, and every cell is a parabola site once.
//
// The outside of the grid counts as blocked (as OccupancyGrid::IsBlocked says), so a free
// cell's distance is also bounded by its distance to the grid edge and every free cell has a
// finite value. A grid with no free cell at all gets -hypot(width, height) * resolution in
// every cell (a finite stand-in for "no free space anywhere").
#include <cstdint>
#include <vector>

#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

/// Sentinel of SquaredDistanceTransform for "no cell of the other kind anywhere".
constexpr std::int32_t kNoTargetSquaredDistance = INT32_MAX;

/// Per cell, the squared Euclidean distance in cells² from its centre to the nearest centre
/// of a cell of the other kind: for a free cell the nearest blocked cell (the ring of cells
/// just outside the grid counts as blocked), for a blocked cell the nearest free cell
/// (kNoTargetSquaredDistance when the grid has none). Row-major iy * width + ix. Values up to
/// max_distance² are exact; larger ones are only guaranteed to exceed max_distance² (a bound
/// makes the transform much cheaper where obstacles are far apart, e.g. for inflation).
std::vector<std::int32_t> SquaredDistanceTransform(const OccupancyGrid& grid,
                                                   std::int32_t max_distance = INT32_MAX);

class Esdf {
 public:
  Esdf() = default;
  explicit Esdf(const OccupancyGrid& grid) { Recompute(grid); }

  /// Full recomputation.
  void Recompute(const OccupancyGrid& grid);
  /// Incremental update after the cells in the window [x0, x1] x [y0, y1] (inclusive, clipped
  /// to the grid) of `grid` changed (inserted or removed obstacles); the result is bitwise
  /// equal to Recompute(grid). Method: the first (vertical) pass is separable per column, so
  /// only the columns x0..x1 are redone; every row in which a first-pass distance or a cell
  /// state changed is then redone by the second (horizontal) pass, and no other row can
  /// change because a row's result depends only on its cells and first-pass distances.
  /// Cost O(height * window width + changed rows * width). A grid of a different size,
  /// resolution or origin falls back to Recompute.
  void UpdateWindow(const OccupancyGrid& grid, int x0, int y0, int x1, int y1);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Vec2& origin() const { return origin_; }
  bool empty() const { return dist_.empty(); }

  /// Signed distance at the centre of cell (ix, iy). Out-of-bounds cells are blocked: their
  /// value is min(value of the nearest in-grid cell, resolution/2) minus the distance between
  /// the two cell centres, so the zero level of a free border lies on the grid edge and the
  /// field keeps falling away from the grid.
  double CellDistance(int ix, int iy) const;
  /// Bilinear interpolation of the cell-centre field (CellDistance, so it is defined
  /// everywhere). Far outside the grid (beyond the ring of out-of-bounds cells) the value is
  /// the value at the nearest point of that ring minus the distance to it. NaN for a
  /// non-finite p or an empty field.
  double Distance(const Vec2& p) const;
  /// Distance and its gradient (of the bilinear interpolant; one-sided on cell seams).
  double DistanceWithGradient(const Vec2& p, Vec2* gradient) const;

  const std::vector<double>& data() const { return dist_; }  ///< row-major iy*width+ix

 private:
  struct RowScratch;
  // Second pass for row iy from the stored first-pass distances, writing dist_ of that row.
  void ComputeRow(const OccupancyGrid& grid, int iy, RowScratch* scratch);
  double Interpolate(const Vec2& p, Vec2* gradient) const;

  int width_ = 0, height_ = 0;
  double resolution_ = 0.05;
  Vec2 origin_ = Vec2::Zero();
  std::vector<double> dist_;
  // First-pass result kept for UpdateWindow: per cell the distance in cells to the nearest
  // cell of the other kind in its column (the rows just outside the grid are blocked).
  std::vector<std::int32_t> column_;
};

}  // namespace stwp
