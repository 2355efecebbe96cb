#include "stwp/core/office_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stwp/core/grid_path.hpp"
#include "stwp/core/map_io.hpp"

namespace stwp {
namespace {

const OccupancyGrid& Office() {
  static const OccupancyGrid office = MakeOfficeMap();
  return office;
}
const OccupancyGrid& InflatedOffice() {
  static const OccupancyGrid inflated = Office().Inflated(0.3);
  return inflated;
}

TEST(OfficeMapTest, SizeAndDeterminism) {
  const OccupancyGrid& g = Office();
  EXPECT_EQ(g.width(), 600);
  EXPECT_EQ(g.height(), 400);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  EXPECT_EQ(g.origin(), Vec2(0.0, 0.0));
  EXPECT_EQ(MakeOfficeMap().cells(), g.cells());
  // Walls and furniture, but mostly free space.
  const double blocked = static_cast<double>(g.CountBlocked()) / g.cells().size();
  EXPECT_GT(blocked, 0.08);
  EXPECT_LT(blocked, 0.35);
  // Closed by outer walls.
  for (int ix = 0; ix < g.width(); ++ix) {
    EXPECT_TRUE(g.IsBlocked(ix, 0));
    EXPECT_TRUE(g.IsBlocked(ix, g.height() - 1));
  }
  for (int iy = 0; iy < g.height(); ++iy) {
    EXPECT_TRUE(g.IsBlocked(0, iy));
    EXPECT_TRUE(g.IsBlocked(g.width() - 1, iy));
  }
}

TEST(OfficeMapTest, CommittedFileEqualsGeneratedMap) {
  const std::string path = std::string(STWP_SOURCE_DATA_DIR) + "/core/data/office/office.yaml";
  const OccupancyGrid loaded = LoadRosMap(path);
  EXPECT_EQ(loaded.width(), Office().width());
  EXPECT_EQ(loaded.height(), Office().height());
  EXPECT_EQ(loaded.resolution(), Office().resolution());
  EXPECT_EQ(loaded.origin(), Office().origin());
  EXPECT_EQ(loaded.cells(), Office().cells())
      << "regenerate with: stwp-demo-esdf --write-map core/data/office/office.yaml";
}

TEST(OfficeMapTest, StartAndGoalAreFreeConnectedAndFarApart) {
  const OccupancyGrid& inflated = InflatedOffice();
  EXPECT_FALSE(inflated.IsBlockedWorld(OfficeStart()));
  EXPECT_FALSE(inflated.IsBlockedWorld(OfficeGoal()));
  const GridPathResult route = FindGridPath(inflated, OfficeStart(), OfficeGoal());
  ASSERT_TRUE(route.found()) << route.message;
  const double straight = (OfficeGoal() - OfficeStart()).norm();
  EXPECT_GT(straight, 20.0);
  // The route has to go through doors and along the corridor, not straight across.
  EXPECT_GT(route.length, 1.15 * straight);
  // ... and it turns: count heading changes of more than 30 degrees over 1 m stretches.
  int turns = 0;
  double last_heading = std::nan("");
  for (std::size_t i = 20; i < route.points.size(); i += 20) {
    const Vec2 d = route.points[i] - route.points[i - 20];
    const double heading = std::atan2(d.y(), d.x());
    if (!std::isnan(last_heading) && std::abs(WrapAngle(heading - last_heading)) > 0.5) ++turns;
    last_heading = heading;
  }
  EXPECT_GE(turns, 3);
}

TEST(OfficeMapTest, DoorsArePassable) {
  const OccupancyGrid& raw = Office();
  const OccupancyGrid& inflated = InflatedOffice();
  const std::vector<OfficeDoor> doors = OfficeDoors();
  EXPECT_GE(doors.size(), 9u);
  for (const OfficeDoor& door : doors) {
    SCOPED_TRACE(door.name);
    EXPECT_GE(door.width, 1.0);
    const Vec2 along(-door.across.y(), door.across.x());
    // The gap is free over its whole width (one cell in from each jamb) ...
    for (double s = -0.5 * door.width + 0.05; s <= 0.5 * door.width - 0.05; s += 0.025) {
      EXPECT_FALSE(raw.IsBlockedWorld(door.center + s * along)) << s;
    }
    // ... and really is a gap in a wall: blocked just beyond the jambs.
    EXPECT_TRUE(raw.IsBlockedWorld(door.center + (0.5 * door.width + 0.05) * along));
    EXPECT_TRUE(raw.IsBlockedWorld(door.center - (0.5 * door.width + 0.05) * along));
    // A robot of radius 0.3 fits through and reaches both sides from the start.
    for (double t : {-0.6, 0.0, 0.6}) {
      const Vec2 p = door.center + t * door.across;
      EXPECT_FALSE(inflated.IsBlockedWorld(p)) << t;
      EXPECT_TRUE(FindGridPath(inflated, OfficeStart(), p).found()) << t;
    }
  }
}

// -----------------------------------------------------------------------------------------
// Crowd scenarios
// -----------------------------------------------------------------------------------------

double SegmentDistance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

bool SegmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  return d1 * d2 <= 0.0 && d3 * d4 <= 0.0;
}

TEST(OfficeMapTest, CrowdScenarioGridOfThePaper) {
  const OccupancyGrid& raw = Office();
  const GridPathResult route = FindGridPath(InflatedOffice(), OfficeStart(), OfficeGoal());
  ASSERT_TRUE(route.found());
  for (int n : {5, 10, 20}) {
    for (double v : {0.3, 0.5, 1.0}) {
      SCOPED_TRACE(::testing::Message() << n << " obstacles at " << v << " m/s");
      CrowdOptions options;
      options.num_obstacles = n;
      options.speed = v;
      options.seed = 7;
      const Scenario s = MakeCrowdScenario(raw, OfficeStart(), OfficeGoal(), options);
      EXPECT_EQ(s.start, OfficeStart());
      EXPECT_EQ(s.goal, OfficeGoal());
      EXPECT_EQ(s.seed, 7u);
      ASSERT_EQ(static_cast<int>(s.dynamic_obstacles.size()), n);
      for (const DynamicObstacle& o : s.dynamic_obstacles) {
        SCOPED_TRACE(o.name);
        EXPECT_EQ(o.speed, v);
        EXPECT_EQ(o.radius, options.radius);
        EXPECT_EQ(o.mode, MotionMode::kYoyo);
        EXPECT_TRUE(o.triggers.empty());
        ASSERT_EQ(o.path.size(), 2u);
        const Vec2 a = o.path[0], b = o.path[1];
        const double length = (b - a).norm();
        EXPECT_GE(length, options.min_travel - 1e-9);
        EXPECT_LE(length, options.max_travel + 1e-9);
        // Clear of the robot's start and goal.
        EXPECT_GE(SegmentDistance(a, b, OfficeStart()), options.clear_of_start);
        EXPECT_GE(SegmentDistance(a, b, OfficeGoal()), options.clear_of_start);
        // The leg is collision-free for the obstacle's disc: no blocked cell centre within
        // the radius of any point of the leg.
        const Vec2i lo = raw.WorldToCell(a.cwiseMin(b) - Vec2::Constant(o.radius + 0.1));
        const Vec2i hi = raw.WorldToCell(a.cwiseMax(b) + Vec2::Constant(o.radius + 0.1));
        for (int iy = lo.y(); iy <= hi.y(); ++iy) {
          for (int ix = lo.x(); ix <= hi.x(); ++ix) {
            if (raw.IsBlocked(ix, iy)) {
              ASSERT_GT(SegmentDistance(a, b, raw.CellToWorld(ix, iy)), o.radius)
                  << ix << "," << iy;
            }
          }
        }
        // The leg crosses the route.
        bool crosses = false;
        for (std::size_t i = 1; i < route.points.size() && !crosses; ++i) {
          crosses = SegmentsIntersect(a, b, route.points[i - 1], route.points[i]);
        }
        EXPECT_TRUE(crosses);
      }
    }
  }
}

TEST(OfficeMapTest, CrowdScenarioIsDeterministicInTheSeed) {
  CrowdOptions options;
  options.num_obstacles = 10;
  const Scenario a = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
  const Scenario b = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
  options.seed = 2;
  const Scenario c = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
  ASSERT_EQ(a.dynamic_obstacles.size(), b.dynamic_obstacles.size());
  bool any_difference = false;
  for (std::size_t i = 0; i < a.dynamic_obstacles.size(); ++i) {
    EXPECT_EQ(a.dynamic_obstacles[i].path, b.dynamic_obstacles[i].path);
    any_difference |= a.dynamic_obstacles[i].path != c.dynamic_obstacles[i].path;
  }
  EXPECT_TRUE(any_difference);
}

TEST(OfficeMapTest, CrowdLegsKeepOutOfDoors) {
  CrowdOptions options;
  options.num_obstacles = 20;
  options.speed = 0.5;
  for (const OfficeDoor& door : OfficeDoors()) options.keep_out.push_back(door.center);
  options.keep_out_radius = 1.0;
  bool some_leg_near_a_door_without = false;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    options.seed = seed;
    const Scenario s = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
    ASSERT_EQ(s.dynamic_obstacles.size(), 20u);
    for (const DynamicObstacle& o : s.dynamic_obstacles) {
      for (const OfficeDoor& door : OfficeDoors()) {
        EXPECT_GE(SegmentDistance(o.path[0], o.path[1], door.center),
                  options.keep_out_radius + o.radius - 1e-9)
            << o.name << " near " << door.name << " (seed " << seed << ")";
      }
    }
    CrowdOptions free_options = options;
    free_options.keep_out.clear();
    const Scenario f = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), free_options);
    for (const DynamicObstacle& o : f.dynamic_obstacles) {
      for (const OfficeDoor& door : OfficeDoors()) {
        some_leg_near_a_door_without |=
            SegmentDistance(o.path[0], o.path[1], door.center) < options.keep_out_radius + o.radius;
      }
    }
  }
  // Without the keep-out the generator does put legs through doors: the option matters.
  EXPECT_TRUE(some_leg_near_a_door_without);
  CrowdOptions bad = options;
  bad.keep_out_radius = -1.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("keep_out_radius"), std::string::npos);
}

