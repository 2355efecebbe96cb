// The grid searches' building blocks: GridOpenList pops in (key, insertion order) order,
// GridPathSearch reused over many searches returns what a fresh search returns, and its paths
// are as short as the independent distance field says.
#include "stwp/core/grid_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>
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
      const GridPathSearch::LowerBound exact = [&](int ix, int iy) {
        const double d = field.At(g->CellToWorld(ix, iy), 0.0);
        return std::isfinite(d) ? d / g->resolution() - 1e-6 : 0.0;
      };
      for (int k = 0; k < 10; ++k) {
        const Vec2 start = RandomPoint(*g, &rng);
        const GridPathResult plain = FindGridPath(*g, start, goal);
        const GridPathResult with_field =
            guided.Find(*g, start, goal, Budget(), exact, 1.0, compared > 0);
        const GridPathResult heavy =
            weighted.Find(*g, start, goal, Budget(), GridPathSearch::LowerBound(), 1.5, compared > 0);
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

}  // namespace
}  // namespace stwp
