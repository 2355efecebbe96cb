// The pair search's grid A*: optimal at heuristic weight 1 (against a brute-force Dijkstra),
// within the weight's factor above it, valid paths (free, adjacent, no cut corners, inside
// the window), every status, and reuse of one searcher across windows.
#include "stwp/backend/grid_astar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>

namespace stwp::backend {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

OccupancyGrid RandomGrid(std::uint32_t seed, int w, int h, double density) {
  OccupancyGrid g(w, h, 0.1, Vec2(-1.0, 2.0));
  std::mt19937 rng(seed);
  std::bernoulli_distribution blocked(density);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) g.set(x, y, blocked(rng) ? Cell::kOccupied : Cell::kFree);
  return g;
}

bool InWindow(const Vec2i& c, const Vec2i& lo, const Vec2i& hi) {
  return c.x() >= lo.x() && c.y() >= lo.y() && c.x() <= hi.x() && c.y() <= hi.y();
}

// Shortest 8-connected path cost inside the window, diagonals only past two free axis cells;
// infinity when unreachable.
double Dijkstra(const OccupancyGrid& g, Vec2i s, Vec2i t, Vec2i lo, Vec2i hi) {
  const int w = g.width();
  std::vector<double> dist(static_cast<size_t>(w) * g.height(),
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[s.y() * w + s.x()] = 0.0;
  open.push({0.0, s.y() * w + s.x()});
  while (!open.empty()) {
    const auto [d, idx] = open.top();
    open.pop();
    if (d > dist[idx]) continue;
    const int x = idx % w, y = idx / w;
    if (x == t.x() && y == t.y()) return d;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const Vec2i n(x + dx, y + dy);
        if (!InWindow(n, lo, hi) || g.IsBlocked(n.x(), n.y())) continue;
        if (dx != 0 && dy != 0 && (g.IsBlocked(x + dx, y) || g.IsBlocked(x, y + dy))) continue;
        const double nd = d + ((dx != 0 && dy != 0) ? kSqrt2 : 1.0);
        if (nd < dist[n.y() * w + n.x()]) {
          dist[n.y() * w + n.x()] = nd;
          open.push({nd, n.y() * w + n.x()});
        }
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

// Checks the path's validity and returns its cost (NaN when invalid).
double PathCost(const OccupancyGrid& g, const std::vector<Vec2>& path, Vec2i s, Vec2i t, Vec2i lo,
                Vec2i hi) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (path.empty() || g.WorldToCell(path.front()) != s || g.WorldToCell(path.back()) != t) {
    return nan;
  }
  double cost = 0.0;
  for (size_t k = 0; k < path.size(); ++k) {
    const Vec2i c = g.WorldToCell(path[k]);
    if (!InWindow(c, lo, hi) || g.IsBlocked(c.x(), c.y())) return nan;
    if (k == 0) continue;
    const Vec2i p = g.WorldToCell(path[k - 1]);
    const Vec2i d = c - p;
    if (std::abs(d.x()) > 1 || std::abs(d.y()) > 1 || d.isZero()) return nan;
    if (d.x() != 0 && d.y() != 0) {
      if (g.IsBlocked(p.x() + d.x(), p.y()) || g.IsBlocked(p.x(), p.y() + d.y())) return nan;
      cost += kSqrt2;
    } else {
      cost += 1.0;
    }
  }
  return cost;
}

Vec2i RandomFreeCell(const OccupancyGrid& g, Vec2i lo, Vec2i hi, std::mt19937* rng) {
  std::uniform_int_distribution<int> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  for (;;) {
    const Vec2i c(ux(*rng), uy(*rng));
    if (!g.IsBlocked(c.x(), c.y())) return c;
  }
}

TEST(GridAStar, OptimalAtWeightOneAndBoundedAboveIt) {
  int found = 0, unreachable = 0;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const OccupancyGrid g = RandomGrid(seed, 60, 45, 0.3);
    std::mt19937 rng(seed);
    // Windows of every kind: the whole grid, interior ones, ones touching the grid edge.
    const Vec2i lo(seed % 3 == 0 ? 0 : 5 + seed % 7, seed % 4 == 0 ? 0 : 3 + seed % 5);
    const Vec2i hi(seed % 5 == 0 ? 59 : 40 + seed % 9, seed % 2 == 0 ? 44 : 30 + seed % 6);
    const Vec2i s = RandomFreeCell(g, lo, hi, &rng), t = RandomFreeCell(g, lo, hi, &rng);
    const double best = Dijkstra(g, s, t, lo, hi);
    for (double weight : {1.0, 2.0, 5.0}) {
      GridAStar astar;
      const auto r = astar.Search(g, g.CellToWorld(s.x(), s.y()), g.CellToWorld(t.x(), t.y()), lo,
                                  hi, 1000000, weight);
      if (!std::isfinite(best)) {
        EXPECT_EQ(r.status, GridAStarStatus::kNoPath) << "seed " << seed;
        ++unreachable;
        continue;
      }
      ASSERT_EQ(r.status, GridAStarStatus::kFound) << "seed " << seed;
      const double cost = PathCost(g, r.path, s, t, lo, hi);
      ASSERT_TRUE(std::isfinite(cost)) << "invalid path, seed " << seed;
      if (weight == 1.0) {
        EXPECT_NEAR(cost, best, 1e-4) << "seed " << seed;
      } else {
        EXPECT_GE(cost, best - 1e-4);
        EXPECT_LE(cost, weight * best + 1e-4) << "seed " << seed << " weight " << weight;
      }
      ++found;
    }
  }
  EXPECT_GT(found, 60);       // the seeds exercise both outcomes
  EXPECT_GT(unreachable, 0);
}

TEST(GridAStar, OneSearcherAcrossWindowsEqualsFreshSearchers) {
  const OccupancyGrid g = RandomGrid(7, 80, 80, 0.25);
  std::mt19937 rng(3);
  GridAStar reused;
  for (int k = 0; k < 30; ++k) {
    const int a = k % 20, b = 79 - (k * 7) % 30;
    const Vec2i lo(a, a / 2), hi(b, b - 3);
    const Vec2i s = RandomFreeCell(g, lo, hi, &rng), t = RandomFreeCell(g, lo, hi, &rng);
    const Vec2 ws = g.CellToWorld(s.x(), s.y()), wt = g.CellToWorld(t.x(), t.y());
    GridAStar fresh;
    const auto r1 = reused.Search(g, ws, wt, lo, hi, 100000, 2.0);
    const auto r2 = fresh.Search(g, ws, wt, lo, hi, 100000, 2.0);
    EXPECT_EQ(r1.status, r2.status) << k;
    EXPECT_EQ(r1.expansions, r2.expansions) << k;
    ASSERT_EQ(r1.path.size(), r2.path.size()) << k;
    for (size_t i = 0; i < r1.path.size(); ++i) EXPECT_EQ(r1.path[i], r2.path[i]);
  }
}

TEST(GridAStar, Statuses) {
  OccupancyGrid g(20, 10, 0.1, Vec2::Zero());
  for (int y = 0; y < 10; ++y) g.set(10, y, Cell::kOccupied);  // a wall across the grid
  GridAStar astar;
  const Vec2i lo(0, 0), hi(19, 9);
  EXPECT_EQ(astar.Search(g, g.CellToWorld(2, 5), g.CellToWorld(15, 5), lo, hi, 1000).status,
            GridAStarStatus::kNoPath);
  EXPECT_EQ(astar.Search(g, g.CellToWorld(10, 5), g.CellToWorld(15, 5), lo, hi, 1000).status,
            GridAStarStatus::kInvalidStart);
  EXPECT_EQ(astar.Search(g, g.CellToWorld(2, 5), g.CellToWorld(10, 2), lo, hi, 1000).status,
            GridAStarStatus::kInvalidGoal);
  // Goal outside the window, start outside the grid.
  EXPECT_EQ(astar.Search(g, g.CellToWorld(2, 5), g.CellToWorld(8, 5), lo, Vec2i(6, 9), 1000).status,
            GridAStarStatus::kInvalidGoal);
  EXPECT_EQ(astar.Search(g, Vec2(-5.0, 0.5), g.CellToWorld(8, 5), lo, hi, 1000).status,
            GridAStarStatus::kInvalidStart);
  // A gap in the wall: found with enough budget, kBudget with too little.
  g.set(10, 9, Cell::kFree);
  const auto ok = astar.Search(g, g.CellToWorld(2, 1), g.CellToWorld(15, 1), lo, hi, 1000);
  ASSERT_EQ(ok.status, GridAStarStatus::kFound);
  bool through_gap = false;
  for (const Vec2& p : ok.path) through_gap |= g.WorldToCell(p) == Vec2i(10, 9);
  EXPECT_TRUE(through_gap);
  const auto tight = astar.Search(g, g.CellToWorld(2, 1), g.CellToWorld(15, 1), lo, hi, 5);
  EXPECT_EQ(tight.status, GridAStarStatus::kBudget);
  EXPECT_EQ(tight.expansions, 5);
  EXPECT_TRUE(tight.path.empty());
  // Diagonal corner cutting is not allowed: a diagonal pair of blocked cells seals a gap.
  OccupancyGrid d(3, 3, 0.1, Vec2::Zero());
  d.set(1, 0, Cell::kOccupied);
  d.set(0, 1, Cell::kOccupied);
  EXPECT_EQ(astar.Search(d, d.CellToWorld(0, 0), d.CellToWorld(2, 2), Vec2i(0, 0), Vec2i(2, 2), 100)
                .status,
            GridAStarStatus::kNoPath);
}

}  // namespace
}  // namespace stwp::backend
