// StaticMap::SweepClear / SweepClearFraction (the disc-sweep visibility test,
// docs/core-maps.md#disc-sweep) against a brute-force capsule-versus-squares check over every
// cell of the grid, at resolutions from 0.01 m to 2 m per cell, for radius 0 and positive
// radii, on random segments and on constructed tangent cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp {
namespace {

double PointSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

double Cross(const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); }

// The two segments cross or touch.
bool SegmentsMeet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  return (d1 == 0 && PointSegment(c, a, b) == 0.0) || (d2 == 0 && PointSegment(d, a, b) == 0.0) ||
         (d3 == 0 && PointSegment(a, c, d) == 0.0) || (d4 == 0 && PointSegment(b, c, d) == 0.0);
}

bool InBox(const Vec2& p, double x0, double x1, double y0, double y1) {
  return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
}

// Distance from segment [a, b] to the closed square [x0, x1] x [y0, y1]: 0 when they meet,
// else the least distance between the segment and one of the four sides.
double SegmentSquare(const Vec2& a, const Vec2& b, double x0, double x1, double y0, double y1) {
  if (InBox(a, x0, x1, y0, y1) || InBox(b, x0, x1, y0, y1)) return 0.0;
  const Vec2 c[4] = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const Vec2 &p = c[k], &q = c[(k + 1) % 4];
    if (SegmentsMeet(a, b, p, q)) return 0.0;
    best = std::min({best, PointSegment(a, p, q), PointSegment(b, p, q), PointSegment(p, a, b),
                     PointSegment(q, a, b)});
  }
  return best;
}

// The segment passes through the inside of the open square (radius 0): some point of it
// lies strictly inside (sampled at the crossings with the square's mid lines and at the
// midpoint of its clipped part, which is inside exactly when any point is).
bool SegmentEntersOpenSquare(const Vec2& a, const Vec2& b, double x0, double x1, double y0,
                             double y1) {
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  for (int k = 0; k < 2; ++k) {
    const double lo = k == 0 ? x0 : y0, hi = k == 0 ? x1 : y1;
    if (d[k] == 0.0) {
      if (!(a[k] > lo && a[k] < hi)) return false;
      continue;
    }
    double u = (lo - a[k]) / d[k], v = (hi - a[k]) / d[k];
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
  }
  if (t0 > t1) return false;
  const Vec2 m = a + 0.5 * (t0 + t1) * d;
  return m.x() > x0 && m.x() < x1 && m.y() > y0 && m.y() < y1;
}

// The closed capsule of `radius` around [a, b] stays in the closed map and meets no open
// blocked square: every blocked cell of the grid is looked at.
bool BruteForceClear(const OccupancyGrid& g, const Vec2& a, const Vec2& b, double radius) {
  const Vec2 lo = g.min_corner(), hi = g.max_corner();
  for (const Vec2& p : {a, b}) {
    if (std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()}) < radius) {
      return false;
    }
  }
  const double res = g.resolution();
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      if (!g.IsBlocked(ix, iy)) continue;
      const double x0 = lo.x() + ix * res, y0 = lo.y() + iy * res;
      if (radius > 0.0 ? SegmentSquare(a, b, x0, x0 + res, y0, y0 + res) < radius
                       : SegmentEntersOpenSquare(a, b, x0, x0 + res, y0, y0 + res)) {
        return false;
      }
    }
  }
  return true;
}

// Walls, boxes and single cells on a 40 x 30 grid at `res` (the origin on a multiple of the
// resolution, so cell edges are exact in binary where res is).
OccupancyGrid SweepGrid(double res, std::uint64_t seed) {
  std::mt19937_64 rng = MakeRng(seed, 0, "disc-sweep");
  const int w = 40, h = 30;
  OccupancyGrid g(w, h, res, Vec2(-4.0 * res, 2.0 * res));
  for (int k = 0; k < 10; ++k) {
    const int x = static_cast<int>(UniformIndex(rng, w)), y = static_cast<int>(UniformIndex(rng, h));
    const int bw = 1 + static_cast<int>(UniformIndex(rng, 6));
    const int bh = 1 + static_cast<int>(UniformIndex(rng, 6));
    for (int iy = y; iy < std::min(h, y + bh); ++iy) {
      for (int ix = x; ix < std::min(w, x + bw); ++ix) g.set(ix, iy, Cell::kOccupied);
    }
  }
  for (int k = 0; k < 8; ++k) {
    g.set(static_cast<int>(UniformIndex(rng, w)), static_cast<int>(UniformIndex(rng, h)),
          k % 2 ? Cell::kUnknown : Cell::kOccupied);
  }
  return g;
}

