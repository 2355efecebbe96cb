// The grid searches' building blocks: GridOpenList pops in (key, insertion order) order,
// GridPathSearch reused over many searches returns what a fresh search returns, and its paths
// are as short as the independent distance field says; the window search (the back-end's
// collision-pair detours) stays in its window, is optimal at weight 1 and within the weight's
// factor above it (against a brute-force Dijkstra), equals the search on the cropped grid,
// keeps its budget and reports every status.
#include "stwp/core/grid_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "stwp/core/random.hpp"
#include "stwp/sim/office_map.hpp"

namespace stwp {
namespace {

// Reference order: a binary heap on (key, insertion counter).
using RefEntry = std::tuple<double, long, int>;
using RefQueue = std::priority_queue<RefEntry, std::vector<RefEntry>, std::greater<RefEntry>>;

TEST(GridOpenListTest, PopsSmallestKeyThenEarliestPushed) {
  std::mt19937_64 rng = MakeRng(3, 0, "open_list");
  GridOpenList open;
  for (int round = 0; round < 3; ++round) {
    RefQueue ref;
    long counter = 0;
    int item = 0;
    // Keys of the form a + b sqrt(2) from a small range, so most of them repeat, pushed and
    // popped interleaved; some rounds are cleared half way to test clear().
    for (int step = 0; step < 20000; ++step) {
      if (ref.empty() || UniformReal(rng, 0.0, 1.0) < 0.55) {
        const double key = static_cast<double>(UniformIndex(rng, 30)) +
                           std::sqrt(2.0) * static_cast<double>(UniformIndex(rng, 20));
        open.push(key, item);
        ref.emplace(key, counter++, item);
        ++item;
      } else {
        ASSERT_FALSE(open.empty());
        double key = std::numeric_limits<double>::quiet_NaN();
        const int got = open.pop(&key);
        const auto [ref_key, order, ref_item] = ref.top();
        (void)order;
        ref.pop();
        ASSERT_EQ(got, ref_item) << "step " << step;
        ASSERT_EQ(key, ref_key) << "step " << step;
      }
      if (round == 1 && step == 10000) {
        open.clear();
        ref = RefQueue();
      }
    }
    while (!ref.empty()) {
      ASSERT_FALSE(open.empty());
      double key = 0.0;
      ASSERT_EQ(open.pop(&key), std::get<2>(ref.top()));
      ref.pop();
    }
    EXPECT_TRUE(open.empty());
  }
}

TEST(GridOpenListTest, ZeroKeysOfEitherSignAreOneKey) {
  GridOpenList open;
  open.push(0.0, 1);
  open.push(-0.0, 2);
  open.push(0.0, 3);
  double key = 1.0;
  EXPECT_EQ(open.pop(&key), 1);
  EXPECT_EQ(open.pop(&key), 2);
  EXPECT_EQ(open.pop(&key), 3);
  EXPECT_EQ(key, 0.0);
  EXPECT_TRUE(open.empty());
}

// Random grids with a fraction of blocked cells.
OccupancyGrid RandomGrid(int width, int height, double blocked, std::mt19937_64* rng) {
  OccupancyGrid g(width, height, 0.1, Vec2(0.0, 0.0));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (UniformReal(*rng, 0.0, 1.0) < blocked) g.set(x, y, Cell::kOccupied);
    }
  }
  return g;
}

Vec2 RandomPoint(const OccupancyGrid& g, std::mt19937_64* rng) {
  return Vec2(UniformReal(*rng, g.min_corner().x(), g.max_corner().x()),
              UniformReal(*rng, g.min_corner().y(), g.max_corner().y()));
}

