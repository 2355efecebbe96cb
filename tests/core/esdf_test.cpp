#include "stwp/core/esdf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "stwp/core/random.hpp"

namespace stwp {
namespace {

OccupancyGrid RandomGrid(int w, int h, double density, std::uint64_t seed, double res = 0.1) {
  OccupancyGrid g(w, h, res, Vec2(-1.0, 2.0));
  std::mt19937_64 rng = MakeRng(seed, 0, "esdf_test");
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const double u = UniformReal(rng, 0.0, 1.0);
      if (u < density) g.set(ix, iy, u < density * 0.8 ? Cell::kOccupied : Cell::kUnknown);
    }
  }
  return g;
}

// Squared centre distance (cells²) to the nearest target, by brute force. Blocked targets
// include the ring of cells just outside the grid.
std::int64_t BruteSquared(const OccupancyGrid& g, int ix, int iy, bool to_blocked) {
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      if (g.IsBlocked(x, y) == to_blocked) {
        const std::int64_t dx = x - ix, dy = y - iy;
        best = std::min(best, dx * dx + dy * dy);
      }
    }
  }
  if (to_blocked) {
    for (int y = -1; y <= g.height(); ++y) {
      for (int x = -1; x <= g.width(); ++x) {
        if (g.InBounds(x, y)) continue;
        const std::int64_t dx = x - ix, dy = y - iy;
        best = std::min(best, dx * dx + dy * dy);
      }
    }
  }
  return best;
}

double BruteSigned(const OccupancyGrid& g, int ix, int iy) {
  const double res = g.resolution();
  if (!g.IsBlocked(ix, iy)) {
    return std::sqrt(static_cast<double>(BruteSquared(g, ix, iy, true))) * res - 0.5 * res;
  }
  const std::int64_t d2 = BruteSquared(g, ix, iy, false);
  if (d2 == std::numeric_limits<std::int64_t>::max()) {
    return -std::hypot(static_cast<double>(g.width()), g.height()) * res;
  }
  return 0.5 * res - std::sqrt(static_cast<double>(d2)) * res;
}

void ExpectMatchesBruteForce(const OccupancyGrid& g) {
  const Esdf esdf(g);
  ASSERT_EQ(esdf.width(), g.width());
  ASSERT_EQ(esdf.height(), g.height());
  const std::vector<std::int32_t> d2 = SquaredDistanceTransform(g);
  ASSERT_EQ(d2.size(), g.cells().size());
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      const std::size_t i = g.Index(ix, iy);
      const std::int64_t brute = BruteSquared(g, ix, iy, !g.IsBlocked(ix, iy));
      ASSERT_EQ(d2[i], brute == std::numeric_limits<std::int64_t>::max()
                           ? kNoTargetSquaredDistance
                           : static_cast<std::int32_t>(brute))
          << ix << "," << iy;
      ASSERT_NEAR(esdf.CellDistance(ix, iy), BruteSigned(g, ix, iy), 1e-12) << ix << "," << iy;
    }
  }
}

TEST(EsdfTest, EqualsBruteForceOnRandomGrids) {
  const int sizes[][2] = {{1, 1}, {1, 23}, {19, 1}, {2, 2}, {8, 8}, {31, 17}, {40, 53}};
  const double densities[] = {0.0, 0.02, 0.2, 0.5, 0.9, 1.0};
  std::uint64_t seed = 1;
  for (const auto& s : sizes) {
    for (double d : densities) {
      SCOPED_TRACE(::testing::Message() << s[0] << "x" << s[1] << " density " << d);
      ExpectMatchesBruteForce(RandomGrid(s[0], s[1], d, ++seed));
    }
  }
}

TEST(EsdfTest, EqualsBruteForceOnRectangleMaps) {
  // Structured maps (walls and boxes) have long runs and ties that random noise lacks.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    OccupancyGrid g(60, 45, 0.05, Vec2(0.0, 0.0));
    std::mt19937_64 rng = MakeRng(seed, 0, "rects");
    for (int k = 0; k < 6; ++k) {
      const double x = UniformReal(rng, 0.0, 3.0), y = UniformReal(rng, 0.0, 2.25);
      const double w = UniformReal(rng, 0.05, 1.0), h = UniformReal(rng, 0.05, 1.0);
      g.FillPolygon({Vec2(x, y), Vec2(x + w, y), Vec2(x + w, y + h), Vec2(x, y + h)});
    }
    ExpectMatchesBruteForce(g);
  }
}