TEST(OfficeMapTest, CrowdObstaclesAreSpreadAlongTheRoute) {
  CrowdOptions options;
  options.num_obstacles = 10;
  const Scenario s = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
  // Leg midpoints projected on the start-goal axis cover most of it, not one clump.
  const Vec2 axis = (OfficeGoal() - OfficeStart()).normalized();
  const double span = (OfficeGoal() - OfficeStart()).norm();
  double lo = span, hi = 0.0;
  for (const DynamicObstacle& o : s.dynamic_obstacles) {
    const double t = (0.5 * (o.path[0] + o.path[1]) - OfficeStart()).dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  EXPECT_GT(hi - lo, 0.5 * span);
}

TEST(OfficeMapTest, CrowdScenarioRejectsBadInput) {
  CrowdOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  const auto expect_bad = [&](CrowdOptions o, const std::string& field) {
    std::string message;
    EXPECT_FALSE(o.IsValid(&message));
    EXPECT_NE(message.find(field), std::string::npos) << message;
    EXPECT_THROW(MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), o), InputError);
  };
  CrowdOptions o = options;
  o.speed = 0.0;
  expect_bad(o, "speed");
  o = options;
  o.speed = std::nan("");
  expect_bad(o, "speed");
  o = options;
  o.radius = -0.3;
  expect_bad(o, "radius");
  o = options;
  o.num_obstacles = -1;
  expect_bad(o, "num_obstacles");
  o = options;
  o.max_travel = 1.0;
  expect_bad(o, "max_travel");
  o = options;
  o.clear_of_start = -1.0;
  expect_bad(o, "clear_of_start");
  // Start in a wall, goal outside the map, goal unreachable.
  EXPECT_THROW(MakeCrowdScenario(Office(), Vec2(0.1, 0.1), OfficeGoal(), options), InputError);
  EXPECT_THROW(MakeCrowdScenario(Office(), OfficeStart(), Vec2(40.0, 5.0), options), InputError);
  OccupancyGrid walled = Office();
  walled.FillPolygon({Vec2(0.0, 8.0), Vec2(30.0, 8.0), Vec2(30.0, 8.6), Vec2(0.0, 8.6)});
  try {
    MakeCrowdScenario(walled, OfficeStart(), OfficeGoal(), options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "goal");
  }
  // Zero obstacles is a valid empty crowd.
  o = options;
  o.num_obstacles = 0;
  EXPECT_TRUE(
      MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), o).dynamic_obstacles.empty());
}