class DiscSweepAt : public ::testing::TestWithParam<double> {};

// Random segments (short and across the map, some leaving it) and radii from 0 to several
// cells: SweepClear answers what the brute force answers, SweepClearFraction is 1 exactly
// when the segment is clear, and otherwise its prefix is clear while a little more is not.
TEST_P(DiscSweepAt, MatchesBruteForce) {
  const double res = GetParam();
  const auto map = StaticMap::Build(SweepGrid(res, 3), 0.0);
  const OccupancyGrid& g = map->raw;
  const Vec2 lo = g.min_corner(), hi = g.max_corner();
  std::mt19937_64 rng = MakeRng(3, static_cast<std::uint64_t>(res * 1000), "disc-sweep-pairs");
  int clear = 0, blocked = 0, partial = 0;
  for (double radius_cells : {0.0, 0.3, 1.0, 2.7}) {
    const double radius = radius_cells * res;
    for (int n = 0; n < 400; ++n) {
      const Vec2 a(UniformReal(rng, lo.x() - res, hi.x() + res),
                   UniformReal(rng, lo.y() - res, hi.y() + res));
      const double reach = (n % 2 ? 3.0 : 30.0) * res;
      const Vec2 b = a + Vec2(UniformReal(rng, -reach, reach), UniformReal(rng, -reach, reach));
      const bool truth = BruteForceClear(g, a, b, radius);
      ASSERT_EQ(map->SweepClear(a, b, radius), truth)
          << "a (" << a.transpose() << "), b (" << b.transpose() << "), radius " << radius;
      const double f = map->SweepClearFraction(a, b, radius);
      EXPECT_EQ(f >= 1.0, truth);
      EXPECT_EQ(f < 0.0, !BruteForceClear(g, a, a, radius)) << "a (" << a.transpose() << ")";
      (truth ? clear : blocked) += 1;
      if (f > 0.0 && f < 1.0) {
        // The prefix up to f is clear, a prefix 1e-6 longer (in metres) is not.
        const double eps = 1e-6 / (b - a).norm();
        if (f - eps > 0.0) {
          EXPECT_TRUE(BruteForceClear(g, a, a + (f - eps) * (b - a), radius))
              << "a (" << a.transpose() << "), b (" << b.transpose() << "), f " << f;
        }
        EXPECT_FALSE(BruteForceClear(g, a, a + std::min(1.0, f + eps) * (b - a), radius))
            << "a (" << a.transpose() << "), b (" << b.transpose() << "), f " << f;
        ++partial;
      }
    }
  }
  EXPECT_GT(clear, 100);
  EXPECT_GT(blocked, 100);
  EXPECT_GT(partial, 50);
}

// Tangent cases, built on the cell lattice so that every number is exact: a disc sliding
// along a wall at exactly its radius, passing a corner at exactly its radius, and a ray
// (radius 0) along a blocked square's edge or through the corner between two diagonal
// squares are clear; a hair closer is not. A degenerate segment is the point test. The
// resolutions are powers of two (0.0078 m .. 2 m), where the lattice is exact in binary.
class DiscSweepTangentAt : public ::testing::TestWithParam<double> {};

