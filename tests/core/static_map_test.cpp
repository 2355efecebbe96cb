#include "stwp/core/static_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stwp/sim/office_map.hpp"

namespace stwp {
namespace {

TEST(StaticMapTest, BuildsInflatedGridAndBothFields) {
  OccupancyGrid raw(80, 60, 0.05, Vec2(-1.0, -1.0));
  raw.FillCircle(Vec2(0.5, 0.4), 0.4);
  raw.FillPolygon({Vec2(2.0, 0.0), Vec2(2.5, 0.0), Vec2(2.5, 1.5), Vec2(2.0, 1.5)}, Cell::kUnknown);
  const auto map = StaticMap::Build(raw, 0.3);
  EXPECT_EQ(map->robot_radius, 0.3);
  EXPECT_EQ(map->raw.cells(), raw.cells());
  EXPECT_EQ(map->inflated.cells(), raw.Inflated(0.3).cells());
  EXPECT_EQ(map->esdf.data(), Esdf(raw).data());
  EXPECT_EQ(map->esdf_inflated.data(), Esdf(map->inflated).data());
}

TEST(StaticMapTest, SweepClearAndSightClearance) {
  // A 6 x 4 m room with a 0.2 m thick wall at x = 3 from y = 0 up to y = 2.
  OccupancyGrid raw(120, 80, 0.05, Vec2::Zero());
  raw.FillPolygon({Vec2(2.9, 0.0), Vec2(3.1, 0.0), Vec2(3.1, 2.0), Vec2(2.9, 2.0)});
  const auto map = StaticMap::Build(raw, 0.3);
  // Through the wall: blocked for any disc, a ray too; above it: clear for a small disc, not
  // for one that reaches the wall's end (0.3 m below the segment).
  EXPECT_FALSE(map->SweepClear(Vec2(1.0, 1.0), Vec2(5.0, 1.0), 0.0));
  EXPECT_TRUE(map->SweepClear(Vec2(1.0, 3.0), Vec2(5.0, 3.0), 0.4));
  EXPECT_FALSE(map->SweepClear(Vec2(1.0, 2.3), Vec2(5.0, 2.3), 0.4));
  EXPECT_TRUE(map->SweepClear(Vec2(1.0, 2.3), Vec2(5.0, 2.3), 0.2));
  // The clear prefix towards the wall ends where the disc touches it.
  const double f = map->SweepClearFraction(Vec2(1.0, 1.0), Vec2(5.0, 1.0), 0.4);
  const Vec2 touch = Vec2(1.0, 1.0) + f * Vec2(4.0, 0.0);
  EXPECT_NEAR(map->SquareDistance(touch, 1.0), 0.4, 1e-9);
  // A robot near the wall looking away from it sees with its own clearance, not with more.
  const Vec2 near_wall(2.7, 1.0);
  const double own = map->SightClearance(near_wall, 0.4);
  EXPECT_TRUE(map->SweepClear(near_wall, Vec2(1.0, 1.0), own));
  EXPECT_FALSE(map->SweepClear(near_wall, Vec2(1.0, 1.0), own + 0.01));
  // SightClearance: the wanted value, capped by the start's exact clearance, never below 0.
  EXPECT_DOUBLE_EQ(map->SightClearance(Vec2(1.0, 3.0), 0.4), 0.4);
  EXPECT_DOUBLE_EQ(own, map->SquareDistance(near_wall, 0.4));
  EXPECT_LT(own, 0.4);
  EXPECT_DOUBLE_EQ(map->SightClearance(Vec2(3.0, 1.0), 0.4), 0.0);  // inside the wall
}

TEST(StaticMapTest, IsFreeImpliesTheInflatedCellIsFree) {
  const auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  int free_centres = 0;
  for (int iy = 0; iy < map->raw.height(); ++iy) {
    for (int ix = 0; ix < map->raw.width(); ++ix) {
      const Vec2 p = map->raw.CellToWorld(ix, iy);
      // The ESDF of the inflated grid is positive exactly on its free cells.
      EXPECT_EQ(map->esdf_inflated.CellDistance(ix, iy) > 0.0, !map->inflated.IsBlocked(ix, iy));
      if (map->IsFree(p)) {
        ++free_centres;
        EXPECT_FALSE(map->inflated.IsBlocked(ix, iy)) << ix << "," << iy;
      }
    }
  }
  EXPECT_GT(free_centres, 1000);
  EXPECT_TRUE(map->IsFree(OfficeStart()));
  EXPECT_TRUE(map->IsFree(OfficeGoal()));
  EXPECT_FALSE(map->IsFree(Vec2(-1.0, 5.0)));  // outside the map
}

TEST(StaticMapTest, RejectsBadInput) {
  const OccupancyGrid raw(10, 10, 0.1, Vec2(0.0, 0.0));
  EXPECT_THROW(StaticMap::Build(raw, -0.1), InputError);
  EXPECT_THROW(StaticMap::Build(raw, std::nan("")), InputError);
  EXPECT_THROW(StaticMap::Build(OccupancyGrid(), 0.3), InputError);
}

}  // namespace
}  // namespace stwp
