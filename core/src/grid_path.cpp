#include "stwp/core/grid_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace stwp {

const char* ToString(GridPathStatus s) {
  switch (s) {
    case GridPathStatus::kFound:
      return "FOUND";
    case GridPathStatus::kInvalidStart:
      return "INVALID_START";
    case GridPathStatus::kInvalidGoal:
      return "INVALID_GOAL";
    case GridPathStatus::kNoPath:
      return "NO_PATH";
    case GridPathStatus::kTimeout:
      return "TIMEOUT";
  }
  return "UNKNOWN";
}

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

double Octile(int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

// The 8-connected moves: four straight, then four diagonal.
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// Calls visit(neighbour index, step length in cells) for every free neighbour of (x, y)
/// that a move reaches without cutting a blocked corner.
template <typename Visit>
void ForEachMove(const OccupancyGrid& grid, int x, int y, Visit&& visit) {
  for (int k = 0; k < 8; ++k) {
    const int nx = x + kDx[k];
    const int ny = y + kDy[k];
    if (grid.IsBlocked(nx, ny)) continue;
    if (k >= 4 && (grid.IsBlocked(nx, y) || grid.IsBlocked(x, ny))) continue;
    visit(grid.Index(nx, ny), k >= 4 ? kSqrt2 : 1.0);
  }
}

struct QueueEntry {
  double f;
  std::int64_t order;  // insertion counter: deterministic tie-break
  int index;
  bool operator>(const QueueEntry& o) const { return f > o.f || (f == o.f && order > o.order); }
};

// Min-heap order on (f, order) for std::push_heap / std::pop_heap. The keys are unique (the
// insertion counter), so any correct heap pops the entries in the same sequence.
struct LaterEntry {
  bool operator()(const GridPathSearch::QueueEntry& a, const GridPathSearch::QueueEntry& b) const {
    return a.f > b.f || (a.f == b.f && a.order > b.order);
  }
};

}  // namespace

GridPathResult FindGridPath(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                            const Budget& budget) {
  GridPathSearch search;
  return search.Find(grid, start, goal, budget);
}

GridPathResult GridPathSearch::Find(const OccupancyGrid& grid, const Vec2& start,
                                    const Vec2& goal, const Budget& budget) {
  Stopwatch watch;
  GridPathResult result;
  const Vec2i s = grid.WorldToCell(start);
  const Vec2i g = grid.WorldToCell(goal);
  if (!start.allFinite() || grid.IsBlocked(s.x(), s.y())) {
    result.status = GridPathStatus::kInvalidStart;
    result.message = "start (" + FormatNumber(start.x()) + ", " + FormatNumber(start.y()) +
                     ") is outside the grid or in a blocked cell";
    return result;
  }
  if (!goal.allFinite() || grid.IsBlocked(g.x(), g.y())) {
    result.status = GridPathStatus::kInvalidGoal;
    result.message = "goal (" + FormatNumber(goal.x()) + ", " + FormatNumber(goal.y()) +
                     ") is outside the grid or in a blocked cell";
    return result;
  }
  const int width = grid.width();
  const int height = grid.height();
  const std::size_t n = grid.cells().size();
  // A new generation marks every cell untouched; the arrays are cleared only when their size
  // changes or the stamps would overflow.
  if (stamp_.size() != n || generation_ >= (std::numeric_limits<std::uint32_t>::max() >> 1)) {
    cost_.assign(n, std::numeric_limits<double>::infinity());
    parent_.assign(n, -1);
    stamp_.assign(n, 0);
    generation_ = 0;
  }
  ++generation_;
  const std::uint32_t reached = 2 * generation_;
  const std::uint32_t closed = reached + 1;
  const Cell* cells = grid.cells().data();
  const auto blocked = [&](int x, int y) {
    return x < 0 || y < 0 || x >= width || y >= height ||
           cells[static_cast<std::size_t>(y) * width + x] != Cell::kFree;
  };
  open_.clear();
  std::int64_t order = 0;
  const int start_index = grid.Index(s.x(), s.y());
  const int goal_index = grid.Index(g.x(), g.y());
  cost_[start_index] = 0.0;
  parent_[start_index] = -1;
  stamp_[start_index] = reached;
  open_.push_back({Octile(s.x() - g.x(), s.y() - g.y()), order++, start_index});
  bool found = false;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), LaterEntry());
    const QueueEntry top = open_.back();
    open_.pop_back();
    if (stamp_[top.index] == closed) continue;
    stamp_[top.index] = closed;
    if (top.index == goal_index) {
      found = true;
      break;
    }
    if (budget.Exhausted(result.expansions)) {
      result.status = GridPathStatus::kTimeout;
      result.message =
          "budget exhausted after " + std::to_string(result.expansions) + " expansions";
      result.seconds = watch.Seconds();
      return result;
    }
    ++result.expansions;
    const int x = top.index % width;
    const int y = top.index / width;
    const double base = cost_[top.index];
    // The same moves in the same order as ForEachMove (the order decides ties).
    bool free[4];
    for (int k = 0; k < 4; ++k) free[k] = !blocked(x + kDx[k], y + kDy[k]);
    for (int k = 0; k < 8; ++k) {
      const int nx = x + kDx[k];
      const int ny = y + kDy[k];
      if (k < 4) {
        if (!free[k]) continue;
      } else {
        // Diagonal (dx, dy) needs (x + dx, y) and (x, y + dy) free: moves 0/1 and 2/3.
        if (!free[kDx[k] > 0 ? 0 : 1] || !free[kDy[k] > 0 ? 2 : 3] || blocked(nx, ny)) continue;
      }
      const int ni = ny * width + nx;
      if (stamp_[ni] == closed) continue;
      const double c = base + (k >= 4 ? kSqrt2 : 1.0);
      if (stamp_[ni] != reached || c < cost_[ni]) {
        stamp_[ni] = reached;
        cost_[ni] = c;
        parent_[ni] = top.index;
        open_.push_back({c + Octile(nx - g.x(), ny - g.y()), order++, ni});
        std::push_heap(open_.begin(), open_.end(), LaterEntry());
      }
    }
  }
  result.seconds = watch.Seconds();
  if (!found) {
    result.status = GridPathStatus::kNoPath;
    result.message = "goal not reachable from start through free cells";
    return result;
  }
  for (int i = goal_index; i != -1; i = parent_[i]) result.cells.emplace_back(i % width, i / width);
  std::reverse(result.cells.begin(), result.cells.end());
  result.points.push_back(start);
  for (std::size_t i = 1; i + 1 < result.cells.size(); ++i) {
    result.points.push_back(grid.CellToWorld(result.cells[i].x(), result.cells[i].y()));
  }
  result.points.push_back(goal);
  for (std::size_t i = 1; i < result.points.size(); ++i) {
    result.length += (result.points[i] - result.points[i - 1]).norm();
  }
  result.status = GridPathStatus::kFound;
  result.message = "path of " + std::to_string(result.cells.size()) + " cells";
  return result;
}

