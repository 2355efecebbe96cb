#pragma once
// Worlds and reference checks shared by the global planner tests: map1 loading, generated
// mazes and corridors, a reference 8-connected Dijkstra and dense collision checks.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "stwp/core/map_io.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp::testing {

inline std::string Map1Path() { return std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/map.yaml"; }

inline bool FileExists(const std::string& path) { return std::ifstream(path).good(); }

/// map1 as a StaticMap (robot radius 0.3), or nullptr when the shared data is absent.
inline std::shared_ptr<const StaticMap> LoadMap1() {
  static std::shared_ptr<const StaticMap> cached;
  if (cached == nullptr && FileExists(Map1Path())) {
    cached = StaticMap::Build(LoadRosMap(Map1Path()), 0.3);
  }
  return cached;
}

/// Perfect maze (recursive backtracker, seeded) of cols x rows cells of `cell` metres with
/// walls `wall` metres thick, at 0.05 m resolution; the origin is (0, 0). Cell (i, j) has its
/// centre at ((i + 0.5) cell + wall/2, (j + 0.5) cell + wall/2).
inline OccupancyGrid MakeMaze(std::uint64_t seed, int cols, int rows, double cell = 1.6,
                              double wall = 0.15) {
  const double res = 0.05;
  const double width = cols * cell + wall, height = rows * cell + wall;
  OccupancyGrid grid(static_cast<int>(std::ceil(width / res)),
                     static_cast<int>(std::ceil(height / res)), res, Vec2::Zero(), Cell::kFree);
  // Walls between every pair of cells start present.
  std::vector<char> east(cols * rows, 1), north(cols * rows, 1), seen(cols * rows, 0);
  std::mt19937_64 rng = MakeRng(seed, 0, "maze");
  std::vector<int> stack = {0};
  seen[0] = 1;
  while (!stack.empty()) {
    const int c = stack.back();
    const int x = c % cols, y = c / cols;
    int options[4], n = 0;
    if (x + 1 < cols && !seen[c + 1]) options[n++] = c + 1;
    if (x > 0 && !seen[c - 1]) options[n++] = c - 1;
    if (y + 1 < rows && !seen[c + cols]) options[n++] = c + cols;
    if (y > 0 && !seen[c - cols]) options[n++] = c - cols;
    if (n == 0) {
      stack.pop_back();
      continue;
    }
    const int next = options[UniformIndex(rng, n)];
    if (next == c + 1) east[c] = 0;
    if (next == c - 1) east[next] = 0;
    if (next == c + cols) north[c] = 0;
    if (next == c - cols) north[next] = 0;
    seen[next] = 1;
    stack.push_back(next);
  }
  auto box = [&](double x0, double y0, double x1, double y1) {
    grid.FillPolygon({Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)});
  };
  box(0, 0, width, wall);
  box(0, height - wall, width, height);
  box(0, 0, wall, height);
  box(width - wall, 0, width, height);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const int c = y * cols + x;
      if (x + 1 < cols && east[c]) {
        const double wx = (x + 1) * cell;
        box(wx, y * cell, wx + wall, (y + 1) * cell + wall);
      }
      if (y + 1 < rows && north[c]) {
        const double wy = (y + 1) * cell;
        box(x * cell, wy, (x + 1) * cell + wall, wy + wall);
      }
    }
  }
  return grid;
}

inline Vec2 MazeCellCenter(int i, int j, double cell = 1.6, double wall = 0.15) {
  return Vec2((i + 0.5) * cell + 0.5 * wall, (j + 0.5) * cell + 0.5 * wall);
}

/// A corridor of `width` metres along a polyline (centre line), everything else blocked, on
/// a grid covering the bounding box plus a margin.
inline OccupancyGrid MakeCorridor(const std::vector<Vec2>& centre_line, double width) {
  const double res = 0.05, margin = 1.0;
  Vec2 lo = centre_line.front(), hi = centre_line.front();
  for (const Vec2& p : centre_line) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo -= Vec2::Constant(margin + width);
  hi += Vec2::Constant(margin + width);
  const Vec2 size = hi - lo;
  OccupancyGrid grid(static_cast<int>(std::ceil(size.x() / res)),
                     static_cast<int>(std::ceil(size.y() / res)), res, lo, Cell::kOccupied);
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      const Vec2 c = grid.CellToWorld(ix, iy);
      for (std::size_t k = 1; k < centre_line.size(); ++k) {
        const Vec2 a = centre_line[k - 1], b = centre_line[k];
        const double t = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        // Square ends (Chebyshev along the segment) so the corners are sharp.
        const Vec2 d = c - (a + t * (b - a));
        const Vec2 dir = (b - a).normalized();
        const double along = std::abs(d.dot(dir)), across = std::abs(Cross(dir, d));
        if (along <= 0.5 * width && across <= 0.5 * width) {
          grid.set(ix, iy, Cell::kFree);
          break;
        }
      }
    }
  }
  return grid;
}

/// Shortest 8-connected path length [m] between the cells of a and b over the free cells of
/// `grid` (a diagonal step needs both side cells free). Infinity when disconnected.
inline double GridShortestPath(const OccupancyGrid& grid, const Vec2& a, const Vec2& b) {
  const Vec2i ca = grid.WorldToCell(a), cb = grid.WorldToCell(b);
  if (grid.IsBlocked(ca.x(), ca.y()) || grid.IsBlocked(cb.x(), cb.y())) {
    return std::numeric_limits<double>::infinity();
  }
  const int w = grid.width(), h = grid.height();
  std::vector<double> dist(static_cast<std::size_t>(w) * h,
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const int s = grid.Index(ca.x(), ca.y()), t = grid.Index(cb.x(), cb.y());
  dist[s] = 0.0;
  open.push({0.0, s});
  const double r = grid.resolution();
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[c]) continue;
    if (c == t) return d;
    const int x = c % w, y = c / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (grid.IsBlocked(nx, ny)) continue;
        if (dx != 0 && dy != 0 && (grid.IsBlocked(x + dx, y) || grid.IsBlocked(x, y + dy))) {
          continue;
        }
        const double nd = d + r * ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        const int n = grid.Index(nx, ny);
        if (nd < dist[n]) {
          dist[n] = nd;
          open.push({nd, n});
        }
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

/// Uniform random point whose inflated-ESDF value is at least `clearance`.
inline Vec2 RandomFreePoint(const StaticMap& map, std::mt19937_64& rng, double clearance) {
  const Vec2 lo = map.inflated.min_corner(), hi = map.inflated.max_corner();
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const Vec2 p(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
    if (map.esdf_inflated.Distance(p) >= clearance) return p;
  }
  return lo;
}

/// First time in [0, duration] (checked every `dt`) where the robot centre lies in a blocked
/// cell of the inflated grid (or outside it); -1 when none.
inline double FirstCollision(const OccupancyGrid& inflated, const std::function<Vec2(double)>& at,
                             double duration, double dt) {
  const int n = static_cast<int>(std::ceil(duration / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(duration, k * dt);
    if (inflated.IsBlockedWorld(at(t))) return t;
  }
  return -1.0;
}

}  // namespace stwp::testing
