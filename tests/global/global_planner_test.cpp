#include "stwp/global/global_planner.hpp"

#include <gtest/gtest.h>

#include "shared_data.hpp"

#include <cmath>

#include "stwp/core/map_io.hpp"
#include "stwp/global/polyline.hpp"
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

// The final plan, checked densely: collision-free against the inflated grid, speed and
// acceleration norms within the limits, starts at the start at the given velocity (up to the
// re-timing factor) and ends at the goal at rest; the dense path matches the spline.
void ExpectGoodPlan(const StaticMap& map, const GlobalPlan& plan, const Vec2& start,
                    const Vec2& goal, const GlobalPlannerOptions& o,
                    const RobotParams& robot = RobotParams()) {
  ASSERT_TRUE(plan.ok()) << plan.message;
  const UniformBspline& s = plan.trajectory;
  const double dt = 0.002;
  const double hit = FirstCollision(
      map.inflated, [&](double t) { return s.Evaluate(t); }, s.duration(), dt);
  EXPECT_LT(hit, 0.0) << "collides at t = " << hit << " (" << s.Evaluate(hit).transpose() << "); "
                      << plan.message;
  double max_v = 0.0, max_a = 0.0;
  for (double t = 0.0; t <= s.duration(); t += dt) {
    max_v = std::max(max_v, s.Velocity(t).norm());
    max_a = std::max(max_a, s.Acceleration(t).norm());
  }
  EXPECT_LE(max_v, robot.v_max + 1e-9);
  EXPECT_LE(max_a, robot.a_max + 1e-9);
  EXPECT_LT((s.Evaluate(0.0) - start).norm(), 1e-9);
  EXPECT_LT((s.Evaluate(s.duration()) - goal).norm(), 1e-9);
  EXPECT_LT(s.Velocity(s.duration()).norm(), 1e-9);
  ASSERT_GE(plan.path.size(), 2u);
  EXPECT_LT((plan.path.front() - start).norm(), 1e-9);
  EXPECT_LT((plan.path.back() - goal).norm(), 1e-9);
  for (std::size_t i = 1; i < plan.path.size(); ++i) {
    EXPECT_LE((plan.path[i] - plan.path[i - 1]).norm(), o.path_spacing + 1e-9);
  }
  EXPECT_NEAR(plan.duration, s.duration(), 1e-12);
  EXPECT_NEAR(plan.length, PolylineLength(plan.path), 1e-9);
  EXPECT_GE(plan.length, (goal - start).norm() - 1e-9);
}

TEST(GlobalPlannerOptions, Validation) {
  GlobalPlannerOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.path_spacing = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("path_spacing"), std::string::npos);
  o = GlobalPlannerOptions();
  o.smoothing.samples_per_span = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("samples_per_span"), std::string::npos);
  auto map = StaticMap::Build(MakeMaze(1, 3, 3), 0.3);
  EXPECT_THROW(GlobalPlanner(map, o), InputError);
  // What ties the smoother to the search is checked and named, never adjusted.
  o = GlobalPlannerOptions();
  o.smoothing.min_clearance = 0.6 * o.search.clearance;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("smoothing.min_clearance"), std::string::npos) << error;
  EXPECT_NE(error.find("search.clearance / 2"), std::string::npos) << error;
  EXPECT_THROW(GlobalPlanner(map, o), InputError);
  o = GlobalPlannerOptions();
  o.smoothing.safe_distance = 0.5 * o.smoothing.min_clearance;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("safe_distance"), std::string::npos) << error;
  o = GlobalPlannerOptions();
  o.smoothing.shortcut_clearance = 0.5 * o.smoothing.min_clearance;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("shortcut_clearance"), std::string::npos) << error;
  // The limits are the robot's.
  RobotParams robot;
  robot.a_max = 0.0;
  EXPECT_THROW(GlobalPlanner(map, GlobalPlannerOptions(), robot), InputError);
  // A nested field is named by its whole path, with its value.
  o = GlobalPlannerOptions();
  o.search.clearance = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("GlobalPlannerOptions.search.clearance = -1. Violated constraint", 0), 0u)
      << error;
}

