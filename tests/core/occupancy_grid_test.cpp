#include "stwp/core/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stwp/core/random.hpp"

namespace stwp {
namespace {

TEST(OccupancyGridTest, ConstructorRejectsBadArguments) {
  const Vec2 o(0.0, 0.0);
  EXPECT_THROW(OccupancyGrid(0, 5, 0.05, o), InputError);
  EXPECT_THROW(OccupancyGrid(5, -1, 0.05, o), InputError);
  EXPECT_THROW(OccupancyGrid(5, 5, 0.0, o), InputError);
  EXPECT_THROW(OccupancyGrid(5, 5, -0.1, o), InputError);
  EXPECT_THROW(OccupancyGrid(5, 5, std::nan(""), o), InputError);
  EXPECT_THROW(OccupancyGrid(5, 5, std::numeric_limits<double>::infinity(), o), InputError);
  EXPECT_THROW(OccupancyGrid(5, 5, 0.05, Vec2(std::nan(""), 0.0)), InputError);
  EXPECT_THROW(OccupancyGrid(100000, 100000, 0.05, o), InputError);
  try {
    OccupancyGrid(5, 5, -0.1, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "resolution");
    EXPECT_EQ(e.value(), "-0.1");
  }
}

TEST(OccupancyGridTest, WorldCellTransforms) {
  const OccupancyGrid g(30, 20, 0.05, Vec2(-1.0, 2.0));
  EXPECT_EQ(g.max_corner(), Vec2(0.5, 3.0));
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      const Vec2 c = g.CellToWorld(ix, iy);
      EXPECT_EQ(g.WorldToCell(c), Vec2i(ix, iy));
      // Cell boundaries: the lower-left corner belongs to the cell.
      EXPECT_EQ(g.WorldToCell(c - Vec2(0.0249, 0.0249)), Vec2i(ix, iy));
      EXPECT_TRUE(g.InBoundsWorld(c));
    }
  }
  EXPECT_EQ(g.WorldToCell(Vec2(-1.01, 1.99)), Vec2i(-1, -1));  // floor, not truncation
  EXPECT_FALSE(g.InBoundsWorld(Vec2(0.5, 2.5)));
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(0.5, 2.5)));  // outside is blocked
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(0.0, 2.5)));
  EXPECT_FALSE(g.InBoundsWorld(Vec2(std::nan(""), 2.5)));
  EXPECT_FALSE(g.InBoundsWorld(Vec2(1e300, -1e300)));
}

TEST(OccupancyGridTest, FillCircleMarksCentresInsideTheDisc) {
  OccupancyGrid g(40, 40, 0.1, Vec2(0.0, 0.0));
  const Vec2 c(1.93, 2.11);
  g.FillCircle(c, 0.72);
  int inside = 0;
  for (int iy = 0; iy < 40; ++iy) {
    for (int ix = 0; ix < 40; ++ix) {
      const bool in = (g.CellToWorld(ix, iy) - c).norm() <= 0.72;
      EXPECT_EQ(g.IsBlocked(ix, iy), in);
      inside += in;
    }
  }
  EXPECT_EQ(g.CountBlocked(), inside);
  EXPECT_NEAR(inside * 0.01, M_PI * 0.72 * 0.72, 0.1);
  // Partly outside the grid, and back to free.
  g.FillCircle(Vec2(0.0, 0.0), 0.5);
  g.FillCircle(Vec2(0.0, 0.0), 10.0, Cell::kFree);
  EXPECT_EQ(g.CountBlocked(), 0);
  EXPECT_THROW(g.FillCircle(c, -0.1), InputError);
  EXPECT_THROW(g.FillCircle(c, std::nan("")), InputError);
  EXPECT_THROW(g.FillCircle(Vec2(std::nan(""), 0.0), 1.0), InputError);
}

// Winding-number point-in-polygon, independent of the scanline fill.
bool InsideByWinding(const std::vector<Vec2>& poly, const Vec2& p) {
  double angle = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i] - p, b = poly[(i + 1) % poly.size()] - p;
    angle += std::atan2(Cross(a, b), a.dot(b));
  }
  return std::abs(angle) > M_PI;
}