GridDistanceField::GridDistanceField(const OccupancyGrid& grid, const Vec2& goal,
                                     double goal_radius)
    : grid_(grid), dist_(grid.cells().size(), std::numeric_limits<float>::infinity()) {
  if (grid.empty() || !goal.allFinite() || !(goal_radius >= 0.0)) return;
  const double res = grid.resolution();
  // Distances in cells while searching, metres when stored.
  std::vector<double> cost(dist_.size(), std::numeric_limits<double>::infinity());
  std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<QueueEntry>> open;
  std::int64_t order = 0;
  const Vec2i c = grid.WorldToCell(goal);
  const int reach = static_cast<int>(std::ceil(goal_radius / res)) + 1;
  for (int y = c.y() - reach; y <= c.y() + reach; ++y) {
    for (int x = c.x() - reach; x <= c.x() + reach; ++x) {
      if (grid.IsBlocked(x, y)) continue;
      const double d = (grid.CellToWorld(x, y) - goal).norm();
      if (d > goal_radius && !(x == c.x() && y == c.y())) continue;
      const int i = grid.Index(x, y);
      cost[i] = d / res;
      open.push({cost[i], order++, i});
      has_seed_ = true;
    }
  }
  const int width = grid.width();
  while (!open.empty()) {
    const QueueEntry top = open.top();
    open.pop();
    if (top.f > cost[top.index]) continue;  // stale entry
    dist_[top.index] = static_cast<float>(top.f * res);
    ForEachMove(grid, top.index % width, top.index / width, [&](int ni, double step) {
      const double nc = top.f + step;
      if (nc < cost[ni]) {
        cost[ni] = nc;
        open.push({nc, order++, ni});
      }
    });
  }
}

double GridDistanceField::At(const Vec2& p, double search_radius) const {
  double best = std::numeric_limits<double>::infinity();
  if (dist_.empty() || !p.allFinite()) return best;
  const double res = grid_.resolution();
  const Vec2i c = grid_.WorldToCell(p);
  const int reach = static_cast<int>(std::ceil(std::max(0.0, search_radius) / res));
  for (int y = c.y() - reach; y <= c.y() + reach; ++y) {
    for (int x = c.x() - reach; x <= c.x() + reach; ++x) {
      if (grid_.IsBlocked(x, y)) continue;
      const double off = (grid_.CellToWorld(x, y) - p).norm();
      if (off > search_radius && !(x == c.x() && y == c.y())) continue;
      best = std::min(best, static_cast<double>(dist_[grid_.Index(x, y)]) + off);
    }
  }
  return best;
}

}  // namespace stwp