TEST(EsdfTest, BoundedTransformIsExactUpToTheBound) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const OccupancyGrid g = RandomGrid(45, 38, 0.01 * seed, seed);
    const std::vector<std::int32_t> exact = SquaredDistanceTransform(g);
    for (std::int32_t bound : {0, 1, 3, 7}) {
      const std::vector<std::int32_t> capped = SquaredDistanceTransform(g, bound);
      for (std::size_t i = 0; i < exact.size(); ++i) {
        if (exact[i] <= bound * bound) {
          ASSERT_EQ(capped[i], exact[i]) << i;
        } else {
          ASSERT_GT(capped[i], bound * bound) << i;
        }
      }
    }
  }
}

TEST(EsdfTest, SignsAndZeroLevel) {
  OccupancyGrid g(20, 10, 0.1, Vec2(0.0, 0.0));
  for (int iy = 0; iy < 10; ++iy) {
    for (int ix = 10; ix < 20; ++ix) g.set(ix, iy, Cell::kOccupied);
  }
  const Esdf esdf(g);
  for (int iy = 0; iy < 10; ++iy) {
    for (int ix = 0; ix < 20; ++ix) {
      EXPECT_EQ(esdf.CellDistance(ix, iy) > 0.0, !g.IsBlocked(ix, iy));
    }
  }
  // The wall face is at x = 1.0; away from the grid edges the interpolant is zero there.
  EXPECT_NEAR(esdf.Distance(Vec2(1.0, 0.5)), 0.0, 1e-12);
  EXPECT_NEAR(esdf.Distance(Vec2(0.75, 0.55)), 0.25, 1e-12);
  EXPECT_NEAR(esdf.Distance(Vec2(1.25, 0.55)), -0.25, 1e-12);
}

TEST(EsdfTest, DistanceAtCellCentresEqualsCellDistance) {
  const OccupancyGrid g = RandomGrid(25, 18, 0.2, 7);
  const Esdf esdf(g);
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      EXPECT_NEAR(esdf.Distance(g.CellToWorld(ix, iy)), esdf.CellDistance(ix, iy), 1e-12);
    }
  }
}

TEST(EsdfTest, OutsideTheGridIsBlockedAndKeepsFalling) {
  const OccupancyGrid g(10, 10, 0.1, Vec2(0.0, 0.0));  // all free
  const Esdf esdf(g);
  // A free border puts the zero level on the grid edge.
  EXPECT_NEAR(esdf.Distance(Vec2(0.0, 0.5)), 0.0, 1e-12);
  EXPECT_NEAR(esdf.Distance(Vec2(1.0, 0.5)), 0.0, 1e-12);
  double previous = esdf.Distance(Vec2(0.0, 0.5));
  for (double x = -0.02; x > -50.0; x *= 1.5) {
    const double d = esdf.Distance(Vec2(x, 0.5));
    EXPECT_LT(d, previous) << x;
    EXPECT_LT(d, 0.0);
    previous = d;
  }
  EXPECT_LT(esdf.Distance(Vec2(1e12, -1e12)), -1e11);
  EXPECT_TRUE(std::isnan(esdf.Distance(Vec2(std::nan(""), 0.0))));
  Vec2 grad;
  esdf.DistanceWithGradient(Vec2(-3.0, 0.5), &grad);
  EXPECT_NEAR(grad.x(), 1.0, 1e-12);  // points back into the grid
  EXPECT_NEAR(grad.y(), 0.0, 1e-12);
}

TEST(EsdfTest, AllBlockedGridIsNegativeEverywhere) {
  const OccupancyGrid g(7, 5, 0.1, Vec2(0.0, 0.0), Cell::kOccupied);
  const Esdf esdf(g);
  for (double v : esdf.data()) EXPECT_NEAR(v, -std::hypot(7.0, 5.0) * 0.1, 1e-12);
}

