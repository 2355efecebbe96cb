#pragma once
// Worlds and reference checks shared by the global planner tests: map1 loading, generated
// mazes and corridors, a reference 8-connected Dijkstra and dense collision checks.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <random>
#include <utility>
#include <sstream>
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

/// The passages of a perfect maze of cols x rows cells (seeded recursive backtracker, random
/// stream `label`), in carving order: pairs (cell, neighbour) of indices y * cols + x.
inline std::vector<std::pair<int, int>> MazeTree(std::uint64_t seed, int cols, int rows,
                                                 const char* label) {
  std::vector<std::pair<int, int>> passages;
  std::vector<char> seen(static_cast<std::size_t>(cols) * rows, 0);
  std::mt19937_64 rng = MakeRng(seed, 0, label);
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
    passages.push_back({c, next});
    seen[next] = 1;
    stack.push_back(next);
  }
  return passages;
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
  std::vector<char> east(cols * rows, 1), north(cols * rows, 1);
  for (const auto& [c, next] : MazeTree(seed, cols, rows, "maze")) {
    if (next == c + 1) east[c] = 0;
    if (next == c - 1) east[next] = 0;
    if (next == c + cols) north[c] = 0;
    if (next == c - cols) north[next] = 0;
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

/// A perfect maze in MovingAI text form (`type octile` ...): (2 cols + 1) x (2 rows + 1)
/// characters, corridors one character wide ('.'), walls '@'. Seeded recursive backtracker.
inline std::string MovingAiMazeText(std::uint64_t seed, int cols, int rows) {
  const int w = 2 * cols + 1, h = 2 * rows + 1;
  std::vector<std::string> rows_text(h, std::string(w, '@'));
  rows_text[1][1] = '.';
  for (const auto& [c, m] : MazeTree(seed, cols, rows, "movingai-maze")) {
    const int x = c % cols, y = c / cols, mx = m % cols, my = m / cols;
    rows_text[1 + y + my][1 + x + mx] = '.';  // the wall between c and m
    rows_text[1 + 2 * my][1 + 2 * mx] = '.';
  }
  std::string text = "type octile\nheight " + std::to_string(h) + "\nwidth " +
                     std::to_string(w) + "\nmap\n";
  for (const std::string& r : rows_text) text += r + "\n";
  return text;
}

/// A room map in MovingAI text form: rooms_x x rooms_y square rooms of `room` free cells,
/// one-cell walls ('T'), and one-cell doors: those of a seeded spanning tree (so every free
/// cell is connected) plus each other wall with probability 1/3, at a random place.
inline std::string MovingAiRoomsText(std::uint64_t seed, int rooms_x, int rooms_y, int room) {
  const int w = rooms_x * (room + 1) + 1, h = rooms_y * (room + 1) + 1;
  std::vector<std::string> rows_text(h, std::string(w, 'T'));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x % (room + 1) != 0 && y % (room + 1) != 0) rows_text[y][x] = '.';
    }
  }
  // The tree is the maze of the rooms; its passages become doors.
  const std::string maze = MovingAiMazeText(seed, rooms_x, rooms_y);
  std::vector<std::string> maze_rows;
  {
    std::istringstream in(maze);
    std::string line;
    for (int i = 0; i < 4; ++i) std::getline(in, line);
    while (std::getline(in, line)) maze_rows.push_back(line);
  }
  std::mt19937_64 rng = MakeRng(seed, 1, "movingai-rooms");
  for (int ry = 0; ry < rooms_y; ++ry) {
    for (int rx = 0; rx < rooms_x; ++rx) {
      if (rx + 1 < rooms_x) {  // wall to the east
        const bool tree = maze_rows[1 + 2 * ry][2 + 2 * rx] == '.';
        if (tree || UniformIndex(rng, 3) == 0) {
          const int x = (rx + 1) * (room + 1), y = ry * (room + 1) + 1 + UniformIndex(rng, room);
          rows_text[y][x] = '.';
        }
      }
      if (ry + 1 < rooms_y) {  // wall to the south (file rows grow downwards)
        const bool tree = maze_rows[2 + 2 * ry][1 + 2 * rx] == '.';
        if (tree || UniformIndex(rng, 3) == 0) {
          const int y = (ry + 1) * (room + 1), x = rx * (room + 1) + 1 + UniformIndex(rng, room);
          rows_text[y][x] = '.';
        }
      }
    }
  }
  std::string text = "type octile\nheight " + std::to_string(h) + "\nwidth " +
                     std::to_string(w) + "\nmap\n";
  for (const std::string& r : rows_text) text += r + "\n";
  return text;
}

/// A MovingAI text map with every character repeated k x k times.
inline std::string Painted(const std::string& text, int k) {
  std::istringstream in(text);
  std::string line, type, map;
  std::getline(in, type);
  std::vector<std::string> rows;
  int h = 0, w = 0;
  {
    std::getline(in, line);
    h = std::stoi(line.substr(7));
    std::getline(in, line);
    w = std::stoi(line.substr(6));
    std::getline(in, map);
  }
  std::string out = type + "\nheight " + std::to_string(h * k) + "\nwidth " +
                    std::to_string(w * k) + "\nmap\n";
  while (std::getline(in, line)) {
    std::string wide;
    for (char c : line) wide += std::string(k, c);
    for (int i = 0; i < k; ++i) out += wide + "\n";
  }
  return out;
}

/// Writes `text` to a file named `name` in the system's temporary directory (never the
/// working directory: a test run from the source tree must not write into it); returns its path.
inline std::string WriteTextFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("stwp_" + name)).string();
  std::ofstream out(path);
  out << text;
  return path;
}

/// Distance from p to the union of the blocked squares of `grid` and its outside (0 inside
/// either), by brute force over every cell within `within` of p; min(distance, within). The
/// reference for exact disc-clearance checks.
inline double BruteForceSquareDistance(const OccupancyGrid& grid, const Vec2& p,
                                       double within = std::numeric_limits<double>::infinity()) {
  const Vec2 lo = grid.min_corner(), hi = grid.max_corner();
  if (!(p.x() >= lo.x() && p.y() >= lo.y() && p.x() < hi.x() && p.y() < hi.y())) return 0.0;
  double best = std::min({within, p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
  const double res = grid.resolution();
  const Vec2i a = grid.WorldToCell(p - Vec2::Constant(std::min(best, 1e6)));
  const Vec2i b = grid.WorldToCell(p + Vec2::Constant(std::min(best, 1e6)));
  for (int iy = std::max(0, a.y()); iy <= std::min(grid.height() - 1, b.y()); ++iy) {
    const double y0 = lo.y() + iy * res;
    const double dy = std::max({0.0, y0 - p.y(), p.y() - (y0 + res)});
    for (int ix = std::max(0, a.x()); ix <= std::min(grid.width() - 1, b.x()); ++ix) {
      if (!grid.IsBlocked(ix, iy)) continue;
      const double x0 = lo.x() + ix * res;
      const double dx = std::max({0.0, x0 - p.x(), p.x() - (x0 + res)});
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best;
}

/// Centres of the free cells of `grid`.
inline std::vector<Vec2> FreeCellCentres(const OccupancyGrid& grid) {
  std::vector<Vec2> out;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (!grid.IsBlocked(ix, iy)) out.push_back(grid.CellToWorld(ix, iy));
    }
  }
  return out;
}

}  // namespace stwp::testing
