// PlanFrontend with a static map: no drive segment of a returned path brings the robot disc
// into a wall (checked every centimetre against the ESDF and the raw grid), alone and
// together with moving obstacles.
#include <gtest/gtest.h>

#include <cmath>

#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/frontend/frontend.hpp"

namespace stwp {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 10 m x 8 m, 5 cm cells, origin (-2, -4): the robot starts at the origin.
OccupancyGrid EmptyGrid() { return OccupancyGrid(200, 160, 0.05, Vec2(-2.0, -4.0)); }

void AddBox(OccupancyGrid* grid, double x0, double y0, double x1, double y1) {
  grid->FillPolygon({Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)});
}

// Smallest wall clearance (ESDF - robot radius) along the actions, every centimetre; also
// counts the samples whose centre lies in a blocked cell of the raw grid.
double MinWallClearance(const FrontendResult& r, const StaticMap& map, int* in_wall = nullptr) {
  double worst = INFINITY;
  if (in_wall) *in_wall = 0;
  for (const FrontendAction& a : r.actions) {
    const double length = (a.end - a.start).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / 0.01)));
    for (int i = 0; i <= n; ++i) {
      const Vec2 p = a.start + (a.end - a.start) * (static_cast<double>(i) / n);
      worst = std::min(worst, map.esdf.Distance(p) - map.robot_radius);
      if (in_wall && map.raw.IsBlockedWorld(p)) ++*in_wall;
    }
  }
  return worst;
}

// Robot position at time t along the actions.
Vec2 PositionAt(const FrontendResult& r, const Vec2& start, double t) {
  Vec2 p = start;
  for (const FrontendAction& a : r.actions) {
    if (t < a.start_time) break;
    const double moving = t - a.start_time - a.turn_duration;
    if (moving <= 0.0 || a.v == 0.0) {
      p = a.start;
    } else if (moving >= a.drive_duration) {
      p = a.end;
    } else {
      p = a.start + (a.end - a.start).normalized() * (a.v * moving);
    }
  }
  return p;
}

double MinObstacleMargin(const FrontendResult& r, const FrontendQuery& q,
                         const FrontendOptions& opt) {
  double worst = INFINITY;
  for (double t = 0.0; t <= r.path_duration + 1e-12; t += 0.002) {
    const Vec2 p = PositionAt(r, q.robot.position, t);
    for (const Obstacle& o : q.obstacles) {
      const double safe = RobotParams().radius + o.radius + opt.search.safety_margin;
      worst = std::min(worst, (p - o.PositionAt(t)).norm() - safe);
    }
  }
  return worst;
}

TEST(PlanFrontendWalls, GoesAroundAWallItCannotCross) {
  OccupancyGrid grid = EmptyGrid();
  AddBox(&grid, 1.4, -4.0, 1.6, 0.8);  // a wall across the straight line, open above y = 0.8
  const auto map = StaticMap::Build(grid, 0.3);
  FrontendQuery q;
  q.target = Vec2(3.0, 0.0);
  q.map = map.get();
  const FrontendOptions opt;
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  int in_wall = -1;
  EXPECT_GE(MinWallClearance(r, *map, &in_wall), -1e-9);
  EXPECT_EQ(in_wall, 0);
  // It must have gone over the end of the wall.
  double max_y = -INFINITY;
  for (const TimedPoint& p : r.path) max_y = std::max(max_y, p.p.y());
  EXPECT_GT(max_y, 0.8 + 0.3);
  // Without the map the same query goes straight through.
  q.map = nullptr;
  const FrontendResult blind = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(blind.status, FrontendStatus::kReached);
  EXPECT_LT(MinWallClearance(blind, *map, &in_wall), 0.0);
  EXPECT_GT(in_wall, 0);
}

TEST(PlanFrontendWalls, ClosedWallIsNeverCrossed) {
  OccupancyGrid grid = EmptyGrid();
  AddBox(&grid, 1.4, -4.0, 1.6, 4.0);  // wall from edge to edge
  const auto map = StaticMap::Build(grid, 0.3);
  FrontendQuery q;
  q.target = Vec2(3.0, 0.5);
  q.map = map.get();
  const FrontendOptions opt;
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt, Budget(2.0, 2000));
  EXPECT_NE(r.status, FrontendStatus::kReached) << r.BriefReport();
  int in_wall = -1;
  EXPECT_GE(MinWallClearance(r, *map, &in_wall), -1e-9);
  EXPECT_EQ(in_wall, 0);
  for (const TimedPoint& p : r.path) EXPECT_LT(p.p.x(), 1.4 - 0.3 + 1e-9);
}