TEST_P(DiscSweepTangentAt, TangentCases) {
  const double res = GetParam();
  OccupancyGrid g(40, 30, res, Vec2(-4.0 * res, 2.0 * res));
  for (int ix = 10; ix < 20; ++ix) g.set(ix, 10, Cell::kOccupied);  // a wall one cell thick
  g.set(30, 20, Cell::kOccupied);  // two squares touching at one corner
  g.set(31, 21, Cell::kOccupied);
  const auto map = StaticMap::Build(g, 0.0);
  const Vec2 o = g.min_corner();
  auto at = [&](double x, double y) -> Vec2 { return o + res * Vec2(x, y); };
  const double r = 2.0 * res;
  const double hair = res / 1024.0;
  // Along the wall's top edge (y = 11 cells) at exactly r above it, and a hair lower.
  EXPECT_TRUE(map->SweepClear(at(5, 13), at(25, 13), r));
  EXPECT_TRUE(BruteForceClear(g, at(5, 13), at(25, 13), r));
  EXPECT_FALSE(map->SweepClear(at(5, 13) - Vec2(0, hair), at(25, 13) - Vec2(0, hair), r));
  EXPECT_FALSE(BruteForceClear(g, at(5, 13) - Vec2(0, hair), at(25, 13) - Vec2(0, hair), r));
  // Past the wall's end (x = 10 cells): the centre passes at r from the corner (10, 11).
  EXPECT_TRUE(map->SweepClear(at(8, 12), at(8, 2), r));
  EXPECT_FALSE(map->SweepClear(at(8, 12) + Vec2(hair, 0), at(8, 2) + Vec2(hair, 0), r));
  // Diagonally towards the corner (10, 11): the first contact is at distance r from it.
  const double f = map->SweepClearFraction(at(6, 15), at(10, 11), r);
  const Vec2 touch = at(6, 15) + f * (at(10, 11) - at(6, 15));
  EXPECT_NEAR((touch - at(10, 11)).norm(), r, 1e-12 * std::max(1.0, res));
  // Radius 0: along the wall's top edge and through the shared corner of (30, 20) and
  // (31, 21) is clear; a hair into the wall is not.
  EXPECT_TRUE(map->SweepClear(at(5, 11), at(25, 11), 0.0));
  EXPECT_TRUE(BruteForceClear(g, at(5, 11), at(25, 11), 0.0));
  EXPECT_FALSE(map->SweepClear(at(5, 11) - Vec2(0, hair), at(25, 11) - Vec2(0, hair), 0.0));
  EXPECT_TRUE(map->SweepClear(at(29, 23), at(33, 19), 0.0));
  EXPECT_TRUE(BruteForceClear(g, at(29, 23), at(33, 19), 0.0));
  EXPECT_FALSE(map->SweepClear(at(29, 19), at(33, 23), 0.0));  // through both squares
  // The map edge: a disc touching it from inside is clear, a ray along it too; one leaving
  // the map is not, and its clear prefix ends where the disc reaches the edge.
  EXPECT_TRUE(map->SweepClear(at(2, 25), at(2, 28), r));
  EXPECT_TRUE(map->SweepClear(at(0, 25), at(0, 28), 0.0));
  EXPECT_FALSE(map->SweepClear(at(0, 25) - Vec2(hair, 0), at(0, 28), 0.0));
  EXPECT_DOUBLE_EQ(map->SweepClearFraction(at(6, 25), at(-2, 25), r), 0.5);
  // Degenerate segments are the point test; a start inside a square is not clear.
  EXPECT_EQ(map->SweepClear(at(12, 10.5), at(12, 10.5), 0.0), false);
  EXPECT_EQ(map->SweepClear(at(12, 12), at(12, 12), r), map->DiscClear(at(12, 12), r));
  EXPECT_EQ(map->SweepClearFraction(at(12, 10.5), at(12, 20), 0.0), -1.0);
  EXPECT_EQ(map->SweepClearFraction(at(12, 11), at(12, 20), 0.0), 1.0);  // on the edge
  EXPECT_EQ(map->SweepClearFraction(at(12, 13), at(12, 20), r), 1.0);
  EXPECT_EQ(map->SweepClearFraction(at(12, 13), at(12, 5), r), 0.0);  // tangent, going in
}

INSTANTIATE_TEST_SUITE_P(Resolutions, DiscSweepAt,
                         ::testing::Values(0.01, 0.05, 0.25, 1.0, 2.0));
INSTANTIATE_TEST_SUITE_P(Resolutions, DiscSweepTangentAt,
                         ::testing::Values(1.0 / 128.0, 1.0 / 32.0, 0.25, 1.0, 2.0));

// Bad input: not finite, a negative radius, a segment whose length overflows.
TEST(DiscSweep, RejectsBadInput) {
  const auto map = StaticMap::Build(SweepGrid(0.1, 4), 0.0);
  const Vec2 nan(std::numeric_limits<double>::quiet_NaN(), 0.0);
  const Vec2 c = map->raw.min_corner() + Vec2(2.0, 1.5);
  EXPECT_FALSE(map->SweepClear(nan, c, 0.1));
  EXPECT_FALSE(map->SweepClear(c, nan, 0.1));
  EXPECT_FALSE(map->SweepClear(c, c, -0.1));
  EXPECT_EQ(map->SweepClearFraction(c, c, std::numeric_limits<double>::quiet_NaN()), -1.0);
  EXPECT_FALSE(map->SweepClear(c, Vec2(1e308, -1e308), 0.0));  // |b - a|^2 overflows
}

}  // namespace
}  // namespace stwp
