#include "stwp/backend/grid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace stwp::backend {

namespace {
constexpr float kSqrt2 = 1.41421356237f;

float Octile(int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  return static_cast<float>(std::max(dx, dy)) +
         (kSqrt2 - 1.0f) * static_cast<float>(std::min(dx, dy));
}
}  // namespace

GridAStar::Result GridAStar::Search(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                                    Vec2i lo, Vec2i hi, int max_expansions,
                                    double heuristic_weight) {
  const float hw = static_cast<float>(std::max(1.0, heuristic_weight));
  Result result;
  lo = lo.cwiseMax(Vec2i(0, 0));
  hi = hi.cwiseMin(Vec2i(grid.width() - 1, grid.height() - 1));
  const Vec2i s = grid.WorldToCell(start);
  const Vec2i g = grid.WorldToCell(goal);
  auto inside = [&](const Vec2i& c) {
    return c.x() >= lo.x() && c.y() >= lo.y() && c.x() <= hi.x() && c.y() <= hi.y();
  };
  if (!inside(s) || grid.IsBlocked(s.x(), s.y())) {
    result.status = GridAStarStatus::kInvalidStart;
    return result;
  }
  if (!inside(g) || grid.IsBlocked(g.x(), g.y())) {
    result.status = GridAStarStatus::kInvalidGoal;
    return result;
  }
  const int w = hi.x() - lo.x() + 1;
  const int h = hi.y() - lo.y() + 1;
  const size_t cells = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (nodes_.size() < cells) {
    nodes_.assign(cells, Node());
    search_id_ = 0;
  }
  if (++search_id_ == 0) {  // wrapped: invalidate everything once
    for (Node& node : nodes_) node.stamp = 0;
    search_id_ = 1;
  }
  // Cells are read straight from the grid's row-major bytes (Cell::kFree == 0); only cells
  // on the grid's border need the bounds-checked IsBlocked.
  static_assert(sizeof(Cell) == 1 && static_cast<int>(Cell::kFree) == 0, "Cell layout");
  const auto* occ = reinterpret_cast<const std::uint8_t*>(grid.cells().data());
  const int gw = grid.width(), gh = grid.height();
  auto cmp = [](const HeapItem& a, const HeapItem& b) { return a.f > b.f; };
  heap_.clear();
  const int start_idx = (s.y() - lo.y()) * w + (s.x() - lo.x());
  const int goal_idx = (g.y() - lo.y()) * w + (g.x() - lo.x());
  nodes_[start_idx] = {0.0f, -1, search_id_, 0};
  heap_.push_back({hw * Octile(g.x() - s.x(), g.y() - s.y()), start_idx});

  // Neighbours: 0..3 the axis steps +x, -x, +y, -y; 4..7 the diagonals, each allowed only
  // when both axis cells it passes are free (no cutting of blocked corners).
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  static const int kAxisX[8] = {0, 1, 2, 3, 0, 0, 1, 1};  // axis neighbour sharing dx
  static const int kAxisY[8] = {0, 1, 2, 3, 2, 3, 2, 3};  // axis neighbour sharing dy
  const int local_offset[8] = {1, -1, w, -w, w + 1, -w + 1, w - 1, -w - 1};
  const std::ptrdiff_t grid_offset[8] = {1, -1, gw, -gw, gw + 1, -gw + 1, gw - 1, -gw - 1};
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const int idx = heap_.back().cell;
    heap_.pop_back();
    Node& node = nodes_[idx];
    if (node.closed) continue;
    node.closed = 1;
    if (idx == goal_idx) {
      for (int c = idx; c >= 0; c = nodes_[c].parent) {
        result.path.push_back(grid.CellToWorld(lo.x() + c % w, lo.y() + c / w));
      }
      std::reverse(result.path.begin(), result.path.end());
      result.status = GridAStarStatus::kFound;
      return result;
    }
    if (result.expansions >= max_expansions) {
      result.status = GridAStarStatus::kBudget;
      return result;
    }
    ++result.expansions;
    const int lx = idx % w, ly = idx / w;
    const int cx = lo.x() + lx, cy = lo.y() + ly;
    const std::ptrdiff_t gidx = static_cast<std::ptrdiff_t>(cy) * gw + cx;
    // blocked[k]: neighbour k is blocked in the grid (outside the grid counts as blocked).
    bool blocked[8];
    if (cx > 0 && cy > 0 && cx < gw - 1 && cy < gh - 1) {
      for (int k = 0; k < 8; ++k) blocked[k] = occ[gidx + grid_offset[k]] != 0;
    } else {
      for (int k = 0; k < 8; ++k) blocked[k] = grid.IsBlocked(cx + kDx[k], cy + kDy[k]);
    }
    const bool window_interior = lx > 0 && ly > 0 && lx < w - 1 && ly < h - 1;
    const float g_here = node.g;
    for (int k = 0; k < 8; ++k) {
      if (blocked[k]) continue;
      if (k >= 4 && (blocked[kAxisX[k]] || blocked[kAxisY[k]])) continue;
      if (!window_interior) {
        const int nx = lx + kDx[k], ny = ly + kDy[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      }
      const int nidx = idx + local_offset[k];
      Node& next = nodes_[nidx];
      if (next.stamp != search_id_) {
        next = {std::numeric_limits<float>::infinity(), -1, search_id_, 0};
      } else if (next.closed) {
        continue;
      }
      const float ng = g_here + (k >= 4 ? kSqrt2 : 1.0f);
      if (ng >= next.g) continue;
      next.g = ng;
      next.parent = idx;
      heap_.push_back({ng + hw * Octile(g.x() - (cx + kDx[k]), g.y() - (cy + kDy[k])), nidx});
      std::push_heap(heap_.begin(), heap_.end(), cmp);
    }
  }
  result.status = GridAStarStatus::kNoPath;
  return result;
}

}  // namespace stwp::backend
