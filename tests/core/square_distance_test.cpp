// StaticMap::SquareDistance, DiscClear, DiscFree and the O(1) bounds against a brute-force
// distance to every blocked square (and to the outside of the grid), at resolutions from
// 0.01 m to 2 m per cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp {
namespace {

// Distance from p to the union of the blocked squares and the outside of the grid.
double BruteForce(const OccupancyGrid& g, const Vec2& p) {
  const Vec2 lo = g.min_corner(), hi = g.max_corner();
  if (!(p.x() >= lo.x() && p.y() >= lo.y() && p.x() < hi.x() && p.y() < hi.y())) return 0.0;
  double best = std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
  const double res = g.resolution();
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      if (!g.IsBlocked(ix, iy)) continue;
      const double x0 = lo.x() + ix * res, y0 = lo.y() + iy * res;
      const double dx = std::max({0.0, x0 - p.x(), p.x() - (x0 + res)});
      const double dy = std::max({0.0, y0 - p.y(), p.y() - (y0 + res)});
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best;
}

// Random blocks, a few single cells and an unknown patch, at resolution res.
OccupancyGrid RandomGrid(double res, std::uint64_t seed) {
  std::mt19937_64 rng = MakeRng(seed, 0, "square-distance");
  const int w = 36, h = 28;
  OccupancyGrid g(w, h, res, Vec2(UniformReal(rng, -3.0, 3.0), UniformReal(rng, -3.0, 3.0)));
  for (int k = 0; k < 12; ++k) {
    const int x = static_cast<int>(UniformIndex(rng, w)), y = static_cast<int>(UniformIndex(rng, h));
    const int bw = 1 + static_cast<int>(UniformIndex(rng, 5)), bh = 1 + static_cast<int>(UniformIndex(rng, 5));
    for (int iy = y; iy < std::min(h, y + bh); ++iy) {
      for (int ix = x; ix < std::min(w, x + bw); ++ix) g.set(ix, iy, Cell::kOccupied);
    }
  }
  g.set(static_cast<int>(UniformIndex(rng, w)), static_cast<int>(UniformIndex(rng, h)),
        Cell::kUnknown);
  return g;
}

class SquareDistanceAt : public ::testing::TestWithParam<double> {};

TEST_P(SquareDistanceAt, MatchesBruteForce) {
  const double res = GetParam();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto map = StaticMap::Build(RandomGrid(res, seed), 0.3);
    const OccupancyGrid& g = map->raw;
    std::mt19937_64 rng = MakeRng(seed, 1, "points");
    const Vec2 lo = g.min_corner() - Vec2::Constant(res), hi = g.max_corner() + Vec2::Constant(res);
    int exact_checked = 0, near_corner = 0;
    for (int k = 0; k < 3000; ++k) {
      Vec2 p(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
      if (k % 3 == 0) {  // close to a cell corner, where the cell-centre ESDF is worst
        const Vec2i c = g.WorldToCell(p);
        p = g.min_corner() + res * Vec2(c.x(), c.y()) +
            Vec2(UniformReal(rng, -0.02, 0.02), UniformReal(rng, -0.02, 0.02)) * res;
        ++near_corner;
      }
      const double truth = BruteForce(g, p);
      EXPECT_LE(map->SquareDistanceLowerBound(p), truth + 1e-9) << "p = " << p.transpose();
      EXPECT_GE(map->SquareDistanceUpperBound(p), truth - 1e-9) << "p = " << p.transpose();
      for (double cutoff : {0.3, 0.35, 0.3 + 0.5 * res, 2.0 * res, 0.05}) {
        const double d = map->SquareDistance(p, cutoff);
        if (truth < cutoff) {
          ASSERT_NEAR(d, truth, 1e-9) << "res " << res << " p = " << p.transpose();
          ++exact_checked;
        } else {
          ASSERT_GE(d, cutoff) << "res " << res << " p = " << p.transpose();
          ASSERT_LE(d, truth + 1e-9);
        }
      }
      for (double margin : {0.0, 0.05}) {
        EXPECT_EQ(map->DiscFree(p, margin), truth >= 0.3 + margin) << p.transpose();
      }
      for (double radius : {0.5 * res, 1.5 * res, 0.35}) {
        EXPECT_EQ(map->DiscClear(p, radius), truth >= radius) << p.transpose();
      }
    }
    EXPECT_GT(exact_checked, 100);
    // Without the boundary index the queries scan every cell: the same answers.
    StaticMap plain = *map;
    plain.boundary_row_start.clear();
    plain.boundary_x.clear();
    std::mt19937_64 again = MakeRng(seed, 2, "points");
    for (int k = 0; k < 300; ++k) {
      const Vec2 p(UniformReal(again, lo.x(), hi.x()), UniformReal(again, lo.y(), hi.y()));
      EXPECT_EQ(plain.SquareDistance(p, 0.4), map->SquareDistance(p, 0.4));
      EXPECT_EQ(plain.DiscClear(p, 0.35), map->DiscClear(p, 0.35));
    }
    EXPECT_GT(near_corner, 100);
  }
}

INSTANTIATE_TEST_SUITE_P(Resolutions, SquareDistanceAt,
                         ::testing::Values(0.01, 0.05, 0.2, 1.0, 2.0));

TEST(SquareDistance, CellCentreEsdfIsNotExactAtCoarseCells) {
  // Why the exact query exists: at 1 m cells the bilinear raw ESDF near the corner of a lone
  // blocked cell says the robot disc is clear while it overlaps the square.
  OccupancyGrid g(9, 9, 1.0, Vec2::Zero());
  g.set(4, 4, Cell::kOccupied);
  const auto map = StaticMap::Build(g, 0.3);
  const Vec2 corner_nearby(5.1, 5.1);  // 0.14 m from the square's corner (5, 5)
  EXPECT_GT(map->esdf.Distance(corner_nearby), 0.3);
  EXPECT_NEAR(map->SquareDistance(corner_nearby, 1.0), std::hypot(0.1, 0.1), 1e-12);
  EXPECT_FALSE(map->DiscFree(corner_nearby));
  EXPECT_EQ(map->SquareDistance(Vec2(4.5, 4.5), 1.0), 0.0);    // inside the square
  EXPECT_EQ(map->SquareDistance(Vec2(-0.1, 4.5), 1.0), 0.0);   // outside the grid
  EXPECT_EQ(map->SquareDistance(Vec2(std::nan(""), 1.0), 1.0), 0.0);
}

}  // namespace
}  // namespace stwp