TEST(HybridAStarStatus, NamesAreLowerSnakeCaseAndRoundTrip) {
  EXPECT_STREQ(ToString(HybridAStarStatus::kExact), "exact");
  EXPECT_STREQ(ToString(HybridAStarStatus::kNoPath), "no_path");
  EXPECT_STREQ(ToString(GridPathStatus::kInvalidStart), "invalid_start");
  for (const auto& row : kHybridAStarStatusNames) {
    HybridAStarStatus s = HybridAStarStatus::kTimeout;
    EXPECT_TRUE(FromName(ToString(row.value), kHybridAStarStatusNames, &s));
    EXPECT_EQ(s, row.value);
  }
}

TEST(GlobalPlanner, TheRobotsLimitsBoundThePlan) {
  // A slower robot than the default: the re-timed plan keeps its v_max and a_max.
  auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  RobotParams slow;
  slow.v_max = 0.5;
  slow.a_max = 0.4;
  GlobalPlanner planner(map, GlobalPlannerOptions(), slow);
  EXPECT_EQ(planner.robot().v_max, 0.5);
  const GlobalPlan plan = planner.Plan(OfficeStart(), OfficeGoal());
  ExpectGoodPlan(*map, plan, OfficeStart(), OfficeGoal(), planner.options(), slow);
  // Slower than the default robot's plan on the same route.
  const GlobalPlan fast = GlobalPlanner(map).Plan(OfficeStart(), OfficeGoal());
  ASSERT_TRUE(fast.ok()) << fast.message;
  EXPECT_GT(plan.duration, fast.duration);
}

TEST(GlobalPlanner, Map1AcrossTheMap) {
  auto map = LoadMap1();
  if (map == nullptr) STWP_REQUIRE_SHARED_DATA(testing::Map1Path());
  GlobalPlannerOptions o;
  GlobalPlanner planner(map, o);
  const Vec2 start(-3.0, 12.0), goal(23.0, 1.0);
  const GlobalPlan plan = planner.Plan(start, goal);
  ExpectGoodPlan(*map, plan, start, goal, o);
  EXPECT_EQ(plan.smoothing.outcome, SmoothingOutcome::kSmoothed) << plan.message;
  EXPECT_LE(plan.length, 1.15 * GridShortestPath(map->inflated, start, goal));
}

TEST(GlobalPlanner, OfficeRoute) {
  auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  GlobalPlannerOptions o;
  GlobalPlanner planner(map, o);
  const GlobalPlan plan = planner.Plan(OfficeStart(), OfficeGoal());
  ExpectGoodPlan(*map, plan, OfficeStart(), OfficeGoal(), o);
  EXPECT_LE(plan.length, 1.15 * GridShortestPath(map->inflated, OfficeStart(), OfficeGoal()));
}

void RandomPairs(const std::shared_ptr<const StaticMap>& map, std::uint64_t seed, int pairs) {
  GlobalPlannerOptions o;
  GlobalPlanner planner(map, o);
  std::mt19937_64 rng = MakeRng(seed, 0, "planner pairs");
  int done = 0;
  while (done < pairs) {
    const Vec2 a = RandomFreePoint(*map, rng, 0.1), b = RandomFreePoint(*map, rng, 0.1);
    if ((a - b).norm() < 3.0) continue;
    const double reference = GridShortestPath(map->inflated, a, b);
    if (!std::isfinite(reference)) continue;
    ++done;
    SCOPED_TRACE("pair " + std::to_string(done));
    const GlobalPlan plan = planner.Plan(a, b, Vec2::Zero(), Budget(5.0, 500000));
    ExpectGoodPlan(*map, plan, a, b, o);
    EXPECT_LE(plan.length, 1.15 * reference + 0.3) << "reference " << reference;
  }
}

TEST(GlobalPlanner, Map1RandomPairs) {
  auto map = LoadMap1();
  if (map == nullptr) STWP_REQUIRE_SHARED_DATA(testing::Map1Path());
  RandomPairs(map, 11, 8);
}

TEST(GlobalPlanner, OfficeRandomPairs) {
  RandomPairs(StaticMap::Build(MakeOfficeMap(), 0.3), 12, 5);
}

TEST(GlobalPlanner, MazeRandomPairs) {
  for (std::uint64_t seed : {21, 22}) {
    SCOPED_TRACE("maze seed " + std::to_string(seed));
    RandomPairs(StaticMap::Build(MakeMaze(seed, 8, 6), 0.3), seed, 4);
  }
}

