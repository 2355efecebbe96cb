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

struct QueueEntry {
  double f;
  std::int64_t order;  // insertion counter: deterministic tie-break
  int index;
  bool operator>(const QueueEntry& o) const { return f > o.f || (f == o.f && order > o.order); }
};

}  // namespace

GridPathResult FindGridPath(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                            const Budget& budget) {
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
  const std::size_t n = grid.cells().size();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<QueueEntry>> open;
  std::int64_t order = 0;
  const int start_index = grid.Index(s.x(), s.y());
  const int goal_index = grid.Index(g.x(), g.y());
  cost[start_index] = 0.0;
  open.push({Octile(s.x() - g.x(), s.y() - g.y()), order++, start_index});
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool found = false;
  while (!open.empty()) {
    const QueueEntry top = open.top();
    open.pop();
    if (closed[top.index]) continue;
    closed[top.index] = 1;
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
    for (int k = 0; k < 8; ++k) {
      const int nx = x + kDx[k];
      const int ny = y + kDy[k];
      if (grid.IsBlocked(nx, ny)) continue;
      if (k >= 4 && (grid.IsBlocked(nx, y) || grid.IsBlocked(x, ny))) continue;
      const int ni = grid.Index(nx, ny);
      if (closed[ni]) continue;
      const double c = cost[top.index] + (k >= 4 ? kSqrt2 : 1.0);
      if (c < cost[ni]) {
        cost[ni] = c;
        parent[ni] = top.index;
        open.push({c + Octile(nx - g.x(), ny - g.y()), order++, ni});
      }
    }
  }
  result.seconds = watch.Seconds();
  if (!found) {
    result.status = GridPathStatus::kNoPath;
    result.message = "goal not reachable from start through free cells";
    return result;
  }
  for (int i = goal_index; i != -1; i = parent[i]) result.cells.emplace_back(i % width, i / width);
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

}  // namespace stwp