TEST(PlanFrontendWalls, ClippedTargetInAWallIsPulledBack) {
  OccupancyGrid grid = EmptyGrid();
  AddBox(&grid, 3.3, -4.0, 3.8, 4.0);  // the target clipped to 3.5 m lands in this wall
  const auto map = StaticMap::Build(grid, 0.3);
  FrontendQuery q;
  q.target = Vec2(7.0, 0.0);
  q.map = map.get();
  const FrontendOptions opt;
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  EXPECT_TRUE(r.target_clipped);
  EXPECT_TRUE(map->IsFree(r.target));
  EXPECT_NEAR(r.target.y(), 0.0, 1e-9);  // still on the line to the real target
  EXPECT_LT(r.target.x(), 3.3 - 0.3 + 1e-9);
  EXPECT_GT(r.target.x(), 3.3 - 0.3 - 0.1);
  EXPECT_GE(MinWallClearance(r, *map), -1e-9);
}

TEST(PlanFrontendWalls, StartOutsideTheMapIsInvalid) {
  const auto map = StaticMap::Build(EmptyGrid(), 0.3);
  FrontendQuery q;
  q.robot.position = Vec2(-5.0, 0.0);
  q.target = Vec2(0.0, 0.0);
  q.map = map.get();
  EXPECT_EQ(PlanFrontend(q, RobotParams(), FrontendOptions()).status, FrontendStatus::kInvalidStart);
}

TEST(PlanFrontendWalls, StartTouchingAWallEscapes) {
  OccupancyGrid grid = EmptyGrid();
  AddBox(&grid, 0.15, -4.0, 0.5, 4.0);  // the robot disc overlaps this wall at the start
  const auto map = StaticMap::Build(grid, 0.3);
  FrontendQuery q;
  q.target = Vec2(-1.5, 1.0);
  q.map = map.get();
  const FrontendOptions opt;
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  EXPECT_TRUE(r.start_in_collision);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  const double start = map->esdf.Distance(q.robot.position) - map->robot_radius;
  EXPECT_LT(start, 0.0);
  EXPECT_GE(MinWallClearance(r, *map), start - opt.search.escape_allowance - 1e-9);
}

TEST(PlanFrontendWalls, RandomWallsAndObstaclesAreRespected) {
  const FrontendOptions opt;
  int reached = 0;
  for (int seed = 0; seed < 60; ++seed) {
    auto rng = MakeRng(99, static_cast<std::uint64_t>(seed), "walls_scene");
    OccupancyGrid grid = EmptyGrid();
    const int boxes = 1 + static_cast<int>(UniformIndex(rng, 5));
    for (int b = 0; b < boxes; ++b) {
      const double x = UniformReal(rng, -2.0, 6.0), y = UniformReal(rng, -4.0, 4.0);
      const double w = UniformReal(rng, 0.1, 2.0), h = UniformReal(rng, 0.1, 2.0);
      AddBox(&grid, x, y, x + w, y + h);
    }
    // Keep the start clear of walls (the escape case has its own test).
    grid.FillCircle(Vec2::Zero(), 0.5, Cell::kFree);
    const auto map = StaticMap::Build(grid, 0.3);
    FrontendQuery q;
    q.robot.yaw = UniformReal(rng, -kPi, kPi);
    q.target = Vec2(UniformReal(rng, -1.5, 5.5), UniformReal(rng, -3.5, 3.5));
    q.map = map.get();
    const int n = static_cast<int>(UniformIndex(rng, 15));
    for (int i = 0; i < n; ++i) {
      Obstacle o;
      o.id = i;
      const double a = UniformReal(rng, -kPi, kPi);
      const double d = UniformReal(rng, 1.0, 3.5);
      o.position = d * Vec2(std::cos(a), std::sin(a));
      const double h = UniformReal(rng, -kPi, kPi);
      o.velocity = UniformReal(rng, 0.0, 1.0) * Vec2(std::cos(h), std::sin(h));
      q.obstacles.push_back(o);
    }
    const FrontendResult r = PlanFrontend(q, RobotParams(), opt, Budget(2.0, 500));
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + r.BriefReport());
    ASSERT_NE(r.status, FrontendStatus::kInvalidInput);
    ASSERT_NE(r.status, FrontendStatus::kInvalidStart);
    ASSERT_FALSE(r.start_in_collision);
    int in_wall = -1;
    EXPECT_GE(MinWallClearance(r, *map, &in_wall), -1e-9);
    EXPECT_EQ(in_wall, 0);
    EXPECT_GE(MinObstacleMargin(r, q, opt), -1e-6);
    reached += r.status == FrontendStatus::kReached;
  }
  EXPECT_GT(reached, 10);  // only a guard against a search that never gets anywhere
}

}  // namespace
}  // namespace stwp