TEST(EsdfTest, GradientMatchesFiniteDifferences) {
  const OccupancyGrid g = RandomGrid(40, 30, 0.08, 11, 0.05);
  const Esdf esdf(g);
  std::mt19937_64 rng = MakeRng(3, 0, "gradient");
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const double u = UniformReal(rng, -0.4, 40.4), v = UniformReal(rng, -0.4, 30.4);
    // Stay away from cell seams (between centres), where the interpolant has kinks.
    const double fu = u - 0.5 - std::floor(u - 0.5), fv = v - 0.5 - std::floor(v - 0.5);
    if (fu < 0.05 || fu > 0.95 || fv < 0.05 || fv > 0.95) continue;
    const Vec2 p = g.origin() + 0.05 * Vec2(u, v);
    Vec2 grad;
    const double d = esdf.DistanceWithGradient(p, &grad);
    EXPECT_NEAR(d, esdf.Distance(p), 1e-15);
    const double h = 1e-6;
    const double gx = (esdf.Distance(p + Vec2(h, 0)) - esdf.Distance(p - Vec2(h, 0))) / (2 * h);
    const double gy = (esdf.Distance(p + Vec2(0, h)) - esdf.Distance(p - Vec2(0, h))) / (2 * h);
    EXPECT_NEAR(grad.x(), gx, 1e-6);
    EXPECT_NEAR(grad.y(), gy, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(EsdfTest, GradientPointsAwayFromASingleObstacle) {
  OccupancyGrid g(81, 81, 0.05, Vec2(-2.025, -2.025));
  g.set(40, 40, Cell::kOccupied);  // centred on the world origin
  const Esdf esdf(g);
  for (double angle = 0.1; angle < 6.28; angle += 0.5) {
    const Vec2 p = 0.8 * Vec2(std::cos(angle), std::sin(angle));
    Vec2 grad;
    const double d = esdf.DistanceWithGradient(p, &grad);
    EXPECT_NEAR(d, 0.8 - 0.025, 0.01);
    EXPECT_GT(grad.normalized().dot(p.normalized()), 0.99);
    EXPECT_NEAR(grad.norm(), 1.0, 0.05);
  }
}

TEST(EsdfTest, IncrementalUpdateEqualsFullRecompute) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    OccupancyGrid g = RandomGrid(57, 43, seed == 4 ? 1.0 : 0.03 * seed, seed);
    Esdf esdf(g);
    std::mt19937_64 rng = MakeRng(seed, 0, "windows");
    for (int step = 0; step < 120; ++step) {
      // Windows may stick out of the grid; UpdateWindow clips them.
      const int x0 = static_cast<int>(UniformIndex(rng, 66)) - 5;
      const int y0 = static_cast<int>(UniformIndex(rng, 52)) - 5;
      const int x1 = x0 + static_cast<int>(UniformIndex(rng, step % 10 == 0 ? 40 : 8));
      const int y1 = y0 + static_cast<int>(UniformIndex(rng, step % 10 == 0 ? 40 : 8));
      const int kind = static_cast<int>(UniformIndex(rng, 3));  // insert, delete, random
      for (int iy = std::max(y0, 0); iy <= std::min(y1, g.height() - 1); ++iy) {
        for (int ix = std::max(x0, 0); ix <= std::min(x1, g.width() - 1); ++ix) {
          Cell c = kind == 0 ? Cell::kOccupied : Cell::kFree;
          if (kind == 2) c = UniformReal(rng, 0, 1) < 0.3 ? Cell::kUnknown : Cell::kFree;
          g.set(ix, iy, c);
        }
      }
      esdf.UpdateWindow(g, x0, y0, x1, y1);
      const Esdf full(g);
      ASSERT_EQ(esdf.data(), full.data()) << "seed " << seed << " step " << step;
    }
  }
}

TEST(EsdfTest, IncrementalUpdateHandlesFirstAndLastFreeCell) {
  OccupancyGrid g(30, 20, 0.1, Vec2(0.0, 0.0), Cell::kOccupied);
  Esdf esdf(g);
  g.set(5, 7, Cell::kFree);  // the only free cell: every blocked cell changes
  esdf.UpdateWindow(g, 5, 7, 5, 7);
  EXPECT_EQ(esdf.data(), Esdf(g).data());
  g.set(5, 7, Cell::kOccupied);
  esdf.UpdateWindow(g, 5, 7, 5, 7);
  EXPECT_EQ(esdf.data(), Esdf(g).data());
}

TEST(EsdfTest, UpdateWindowOnADifferentGridRecomputes) {
  const OccupancyGrid a = RandomGrid(20, 20, 0.1, 1);
  const OccupancyGrid b = RandomGrid(25, 15, 0.1, 2);
  Esdf esdf(a);
  esdf.UpdateWindow(b, 0, 0, 3, 3);
  EXPECT_EQ(esdf.width(), 25);
  EXPECT_EQ(esdf.data(), Esdf(b).data());
}

TEST(EsdfTest, EmptyGridGivesEmptyField) {
  const Esdf esdf{OccupancyGrid()};
  EXPECT_TRUE(esdf.empty());
  EXPECT_TRUE(std::isnan(esdf.Distance(Vec2(0.0, 0.0))));
}

}  // namespace
}  // namespace stwp
