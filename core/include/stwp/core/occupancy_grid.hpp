#pragma once
// 2-D occupancy grid with world <-> cell transforms.
//
// Cell (ix, iy) covers [origin.x + ix*res, origin.x + (ix+1)*res) x [origin.y + iy*res, ...).
// Row iy = 0 is the BOTTOM row (smallest y); image files store the top row first, so
// map readers flip rows on load (docs/core-maps.md#conventions).
#include <cstdint>
#include <vector>

#include "stwp/core/types.hpp"

namespace stwp {

enum class Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  /// Throws InputError for width/height <= 0 or resolution <= 0 / non-finite.
  OccupancyGrid(int width, int height, double resolution, const Vec2& origin,
                Cell fill = Cell::kFree);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Vec2& origin() const { return origin_; }
  bool empty() const { return cells_.empty(); }
  Vec2 min_corner() const { return origin_; }
  Vec2 max_corner() const { return origin_ + resolution_ * Vec2(width_, height_); }

  bool InBounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  bool InBoundsWorld(const Vec2& p) const;
  Cell at(int ix, int iy) const { return cells_[Index(ix, iy)]; }
  void set(int ix, int iy, Cell c) { cells_[Index(ix, iy)] = c; }
  /// Occupied, unknown, or outside the grid: unknown counts as occupied for planning.
  bool IsBlocked(int ix, int iy) const {
    return !InBounds(ix, iy) || cells_[Index(ix, iy)] != Cell::kFree;
  }
  bool IsBlockedWorld(const Vec2& p) const;

  /// Cell containing p (floor); may be out of bounds.
  Vec2i WorldToCell(const Vec2& p) const;
  /// Centre of cell (ix, iy).
  Vec2 CellToWorld(int ix, int iy) const;

  /// Marks every cell whose centre lies inside the disc (distance <= radius) / the polygon
  /// (even-odd rule, any vertex order). Parts outside the grid are ignored. Throws InputError
  /// for a negative or non-finite radius, fewer than 3 vertices, or a non-finite vertex.
  void FillCircle(const Vec2& center, double radius, Cell value = Cell::kOccupied);
  void FillPolygon(const std::vector<Vec2>& vertices, Cell value = Cell::kOccupied);

  /// Blocked cells dilated by a disc of `radius` metres (a cell becomes blocked when its
  /// centre is within radius of a blocked cell's centre). Unknown stays unknown; newly
  /// blocked cells become kOccupied. The outside of the grid counts as blocked (as in
  /// IsBlocked), so cells within `radius` of the grid edge are blocked too. Exact: computed
  /// from the squared Euclidean distance transform in integer cells. Throws InputError for a
  /// negative or non-finite radius.
  OccupancyGrid Inflated(double radius) const;

  /// Every cell as k x k cells of resolution / k, same origin and extent (k >= 1; throws
  /// InputError otherwise): the same map at a finer resolution.
  OccupancyGrid Subdivided(int k) const;

  /// Row-major, index iy * width + ix.
  const std::vector<Cell>& cells() const { return cells_; }
  int Index(int ix, int iy) const { return iy * width_ + ix; }
  int CountBlocked() const;

 private:
  int width_ = 0, height_ = 0;
  double resolution_ = 0.05;
  Vec2 origin_ = Vec2::Zero();
  std::vector<Cell> cells_;
};

}  // namespace stwp