TEST(GridPathTest, ShortestPathOnSmallGrids) {
  OccupancyGrid g(10, 10, 1.0, Vec2(0.0, 0.0));
  // Empty grid: octile distance.
  GridPathResult r = FindGridPath(g, Vec2(0.5, 0.5), Vec2(9.5, 4.5));
  ASSERT_TRUE(r.found());
  EXPECT_NEAR(r.length, 4.0 * std::sqrt(2.0) + 5.0, 1e-9);  // dx = 9, dy = 4
  EXPECT_EQ(r.cells.front(), Vec2i(0, 0));
  EXPECT_EQ(r.cells.back(), Vec2i(9, 4));
  // A wall with a gap forces a detour; consecutive cells are neighbours and free.
  for (int iy = 0; iy < 9; ++iy) g.set(5, iy, Cell::kOccupied);
  r = FindGridPath(g, Vec2(0.5, 0.5), Vec2(9.5, 0.5));
  ASSERT_TRUE(r.found());
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    EXPECT_FALSE(g.IsBlocked(r.cells[i].x(), r.cells[i].y()));
    if (i > 0) {
      EXPECT_LE((r.cells[i] - r.cells[i - 1]).cwiseAbs().maxCoeff(), 1);
    }
  }
  EXPECT_GT(r.length, 16.0);
  // No corner cutting through a diagonal gap.
  OccupancyGrid d(2, 2, 1.0, Vec2(0.0, 0.0));
  d.set(1, 0, Cell::kOccupied);
  d.set(0, 1, Cell::kOccupied);
  EXPECT_EQ(FindGridPath(d, Vec2(0.5, 0.5), Vec2(1.5, 1.5)).status, GridPathStatus::kNoPath);
  EXPECT_EQ(FindGridPath(g, Vec2(5.5, 0.5), Vec2(9.5, 0.5)).status, GridPathStatus::kInvalidStart);
  EXPECT_EQ(FindGridPath(g, Vec2(0.5, 0.5), Vec2(-1.0, 0.5)).status, GridPathStatus::kInvalidGoal);
  EXPECT_EQ(FindGridPath(g, Vec2(0.5, 0.5), Vec2(9.5, 0.5), Budget(1e9, 3)).status,
            GridPathStatus::kTimeout);
}

}  // namespace
}  // namespace stwp