TEST(GridPathSearchTest, ReusedSearchMatchesAFreshOne) {
  std::mt19937_64 rng = MakeRng(5, 0, "grid_path_search");
  std::vector<OccupancyGrid> grids;
  grids.push_back(MakeOfficeMap().Inflated(0.3));
  grids.push_back(RandomGrid(80, 60, 0.2, &rng));
  grids.push_back(RandomGrid(80, 60, 0.3, &rng));  // same size: the stamps must separate
  grids.push_back(RandomGrid(37, 91, 0.1, &rng));
  GridPathSearch search;
  int found = 0, timeouts = 0;
  for (int q = 0; q < 200; ++q) {
    const OccupancyGrid& g = grids[static_cast<std::size_t>(q) % grids.size()];
    const Vec2 a = RandomPoint(g, &rng), b = RandomPoint(g, &rng);
    // Every fourth search stops early, leaving half-searched state behind.
    const Budget budget(std::numeric_limits<double>::infinity(), q % 4 == 3 ? 50 : 10000000);
    const GridPathResult reused = search.Find(g, a, b, budget);
    const GridPathResult fresh = FindGridPath(g, a, b, budget);
    ASSERT_EQ(reused.status, fresh.status) << "query " << q;
    EXPECT_EQ(reused.cells, fresh.cells) << "query " << q;
    EXPECT_EQ(reused.points, fresh.points) << "query " << q;
    EXPECT_EQ(reused.expansions, fresh.expansions) << "query " << q;
    EXPECT_EQ(reused.length, fresh.length) << "query " << q;
    found += reused.ok();
    timeouts += reused.status == GridPathStatus::kTimeout;
  }
  // The queries exercise both outcomes.
  EXPECT_GT(found, 20);
  EXPECT_GT(timeouts, 5) << found << " found";
}

