#include "stwp/backend/grid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace stwp::backend {

const char* ToString(GridAStarStatus status) {
  switch (status) {
    case GridAStarStatus::kFound:
      return "found";
    case GridAStarStatus::kNoPath:
      return "no_path";
    case GridAStarStatus::kBudget:
      return "budget";
    case GridAStarStatus::kInvalidStart:
      return "invalid_start";
    case GridAStarStatus::kInvalidGoal:
      return "invalid_goal";
  }
  return "unknown";
}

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
  if (g_.size() < cells) {
    g_.resize(cells);
    parent_.resize(cells);
    stamp_.assign(cells, 0);
    closed_.resize(cells);
    search_id_ = 0;
  }
  if (++search_id_ == 0) {  // wrapped: invalidate everything once
    std::fill(stamp_.begin(), stamp_.end(), 0);
    search_id_ = 1;
  }
  auto local = [&](int ix, int iy) { return (iy - lo.y()) * w + (ix - lo.x()); };
  auto touch = [&](int idx) {
    if (stamp_[idx] != search_id_) {
      stamp_[idx] = search_id_;
      g_[idx] = std::numeric_limits<float>::infinity();
      parent_[idx] = -1;
      closed_[idx] = 0;
    }
  };
  auto cmp = [](const HeapItem& a, const HeapItem& b) { return a.f > b.f; };
  heap_.clear();
  const int start_idx = local(s.x(), s.y());
  const int goal_idx = local(g.x(), g.y());
  touch(start_idx);
  g_[start_idx] = 0.0f;
  heap_.push_back({hw * Octile(g.x() - s.x(), g.y() - s.y()), start_idx});

  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const HeapItem item = heap_.back();
    heap_.pop_back();
    const int idx = item.cell;
    if (closed_[idx]) continue;
    closed_[idx] = 1;
    if (idx == goal_idx) {
      for (int c = idx; c >= 0; c = parent_[c]) {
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
    const int cx = lo.x() + idx % w;
    const int cy = lo.y() + idx / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k], ny = cy + kDy[k];
      if (nx < lo.x() || ny < lo.y() || nx > hi.x() || ny > hi.y()) continue;
      if (grid.IsBlocked(nx, ny)) continue;
      if (k >= 4 && (grid.IsBlocked(cx + kDx[k], cy) || grid.IsBlocked(cx, cy + kDy[k]))) {
        continue;
      }
      const int nidx = local(nx, ny);
      touch(nidx);
      if (closed_[nidx]) continue;
      const float ng = g_[idx] + (k >= 4 ? kSqrt2 : 1.0f);
      if (ng >= g_[nidx]) continue;
      g_[nidx] = ng;
      parent_[nidx] = idx;
      heap_.push_back({ng + hw * Octile(g.x() - nx, g.y() - ny), nidx});
      std::push_heap(heap_.begin(), heap_.end(), cmp);
    }
  }
  result.status = GridAStarStatus::kNoPath;
  return result;
}

}  // namespace stwp::backend