TEST(OccupancyGridTest, FillPolygonMatchesWindingNumber) {
  const std::vector<std::vector<Vec2>> polygons = {
      {Vec2(0.33, 0.41), Vec2(2.71, 0.52), Vec2(1.49, 3.07)},              // CCW
      {Vec2(0.5, 0.5), Vec2(0.52, 3.3), Vec2(3.1, 3.2), Vec2(3.3, 0.47)},  // CW
      {Vec2(0.2, 0.2), Vec2(3.7, 0.3), Vec2(3.6, 3.6), Vec2(2.0, 1.33),
       Vec2(0.31, 3.53)},                                     // concave
      {Vec2(-1.0, -1.0), Vec2(2.02, -0.5), Vec2(1.57, 5.0)},  // partly outside
  };
  for (const auto& poly : polygons) {
    OccupancyGrid g(40, 40, 0.1, Vec2(0.0, 0.0));
    g.FillPolygon(poly);
    for (int iy = 0; iy < 40; ++iy) {
      for (int ix = 0; ix < 40; ++ix) {
        EXPECT_EQ(g.IsBlocked(ix, iy), InsideByWinding(poly, g.CellToWorld(ix, iy)))
            << "polygon " << (&poly - polygons.data()) << " cell " << ix << "," << iy;
      }
    }
  }
  OccupancyGrid g(10, 10, 0.1, Vec2(0.0, 0.0));
  EXPECT_THROW(g.FillPolygon({Vec2(0, 0), Vec2(1, 1)}), InputError);
  EXPECT_THROW(g.FillPolygon({Vec2(0, 0), Vec2(1, 1), Vec2(std::nan(""), 0.0)}), InputError);
}

// Brute-force inflation: a free cell becomes blocked when a blocked cell centre (or a cell
// just outside the grid) lies within the radius.
OccupancyGrid BruteInflate(const OccupancyGrid& g, double radius) {
  OccupancyGrid out = g;
  const int r = static_cast<int>(std::ceil(radius / g.resolution())) + 1;
  const double r_cells = radius / g.resolution();
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      if (g.IsBlocked(ix, iy)) continue;
      bool hit = false;
      for (int dy = -r; dy <= r && !hit; ++dy) {
        for (int dx = -r; dx <= r && !hit; ++dx) {
          // Integer comparison with the same tolerance for radius = k * resolution.
          hit = g.IsBlocked(ix + dx, iy + dy) &&
                dx * dx + dy * dy <= std::floor(r_cells * r_cells * (1 + 1e-12) + 1e-9);
        }
      }
      if (hit) out.set(ix, iy, Cell::kOccupied);
    }
  }
  return out;
}

TEST(OccupancyGridTest, InflatedIsADiscDilation) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    OccupancyGrid g(50, 37, 0.05, Vec2(0.0, 0.0));
    std::mt19937_64 rng = MakeRng(seed, 0, "inflate");
    for (int k = 0; k < 12; ++k) {
      g.set(static_cast<int>(UniformIndex(rng, 50)), static_cast<int>(UniformIndex(rng, 37)),
            k % 3 ? Cell::kOccupied : Cell::kUnknown);
    }
    for (double radius : {0.0, 0.05, 0.12, 0.3, 0.5}) {
      const OccupancyGrid inf = g.Inflated(radius);
      const OccupancyGrid brute = BruteInflate(g, radius);
      ASSERT_EQ(inf.cells(), brute.cells()) << "seed " << seed << " radius " << radius;
      // Unknown cells stay unknown.
      for (std::size_t i = 0; i < g.cells().size(); ++i) {
        if (g.cells()[i] == Cell::kUnknown) {
          EXPECT_EQ(inf.cells()[i], Cell::kUnknown);
        }
      }
    }
  }
}

TEST(OccupancyGridTest, InflationIsADiscNotASquare) {
  OccupancyGrid g(41, 41, 0.05, Vec2(0.0, 0.0));
  g.set(20, 20, Cell::kOccupied);
  const OccupancyGrid inf = g.Inflated(0.3);  // exactly 6 cells
  EXPECT_TRUE(inf.IsBlocked(26, 20));
  EXPECT_TRUE(inf.IsBlocked(20, 14));
  EXPECT_FALSE(inf.IsBlocked(27, 20));
  EXPECT_FALSE(inf.IsBlocked(25, 25));  // a square would block the corner
  EXPECT_TRUE(inf.IsBlocked(24, 24));   // 4*sqrt(2) = 5.66 cells
  int near = 0;                         // away from the edge band, which is blocked too
  for (int iy = 10; iy <= 30; ++iy) {
    for (int ix = 10; ix <= 30; ++ix) near += inf.IsBlocked(ix, iy);
  }
  EXPECT_EQ(near, 113);  // lattice points with x^2 + y^2 <= 36
  EXPECT_THROW(g.Inflated(-0.1), InputError);
  EXPECT_THROW(g.Inflated(std::nan("")), InputError);
}

TEST(OccupancyGridTest, InflationBlocksTheGridEdge) {
  const OccupancyGrid g(20, 20, 0.1, Vec2(0.0, 0.0));
  const OccupancyGrid inf = g.Inflated(0.25);
  // Cells within 2 cells of the outside ring (centre distance <= 2.5 cells) are blocked.
  EXPECT_TRUE(inf.IsBlocked(1, 10));
  EXPECT_FALSE(inf.IsBlocked(2, 10));
  EXPECT_TRUE(inf.IsBlocked(10, 18));
  EXPECT_FALSE(inf.IsBlocked(10, 17));
}

}  // namespace
}  // namespace stwp