TEST(GridPathSearchTest, PathsAreAsShortAsTheDistanceField) {
  // The distance field is an independent Dijkstra over the same moves: from a goal at a cell
  // centre, its value at the start cell's centre is the shortest path length.
  std::mt19937_64 rng = MakeRng(6, 0, "grid_path_length");
  const OccupancyGrid office = MakeOfficeMap().Inflated(0.3);
  const OccupancyGrid random = RandomGrid(60, 60, 0.15, &rng);
  GridPathSearch search;
  int compared = 0;
  for (const OccupancyGrid* g : {&office, &random}) {
    for (int q = 0; q < 6; ++q) {
      const Vec2i gc = g->WorldToCell(RandomPoint(*g, &rng));
      if (g->IsBlocked(gc.x(), gc.y())) continue;
      const Vec2 goal = g->CellToWorld(gc.x(), gc.y());
      const GridDistanceField field(*g, goal, 0.0);
      for (int k = 0; k < 10; ++k) {
        const Vec2 start = RandomPoint(*g, &rng);
        const GridPathResult r = search.Find(*g, start, goal);
        const Vec2i sc = g->WorldToCell(start);
        const Vec2 centre = g->CellToWorld(sc.x(), sc.y());
        if (!r.ok()) {
          EXPECT_FALSE(std::isfinite(field.At(centre, 0.0)) && !g->IsBlocked(sc.x(), sc.y()));
          continue;
        }
        double cells_length = 0.0;
        for (std::size_t i = 1; i < r.cells.size(); ++i) {
          cells_length += (r.cells[i] - r.cells[i - 1]).cast<double>().norm();
        }
        EXPECT_NEAR(cells_length * g->resolution(), field.At(centre, 0.0), 1e-4);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 30);
}

// Find with a lower bound and a weight: with the exact distance field as the bound the path
// is a shortest one and the search expands far fewer cells than plain octile A*; with weight w
// and the octile bound alone it is at most w times the shortest. The padded grid kept with
// same_grid gives the same answers as a fresh copy.
TEST(GridPathSearchTest, GuidedAndWeightedSearchKeepTheirBounds) {
  std::mt19937_64 rng = MakeRng(7, 0, "grid_path_guided");
  const OccupancyGrid office = MakeOfficeMap().Inflated(0.3);
  const OccupancyGrid random = RandomGrid(70, 50, 0.2, &rng);
  int compared = 0;
  std::int64_t guided_expansions = 0, plain_expansions = 0;
  for (const OccupancyGrid* g : {&office, &random}) {
    GridPathSearch guided, weighted;
    for (int q = 0; q < 8; ++q) {
      const Vec2i gc = g->WorldToCell(RandomPoint(*g, &rng));
      if (g->IsBlocked(gc.x(), gc.y())) continue;
      const Vec2 goal = g->CellToWorld(gc.x(), gc.y());
      const GridDistanceField field(*g, goal, 0.0);
      GridSearchOptions guided_options, weighted_options;
      guided_options.lower_bound = [&](int ix, int iy) {
        const double d = field.At(g->CellToWorld(ix, iy), 0.0);
        return std::isfinite(d) ? d / g->resolution() - 1e-6 : 0.0;
      };
      weighted_options.heuristic_weight = 1.5;
      for (int k = 0; k < 10; ++k) {
        const Vec2 start = RandomPoint(*g, &rng);
        guided_options.same_grid = weighted_options.same_grid = compared > 0;
        const GridPathResult plain = FindGridPath(*g, start, goal);
        const GridPathResult with_field =
            guided.Find(*g, start, goal, Budget(), guided_options);
        const GridPathResult heavy = weighted.Find(*g, start, goal, Budget(), weighted_options);
        ASSERT_EQ(with_field.status, plain.status);
        ASSERT_EQ(heavy.status, plain.status);
        if (!plain.ok()) continue;
        auto cells_length = [&](const GridPathResult& r) {
          double length = 0.0;
          for (std::size_t i = 1; i < r.cells.size(); ++i) {
            length += (r.cells[i] - r.cells[i - 1]).cast<double>().norm();
          }
          return length;
        };
        EXPECT_NEAR(cells_length(with_field), cells_length(plain), 1e-9);
        guided_expansions += with_field.expansions;
        plain_expansions += plain.expansions;
        EXPECT_LE(cells_length(heavy), 1.5 * cells_length(plain) + 1e-9);
        EXPECT_GE(cells_length(heavy), cells_length(plain) - 1e-9);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 30);
  // The exact bound leaves only ties to explore: far fewer cells overall (single queries may
  // differ by a cell or two in either direction through the order of ties).
  EXPECT_LT(2 * guided_expansions, plain_expansions);
}

// ---- The window search (CollisionPairBuilder's detours) ----

constexpr double kSqrt2 = 1.4142135623730951;

bool InWindow(const Vec2i& c, const Vec2i& lo, const Vec2i& hi) {
  return c.x() >= lo.x() && c.y() >= lo.y() && c.x() <= hi.x() && c.y() <= hi.y();
}

GridSearchOptions Window(const Vec2i& lo, const Vec2i& hi, double weight = 1.0) {
  GridSearchOptions o;
  o.window_lo = lo;
  o.window_hi = hi;
  o.heuristic_weight = weight;
  return o;
}

Budget Expansions(std::int64_t n) { return Budget(std::numeric_limits<double>::infinity(), n); }

// Brute force: the shortest 8-connected path length [cells] inside the window (clipped to the
// grid), diagonals only past two free axis cells; infinity when unreachable.
double WindowDijkstra(const OccupancyGrid& g, Vec2i s, Vec2i t, Vec2i lo, Vec2i hi) {
  const int w = g.width();
  std::vector<double> dist(static_cast<std::size_t>(w) * g.height(),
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

// The length [cells] of a result's cells after checking them: from s to t, free, inside the
// window, one move apart, no cut corner; NaN when any check fails.
double CheckedCellsLength(const OccupancyGrid& g, const std::vector<Vec2i>& cells, Vec2i s,
                          Vec2i t, Vec2i lo, Vec2i hi) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (cells.empty() || cells.front() != s || cells.back() != t) return nan;
  double length = 0.0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const Vec2i c = cells[k];
    if (!InWindow(c, lo, hi) || g.IsBlocked(c.x(), c.y())) return nan;
    if (k == 0) continue;
    const Vec2i p = cells[k - 1];
    const Vec2i d = c - p;
    if (std::abs(d.x()) > 1 || std::abs(d.y()) > 1 || d.isZero()) return nan;
    if (d.x() != 0 && d.y() != 0) {
      if (g.IsBlocked(p.x() + d.x(), p.y()) || g.IsBlocked(p.x(), p.y() + d.y())) return nan;
      length += kSqrt2;
    } else {
      length += 1.0;
    }
  }
  return length;
}

Vec2i RandomFreeCell(const OccupancyGrid& g, Vec2i lo, Vec2i hi, std::mt19937_64* rng) {
  for (;;) {
    const Vec2i c(lo.x() + static_cast<int>(UniformIndex(*rng, hi.x() - lo.x() + 1)),
                  lo.y() + static_cast<int>(UniformIndex(*rng, hi.y() - lo.y() + 1)));
    if (!g.IsBlocked(c.x(), c.y())) return c;
  }
}

TEST(GridPathWindowTest, OptimalAtWeightOneAndWithinTheWeightAboveIt) {
  std::mt19937_64 rng = MakeRng(8, 0, "grid_path_window");
  int found = 0, unreachable = 0;
  GridPathSearch search;  // one object across grids, windows and weights
  for (int q = 1; q <= 40; ++q) {
    const OccupancyGrid g = RandomGrid(60, 45, 0.3, &rng);
    // Windows of every kind: the whole grid, interior ones, ones touching or crossing the edge.
    const Vec2i lo(q % 3 == 0 ? (q % 2 == 0 ? -4 : 0) : 5 + q % 7, q % 4 == 0 ? 0 : 3 + q % 5);
    const Vec2i hi(q % 5 == 0 ? 70 : 40 + q % 9, q % 2 == 0 ? 44 : 30 + q % 6);
    const Vec2i clo = lo.cwiseMax(Vec2i(0, 0)), chi = hi.cwiseMin(Vec2i(59, 44));
    const Vec2i s = RandomFreeCell(g, clo, chi, &rng), t = RandomFreeCell(g, clo, chi, &rng);
    const double best = WindowDijkstra(g, s, t, clo, chi);
    for (double weight : {1.0, 2.0, 5.0}) {
      const GridPathResult r = search.Find(g, g.CellToWorld(s.x(), s.y()),
                                           g.CellToWorld(t.x(), t.y()), Budget(),
                                           Window(lo, hi, weight));
      if (!std::isfinite(best)) {
        EXPECT_EQ(r.status, GridPathStatus::kNoPath) << "query " << q;
        ++unreachable;
        continue;
      }
      ASSERT_TRUE(r.ok()) << "query " << q << ": " << r.message;
      const double length = CheckedCellsLength(g, r.cells, s, t, clo, chi);
      ASSERT_TRUE(std::isfinite(length)) << "invalid path, query " << q;
      EXPECT_NEAR(r.length, length * g.resolution(), 1e-9) << "query " << q;
      if (weight == 1.0) {
        EXPECT_NEAR(length, best, 1e-9) << "query " << q;
      } else {
        EXPECT_GE(length, best - 1e-9);
        EXPECT_LE(length, weight * best + 1e-9) << "query " << q << " weight " << weight;
      }
      ++found;
    }
  }
  EXPECT_GT(found, 60);  // the queries exercise both outcomes
  EXPECT_GT(unreachable, 0);
}

// The window search is the search on a grid cropped to the window: the same cells (shifted),
// the same expansions, so the window changes nothing but what is searched.
TEST(GridPathWindowTest, EqualsTheSearchOnTheCroppedGrid) {
  std::mt19937_64 rng = MakeRng(9, 0, "grid_path_crop");
  const OccupancyGrid g = RandomGrid(90, 70, 0.25, &rng);
  GridPathSearch windowed;
  int found = 0;
  for (int q = 0; q < 30; ++q) {
    const int a = q % 20, b = 89 - (q * 7) % 30;
    const Vec2i lo(a, a / 2), hi(b, b - 25);
    OccupancyGrid crop(hi.x() - lo.x() + 1, hi.y() - lo.y() + 1, g.resolution(),
                       g.CellToWorld(lo.x(), lo.y()) - Vec2::Constant(0.5 * g.resolution()));
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) crop.set(x - lo.x(), y - lo.y(), g.at(x, y));
    }
    const Vec2i s = RandomFreeCell(g, lo, hi, &rng), t = RandomFreeCell(g, lo, hi, &rng);
    const Vec2 ws = g.CellToWorld(s.x(), s.y()), wt = g.CellToWorld(t.x(), t.y());
    GridSearchOptions options = Window(lo, hi, q % 2 == 0 ? 1.0 : 2.0);
    const GridPathResult r = windowed.Find(g, ws, wt, Budget(), options);
    GridPathSearch fresh;
    GridSearchOptions whole;
    whole.heuristic_weight = options.heuristic_weight;
    const GridPathResult c = fresh.Find(crop, ws, wt, Budget(), whole);
    ASSERT_EQ(r.status, c.status) << "query " << q;
    EXPECT_EQ(r.expansions, c.expansions) << "query " << q;
    ASSERT_EQ(r.cells.size(), c.cells.size()) << "query " << q;
    for (std::size_t i = 0; i < r.cells.size(); ++i) EXPECT_EQ(r.cells[i], c.cells[i] + lo);
    // Kept padded copy: the same window again with same_grid.
    options.same_grid = true;
    const GridPathResult again = windowed.Find(g, ws, wt, Budget(), options);
    EXPECT_EQ(again.cells, r.cells);
    EXPECT_EQ(again.expansions, r.expansions);
    found += r.ok();
  }
  EXPECT_GT(found, 10);
}

TEST(GridPathWindowTest, StatusesBudgetAndCorners) {
  OccupancyGrid g(20, 10, 0.1, Vec2::Zero());
  for (int y = 0; y < 10; ++y) g.set(10, y, Cell::kOccupied);  // a wall across the grid
  GridPathSearch search;
  const GridSearchOptions all = Window(Vec2i(0, 0), Vec2i(19, 9));
  const Budget budget = Expansions(1000);
  EXPECT_EQ(search.Find(g, g.CellToWorld(2, 5), g.CellToWorld(15, 5), budget, all).status,
            GridPathStatus::kNoPath);
  EXPECT_EQ(search.Find(g, g.CellToWorld(10, 5), g.CellToWorld(15, 5), budget, all).status,
            GridPathStatus::kInvalidStart);
  EXPECT_EQ(search.Find(g, g.CellToWorld(2, 5), g.CellToWorld(10, 2), budget, all).status,
            GridPathStatus::kInvalidGoal);
  // Goal outside the window, start outside the grid, start not finite.
  const GridPathResult outside = search.Find(g, g.CellToWorld(2, 5), g.CellToWorld(8, 5), budget,
                                             Window(Vec2i(0, 0), Vec2i(6, 9)));
  EXPECT_EQ(outside.status, GridPathStatus::kInvalidGoal);
  EXPECT_NE(outside.message.find("search window"), std::string::npos) << outside.message;
  EXPECT_EQ(search.Find(g, Vec2(-5.0, 0.5), g.CellToWorld(8, 5), budget, all).status,
            GridPathStatus::kInvalidStart);
  EXPECT_EQ(search.Find(g, Vec2(std::nan(""), 0.5), g.CellToWorld(8, 5), budget, all).status,
            GridPathStatus::kInvalidStart);
  // A window entirely outside the grid holds no start.
  EXPECT_EQ(search.Find(g, g.CellToWorld(2, 5), g.CellToWorld(8, 5), budget,
                        Window(Vec2i(30, 0), Vec2i(40, 9)))
                .status,
            GridPathStatus::kInvalidStart);
  // A gap in the wall: found with enough budget, kTimeout with too little.
  g.set(10, 9, Cell::kFree);
  const GridPathResult ok = search.Find(g, g.CellToWorld(2, 1), g.CellToWorld(15, 1), budget, all);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_NE(std::find(ok.cells.begin(), ok.cells.end(), Vec2i(10, 9)), ok.cells.end());
  const GridPathResult tight =
      search.Find(g, g.CellToWorld(2, 1), g.CellToWorld(15, 1), Expansions(5), all);
  EXPECT_EQ(tight.status, GridPathStatus::kTimeout);
  EXPECT_EQ(tight.expansions, 5);
  EXPECT_TRUE(tight.cells.empty());
  EXPECT_NE(tight.message.find("5 expansions"), std::string::npos) << tight.message;
  // The gap is outside a window that stops at row 8: no path there.
  EXPECT_EQ(search.Find(g, g.CellToWorld(2, 1), g.CellToWorld(15, 1), budget,
                        Window(Vec2i(0, 0), Vec2i(19, 8)))
                .status,
            GridPathStatus::kNoPath);
  // Diagonal corner cutting is not allowed: a diagonal pair of blocked cells seals a gap.
  OccupancyGrid d(3, 3, 0.1, Vec2::Zero());
  d.set(1, 0, Cell::kOccupied);
  d.set(0, 1, Cell::kOccupied);
  EXPECT_EQ(search.Find(d, d.CellToWorld(0, 0), d.CellToWorld(2, 2), Expansions(100),
                        Window(Vec2i(0, 0), Vec2i(2, 2)))
                .status,
            GridPathStatus::kNoPath);
}

TEST(GridPathWindowTest, InvalidOptionsAreATypedStatus) {
  const OccupancyGrid g(10, 10, 0.1, Vec2::Zero());
  GridPathSearch search;
  for (double weight : {0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    GridSearchOptions o;
    o.heuristic_weight = weight;
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    EXPECT_NE(error.find("GridSearchOptions::heuristic_weight"), std::string::npos) << error;
    const GridPathResult r = search.Find(g, Vec2(0.05, 0.05), Vec2(0.85, 0.85), Budget(), o);
    EXPECT_EQ(r.status, GridPathStatus::kInvalidOptions);
    EXPECT_EQ(r.message, error);
  }
  const GridSearchOptions crossed = Window(Vec2i(5, 0), Vec2i(4, 9));
  std::string error;
  EXPECT_FALSE(crossed.IsValid(&error));
  EXPECT_NE(error.find("GridSearchOptions::window_hi"), std::string::npos) << error;
  EXPECT_EQ(search.Find(g, Vec2(0.05, 0.05), Vec2(0.85, 0.85), Budget(), crossed).status,
            GridPathStatus::kInvalidOptions);
  EXPECT_TRUE(GridSearchOptions().IsValid(&error));
}

}  // namespace
}  // namespace stwp
