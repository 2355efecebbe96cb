#include "stwp/core/static_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stwp/core/office_map.hpp"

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
