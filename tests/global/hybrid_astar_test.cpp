#include "stwp/global/hybrid_astar.hpp"

#include <gtest/gtest.h>

#include "shared_data.hpp"

#include <cmath>

#include "stwp/sim/office_map.hpp"
#include "test_worlds.hpp"

namespace stwp {
namespace {

using testing::FirstCollision;
using testing::GridShortestPath;
using testing::LoadMap1;
using testing::MakeMaze;
using testing::MazeCellCenter;
using testing::RandomFreePoint;

// Dense properties of a hybrid A* trajectory: collision-free against the inflated grid at a
// step far finer than the planner's samples, |v| <= robot.v_max, per-axis |u| <= robot.a_max, starts at
// the start, ends at the goal at rest.
void ExpectFeasible(const StaticMap& map, const HybridAStarResult& r,
                    const RobotParams& robot = RobotParams()) {
  const PolynomialTrajectory& traj = r.trajectory;
  ASSERT_FALSE(traj.empty());
  const double dt = 0.002;
  const double hit = FirstCollision(
      map.inflated, [&](double t) { return traj.Position(t); }, traj.duration(), dt);
  EXPECT_LT(hit, 0.0) << "collides at t = " << hit << " at (" << traj.Position(hit).transpose()
                      << ")";
  double max_speed = 0.0, max_accel = 0.0;
  for (double t = 0.0; t <= traj.duration(); t += dt) {
    max_speed = std::max(max_speed, traj.Velocity(t).norm());
    max_accel = std::max(max_accel, traj.Acceleration(t).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(max_speed, robot.v_max + 1e-6);
  EXPECT_LE(max_accel, robot.a_max + 1e-6);
  EXPECT_LT((traj.Position(0.0) - r.start_used).norm(), 1e-9);
  const Vec2 end = traj.Position(traj.duration());
  EXPECT_GE(traj.Length(), (end - r.start_used).norm() - 1e-9);
  if (r.status == HybridAStarStatus::kExact) {
    EXPECT_LT((traj.Position(traj.duration()) - r.goal_used).norm(), 1e-9);
    EXPECT_LT(traj.Velocity(traj.duration()).norm(), 1e-9);
  }
}

std::shared_ptr<const StaticMap> Maze(std::uint64_t seed) {
  return StaticMap::Build(MakeMaze(seed, 8, 6), 0.3);
}

TEST(HybridAStarOptions, DefaultsAreValidAndBadFieldsAreNamed) {
  HybridAStarOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.epsilon = 0.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("epsilon"), std::string::npos) << error;
  o = HybridAStarOptions();
  o.accel_levels = 4;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("accel_levels"), std::string::npos) << error;
  o = HybridAStarOptions();
  o.tau = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("tau"), std::string::npos) << error;
  o = HybridAStarOptions();
  o.shot_time_scales = {};
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(HybridAStar, RejectsInvalidOptionsAndEmptyMap) {
  auto map = Maze(1);
  HybridAStarOptions o;
  o.tau = -1.0;
  EXPECT_THROW(HybridAStar(map, o), InputError);
  RobotParams robot;
  robot.v_max = -1.0;  // the limits are the robot's
  EXPECT_THROW(HybridAStar(map, HybridAStarOptions(), robot), InputError);
  EXPECT_THROW(HybridAStar(nullptr, HybridAStarOptions()), InputError);
}

TEST(HybridAStar, Map1AcrossTheMap) {
  auto map = LoadMap1();
  if (map == nullptr) STWP_REQUIRE_SHARED_DATA(testing::Map1Path());
  HybridAStarOptions o;
  HybridAStar planner(map, o);
  const Vec2 start(-3.0, 12.0), goal(23.0, 1.0);
  const HybridAStarResult r = planner.Plan(start, Vec2::Zero(), goal);
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  ExpectFeasible(*map, r);
  const double reference = GridShortestPath(map->inflated, start, goal);
  EXPECT_LE(r.trajectory.Length(), 1.15 * reference);
}

// Seeded random reachable pairs on map1 and on mazes: every one succeeds and is feasible.
void RandomPairs(const std::shared_ptr<const StaticMap>& map, std::uint64_t seed, int pairs,
                 double min_separation) {
  HybridAStarOptions o;
  HybridAStar planner(map, o);
  std::mt19937_64 rng = MakeRng(seed, 0, "pairs");
  int tried = 0;
  while (tried < pairs) {
    const Vec2 a = RandomFreePoint(*map, rng, 0.1), b = RandomFreePoint(*map, rng, 0.1);
    if ((a - b).norm() < min_separation) continue;
    const double reference = GridShortestPath(map->inflated, a, b);
    if (!std::isfinite(reference)) continue;  // different components: not a reachable pair
    ++tried;
    SCOPED_TRACE("pair " + std::to_string(tried) + ": (" + std::to_string(a.x()) + ", " +
                 std::to_string(a.y()) + ") -> (" + std::to_string(b.x()) + ", " +
                 std::to_string(b.y()) + ")");
    const HybridAStarResult r = planner.Plan(a, Vec2::Zero(), b, Budget(5.0, 500000));
    ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
    ExpectFeasible(*map, r);
    EXPECT_LE(r.trajectory.Length(), 1.15 * reference + 0.3) << "reference " << reference;
  }
}

TEST(HybridAStar, Map1RandomPairsSucceed) {
  auto map = LoadMap1();
  if (map == nullptr) STWP_REQUIRE_SHARED_DATA(testing::Map1Path());
  RandomPairs(map, 7, 12, 5.0);
}

TEST(HybridAStar, OfficeRouteAndRandomPairs) {
  auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  HybridAStarOptions o;
  HybridAStar planner(map, o);
  const HybridAStarResult r = planner.Plan(OfficeStart(), Vec2::Zero(), OfficeGoal());
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  ExpectFeasible(*map, r);
  EXPECT_LE(r.trajectory.Length(),
            1.15 * GridShortestPath(map->inflated, OfficeStart(), OfficeGoal()));
  RandomPairs(map, 5, 8, 5.0);
}

TEST(HybridAStar, MazeRandomPairsSucceed) {
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("maze seed " + std::to_string(seed));
    RandomPairs(Maze(seed), seed, 5, 3.0);
  }
}

TEST(HybridAStar, MazeCornerToCorner) {
  auto map = Maze(4);
  HybridAStarOptions o;
  HybridAStar planner(map, o);
  const Vec2 start = MazeCellCenter(0, 0), goal = MazeCellCenter(7, 5);
  const HybridAStarResult r = planner.Plan(start, Vec2::Zero(), goal);
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  ExpectFeasible(*map, r);
  EXPECT_LE(r.trajectory.Length(), 1.15 * GridShortestPath(map->inflated, start, goal));
}

TEST(HybridAStar, MovingStartKeepsItsVelocity) {
  auto map = Maze(5);
  HybridAStarOptions o;
  HybridAStar planner(map, o);
  const Vec2 v0(0.0, 0.5);
  const HybridAStarResult r =
      planner.Plan(MazeCellCenter(0, 0), v0, MazeCellCenter(3, 3), Budget(5.0));
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  EXPECT_LT((r.trajectory.Velocity(0.0) - v0).norm(), 1e-12);
  ExpectFeasible(*map, r);
  // Faster than v_max is an invalid start, not a silent clamp.
  EXPECT_EQ(planner.Plan(MazeCellCenter(0, 0), Vec2(2.0, 0.0), MazeCellCenter(3, 3)).status,
            HybridAStarStatus::kInvalidStart);
}

TEST(HybridAStar, SameInputsSameResult) {
  auto map = Maze(6);
  HybridAStar planner(map, HybridAStarOptions());
  const HybridAStarResult a =
      planner.Plan(MazeCellCenter(0, 0), Vec2::Zero(), MazeCellCenter(7, 5));
  const HybridAStarResult b =
      planner.Plan(MazeCellCenter(0, 0), Vec2::Zero(), MazeCellCenter(7, 5));
  ASSERT_EQ(a.status, HybridAStarStatus::kExact);
  EXPECT_EQ(a.expansions, b.expansions);
  EXPECT_EQ(a.cost, b.cost);
  ASSERT_EQ(a.trajectory.segments().size(), b.trajectory.segments().size());
  EXPECT_EQ(a.trajectory.Position(a.trajectory.duration() * 0.5),
            b.trajectory.Position(b.trajectory.duration() * 0.5));
}

// A room split by a wall: the goal is unreachable.
std::shared_ptr<const StaticMap> SplitRoom() {
  OccupancyGrid grid(200, 100, 0.05, Vec2::Zero(), Cell::kFree);
  grid.FillPolygon({Vec2(4.9, 0.0), Vec2(5.1, 0.0), Vec2(5.1, 5.0), Vec2(4.9, 5.0)});
  return StaticMap::Build(grid, 0.3);
}

TEST(HybridAStar, UnreachableGoalIsNoPathWithoutSearching) {
  auto map = SplitRoom();
  HybridAStar planner(map, HybridAStarOptions());
  const HybridAStarResult r = planner.Plan(Vec2(2.0, 2.5), Vec2::Zero(), Vec2(8.0, 2.5));
  EXPECT_EQ(r.status, HybridAStarStatus::kNoPath) << r.message;
  EXPECT_EQ(r.expansions, 0);
  EXPECT_TRUE(r.trajectory.empty());
}

TEST(HybridAStar, UnreachableGoalWithoutPrecheckExhaustsTheSpace) {
  auto map = SplitRoom();
  HybridAStarOptions o;
  o.connectivity_check = false;
  HybridAStar planner(map, o);
  // The search runs out of nodes in the start half; it must end (not hang) and say so.
  const HybridAStarResult r =
      planner.Plan(Vec2(2.0, 2.5), Vec2::Zero(), Vec2(8.0, 2.5), Budget(30.0, 1000000));
  EXPECT_EQ(r.status, HybridAStarStatus::kApproximate) << r.message;
  ASSERT_FALSE(r.trajectory.empty());
  // The nearest reachable point is at the wall.
  const Vec2 end = r.trajectory.Position(r.trajectory.duration());
  EXPECT_LT(end.x(), 4.9 - 0.3);
  EXPECT_GT(end.x(), 4.0);
  ExpectFeasible(*map, r);
}

TEST(HybridAStar, BudgetGivesTimeout) {
  auto map = Maze(7);
  HybridAStar planner(map, HybridAStarOptions());
  const HybridAStarResult r =
      planner.Plan(MazeCellCenter(0, 0), Vec2::Zero(), MazeCellCenter(7, 5), Budget(1e9, 3));
  EXPECT_EQ(r.status, HybridAStarStatus::kTimeout) << r.message;
  EXPECT_EQ(r.expansions, 3);
}

TEST(HybridAStar, EndpointsInWallsFollowThePolicy) {
  auto map = Maze(8);
  const Vec2 free_start = MazeCellCenter(0, 0), free_goal = MazeCellCenter(2, 2);
  // A point inside the outer wall at the bottom left, and one just off it.
  const Vec2 wall_start(0.05, 0.8);
  ASSERT_TRUE(map->inflated.IsBlockedWorld(wall_start));
  HybridAStarOptions reject;
  HybridAStar a(map, reject);
  EXPECT_EQ(a.Plan(wall_start, Vec2::Zero(), free_goal).status, HybridAStarStatus::kInvalidStart);
  EXPECT_EQ(a.Plan(free_start, Vec2::Zero(), wall_start).status, HybridAStarStatus::kInvalidGoal);
  EXPECT_EQ(a.Plan(Vec2(-5.0, 1.0), Vec2::Zero(), free_goal).status,
            HybridAStarStatus::kInvalidStart);
  EXPECT_EQ(a.Plan(free_start, Vec2::Zero(), Vec2(1e3, 1.0)).status,
            HybridAStarStatus::kInvalidGoal);
  EXPECT_EQ(a.Plan(free_start, Vec2::Zero(), Vec2(std::nan(""), 1.0)).status,
            HybridAStarStatus::kInvalidGoal);

  HybridAStarOptions nudge;
  nudge.start_policy = EndpointPolicy::kNearestFree;
  nudge.goal_policy = EndpointPolicy::kNearestFree;
  HybridAStar b(map, nudge);
  const HybridAStarResult r1 = b.Plan(wall_start, Vec2::Zero(), free_goal);
  ASSERT_EQ(r1.status, HybridAStarStatus::kExact) << r1.message;
  EXPECT_TRUE(r1.start_adjusted);
  EXPECT_FALSE(r1.goal_adjusted);
  EXPECT_TRUE(b.IsFree(r1.start_used));
  EXPECT_LE((r1.start_used - wall_start).norm(), nudge.nudge_max_distance);
  EXPECT_NE(r1.message.find("start moved"), std::string::npos) << r1.message;
  ExpectFeasible(*map, r1);
  const HybridAStarResult r2 = b.Plan(free_start, Vec2::Zero(), wall_start);
  ASSERT_EQ(r2.status, HybridAStarStatus::kExact) << r2.message;
  EXPECT_TRUE(r2.goal_adjusted);
  EXPECT_TRUE(b.IsFree(r2.goal_used));
  ExpectFeasible(*map, r2);
  // Deep inside a large block there is no free point within the nudge radius.
  OccupancyGrid grid(100, 100, 0.05, Vec2::Zero(), Cell::kFree);
  grid.FillPolygon({Vec2(0.0, 0.0), Vec2(3.0, 0.0), Vec2(3.0, 3.0), Vec2(0.0, 3.0)});
  HybridAStar c(StaticMap::Build(grid, 0.3), nudge);
  EXPECT_EQ(c.Plan(Vec2(1.0, 1.0), Vec2::Zero(), Vec2(4.5, 4.5)).status,
            HybridAStarStatus::kInvalidStart);
}

TEST(HybridAStar, VelocityBinsAndExpansionLog) {
  auto map = Maze(9);
  HybridAStarOptions o;
  o.velocity_bins = 4;
  o.record_expansions = true;
  HybridAStar planner(map, o);
  const HybridAStarResult r =
      planner.Plan(MazeCellCenter(0, 0), Vec2::Zero(), MazeCellCenter(5, 4), Budget(10.0));
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  ExpectFeasible(*map, r);
  EXPECT_EQ(static_cast<std::int64_t>(r.expansions_log.size()), r.expansions);
  for (const ExpansionRecord& e : r.expansions_log) EXPECT_TRUE(planner.IsFree(e.position));
}

TEST(HybridAStar, StartAtGoalIsExact) {
  auto map = Maze(10);
  HybridAStar planner(map, HybridAStarOptions());
  const Vec2 p = MazeCellCenter(1, 1);
  const HybridAStarResult r = planner.Plan(p, Vec2::Zero(), p);
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  EXPECT_LT((r.trajectory.Position(r.trajectory.duration()) - p).norm(), 1e-9);
}

TEST(HybridAStar, CertificateDoesNotChangeResults) {
  auto map = Maze(11);
  HybridAStarOptions with, without;
  without.distance_certificate = false;
  HybridAStar a(map, with), b(map, without);
  const Vec2 s = MazeCellCenter(0, 0), g = MazeCellCenter(7, 5);
  const HybridAStarResult ra = a.Plan(s, Vec2::Zero(), g), rb = b.Plan(s, Vec2::Zero(), g);
  ASSERT_EQ(ra.status, HybridAStarStatus::kExact);
  EXPECT_EQ(ra.expansions, rb.expansions);
  EXPECT_EQ(ra.cost, rb.cost);
}

}  // namespace
}  // namespace stwp