TEST(GlobalPlanner, MovingStartAndFailuresPropagate) {
  auto map = StaticMap::Build(MakeMaze(23, 6, 4), 0.3);
  GlobalPlannerOptions o;
  GlobalPlanner planner(map, o);
  const Vec2 a = MazeCellCenter(0, 0), b = MazeCellCenter(5, 3);
  const GlobalPlan moving = planner.Plan(a, b, Vec2(0.4, 0.0));
  ASSERT_TRUE(moving.ok()) << moving.message;
  // Re-timing only slows down: the start velocity keeps its direction.
  const Vec2 v0 = moving.trajectory.Velocity(0.0);
  EXPECT_NEAR(v0.y(), 0.0, 1e-9);
  EXPECT_GT(v0.x(), 0.0);
  EXPECT_LE(v0.x(), 0.4 + 1e-9);
  const GlobalPlan bad = planner.Plan(a, Vec2(-10.0, 0.0));
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.status, HybridAStarStatus::kInvalidGoal);
  EXPECT_FALSE(bad.HasPath());
}

TEST(GlobalPlanner, SmoothingOffStillFeasible) {
  auto map = StaticMap::Build(MakeMaze(24, 6, 4), 0.3);
  GlobalPlannerOptions o;
  o.smoothing.optimize = false;
  GlobalPlanner planner(map, o);
  const Vec2 a = MazeCellCenter(0, 0), b = MazeCellCenter(5, 3);
  const GlobalPlan plan = planner.Plan(a, b);
  ExpectGoodPlan(*map, plan, a, b, o);
}

// Our banded Levenberg-Marquardt (the default) and Ceres' trust-region solver minimise the
// same smoothing problem: on a 0.05 m maze and a 1 m room map both keep the optimised spline,
// reach final costs within 20 % of each other, and give paths of nearly the same length.
TEST(GlobalPlanner, BandedSolverAgreesWithCeres) {
  const OccupancyGrid rooms = LoadMovingAiMap(
      testing::WriteTextFile("banded_rooms.map", testing::MovingAiRoomsText(4, 3, 3, 6)), 1.0);
  const std::vector<std::shared_ptr<const StaticMap>> maps = {
      StaticMap::Build(MakeMaze(26, 6, 4), 0.3), StaticMap::Build(rooms, 0.3)};
  const std::vector<std::pair<Vec2, Vec2>> queries = {
      {MazeCellCenter(0, 0), MazeCellCenter(5, 3)}, {Vec2(1.5, 1.5), Vec2(19.5, 19.5)}};
  for (std::size_t m = 0; m < maps.size(); ++m) {
    GlobalPlannerOptions banded, ceres;
    ceres.smoothing.linear_solver = SmootherLinearSolver::kEigenSparseCholesky;
    GlobalPlanner a(maps[m], banded), b(maps[m], ceres);
    const auto& [start, goal] = queries[m];
    const GlobalPlan pa = a.Plan(start, goal), pb = b.Plan(start, goal);
    ASSERT_TRUE(pa.ok()) << pa.message;
    ASSERT_TRUE(pb.ok()) << pb.message;
    EXPECT_EQ(pa.smoothing.outcome, SmoothingOutcome::kSmoothed) << pa.message;
    EXPECT_EQ(pb.smoothing.outcome, SmoothingOutcome::kSmoothed) << pb.message;
    EXPECT_NEAR(pa.smoothing.final_cost, pb.smoothing.final_cost,
                0.2 * std::max(pa.smoothing.final_cost, pb.smoothing.final_cost) + 1e-6)
        << "map " << m;
    EXPECT_NEAR(pa.length, pb.length, 0.01 * pb.length) << "map " << m;
    ExpectGoodPlan(*maps[m], pa, start, goal, banded);
  }
}

TEST(GlobalPlanner, SameInputsSameOutput) {
  auto map = StaticMap::Build(MakeMaze(25, 6, 4), 0.3);
  GlobalPlanner planner(map);
  const Vec2 a = MazeCellCenter(0, 0), b = MazeCellCenter(5, 3);
  const GlobalPlan p1 = planner.Plan(a, b), p2 = planner.Plan(a, b);
  ASSERT_TRUE(p1.ok());
  EXPECT_EQ(p1.trajectory.control_points(), p2.trajectory.control_points());
  EXPECT_EQ(p1.trajectory.ts(), p2.trajectory.ts());
}

}  // namespace
}  // namespace stwp
