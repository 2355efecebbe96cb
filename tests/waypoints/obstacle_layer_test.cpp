// The obstacle layer (parked obstacles as temporary static obstacles) and what the baseline
// generators do with it: park after a still spell, clear on motion, when seen gone or after
// the decay; plan around parked obstacles, through them when nothing else is left.
#include "stwp/waypoints/obstacle_layer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rooms.hpp"
#include "stwp/waypoints/waypoint_generators.hpp"

namespace stwp {
namespace {

constexpr double kRes = 0.05;

/// 12 x 8 m room split by a wall at x = 6 with two doors: A at y in (1.5, 2.7), B at
/// y in (5.3, 6.5).
std::shared_ptr<const StaticMap> TwoDoorMap() {
  OccupancyGrid g = testing::WalledRoom(12.0, 8.0, kRes);
  for (int y = 0; y < g.height(); ++y) {
    const double cy = (y + 0.5) * kRes;
    const bool door = (cy > 1.5 && cy < 2.7) || (cy > 5.3 && cy < 6.5);
    if (!door)
      for (int x = 119; x < 123; ++x) g.set(x, y, Cell::kOccupied);
  }
  return StaticMap::Build(std::move(g), 0.3);
}

const Vec2 kDoorA(6.05, 2.1), kDoorB(6.05, 5.9);

WaypointQuery Query(double t, const Vec2& robot, std::vector<Obstacle> obstacles) {
  WaypointQuery q;
  q.time = t;
  q.robot.position = robot;
  q.obstacles = std::move(obstacles);
  q.sensing_range = 3.5;
  return q;
}

Obstacle MakeObstacle(int id, const Vec2& p, const Vec2& v = Vec2::Zero()) {
  Obstacle o;
  o.id = id;
  o.position = p;
  o.velocity = v;
  o.radius = 0.3;
  return o;
}

double MaxY(const std::vector<Vec2>& path) {
  double y = -1e9;
  for (const Vec2& p : path) y = std::max(y, p.y());
  return y;
}

TEST(ObstacleLayer, ParksAfterAStillSpellAndClearsWhenItMoves) {
  ObstacleLayer layer;
  layer.Reset(TwoDoorMap());
  const Vec2 robot(4.0, 2.0);
  bool changed = false;
  for (double t = 0.0; t < 2.95; t += 0.1) {
    changed |= layer.Update(Query(t, robot, {MakeObstacle(4, kDoorA)}));
  }
  EXPECT_FALSE(changed);
  EXPECT_TRUE(layer.parked().empty());
  EXPECT_EQ(layer.map(), layer.base());
  EXPECT_TRUE(layer.Update(Query(3.0, robot, {MakeObstacle(4, kDoorA)})));
  ASSERT_EQ(layer.parked().size(), 1u);
  EXPECT_EQ(layer.parked()[0].id, 4);
  EXPECT_NE(layer.map(), layer.base());
  // The parked disc is in the layered map, not in the base map.
  EXPECT_TRUE(layer.map()->raw.IsBlockedWorld(kDoorA));
  EXPECT_FALSE(layer.base()->raw.IsBlockedWorld(kDoorA));
  EXPECT_NE(layer.Describe().find("#4"), std::string::npos) << layer.Describe();
  EXPECT_FALSE(layer.Update(Query(3.1, robot, {MakeObstacle(4, kDoorA + Vec2(0.02, 0.0))})));
  // It moves: cleared at once.
  EXPECT_TRUE(layer.Update(Query(3.2, robot, {MakeObstacle(4, kDoorA, Vec2(0.3, 0.0))})));
  EXPECT_TRUE(layer.parked().empty());
  EXPECT_EQ(layer.map(), layer.base());
}

TEST(ObstacleLayer, ClearsWhatTheRobotSeesGoneAndWhatDecayed) {
  ObstacleLayerOptions o;
  o.decay_s = 10.0;
  ObstacleLayer layer(o);
  layer.Reset(TwoDoorMap());
  for (double t = 0.0; t <= 3.01; t += 0.1)
    layer.Update(Query(t, Vec2(4.0, 2.0), {MakeObstacle(1, kDoorA)}));
  ASSERT_EQ(layer.parked().size(), 1u);
  // Out of sight (robot far away): kept until the decay.
  EXPECT_FALSE(layer.Update(Query(5.0, Vec2(1.0, 7.0), {})));
  EXPECT_EQ(layer.parked().size(), 1u);
  EXPECT_TRUE(layer.Update(Query(13.1, Vec2(1.0, 7.0), {})));
  EXPECT_TRUE(layer.parked().empty());
  // Parked again; then the robot stands next to the empty place: gone.
  for (double t = 20.0; t <= 23.01; t += 0.1)
    layer.Update(Query(t, Vec2(4.0, 2.0), {MakeObstacle(1, kDoorA)}));
  ASSERT_EQ(layer.parked().size(), 1u);
  EXPECT_TRUE(layer.Update(Query(23.5, Vec2(5.0, 2.0), {})));
  EXPECT_TRUE(layer.parked().empty());
}

TEST(ObstacleLayer, DisabledNeverParks) {
  ObstacleLayerOptions o;
  o.enabled = false;
  ObstacleLayer layer(o);
  layer.Reset(TwoDoorMap());
  for (double t = 0.0; t < 10.0; t += 0.1)
    EXPECT_FALSE(layer.Update(Query(t, Vec2(4.0, 2.0), {MakeObstacle(1, kDoorA)})));
  EXPECT_TRUE(layer.parked().empty());
}

TEST(ObstacleLayer, InvalidOptionsAreNamed) {
  ObstacleLayerOptions o;
  o.park_after_s = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("ObstacleLayerOptions::park_after_s"), std::string::npos) << error;
  EXPECT_THROW(ObstacleLayer{o}, InputError);
}

TEST(LayeredGlobalPlanner, GoesRoundAParkedObstacleAndThroughWhenNothingElseIsLeft) {
  LayeredGlobalPlanner planner(DefaultBaselinePlannerOptions(), ObstacleLayerOptions(),
                               RobotParams());
  planner.Reset(TwoDoorMap());
  const Vec2 start(3.0, 2.0), goal(9.0, 2.0);
  GlobalPlan direct = planner.Plan(start, goal, Vec2::Zero(), Budget());
  ASSERT_TRUE(direct.ok()) << direct.message;
  EXPECT_LT(MaxY(direct.path), 4.0) << "the direct route is through door A";
  for (double t = 0.0; t <= 3.01; t += 0.1)
    planner.Observe(Query(t, start, {MakeObstacle(2, kDoorA)}));
  ASSERT_EQ(planner.layer().parked().size(), 1u);
  EXPECT_TRUE(planner.layer().Blocks(direct.path, start));
  std::string note;
  GlobalPlan around = planner.Plan(start, goal, Vec2::Zero(), Budget(), &note);
  ASSERT_TRUE(around.ok()) << around.message;
  EXPECT_GT(MaxY(around.path), 5.0) << "the detour is through door B";
  EXPECT_FALSE(planner.layer().Blocks(around.path, start));
  EXPECT_EQ(planner.map(), planner.layer().map());
  EXPECT_NE(note.find("planned around"), std::string::npos) << note;
  // Both doors parked: no route round; the plan goes through them on the map alone.
  for (double t = 4.0; t <= 7.01; t += 0.1)
    planner.Observe(Query(t, Vec2(5.0, 4.0), {MakeObstacle(2, kDoorA), MakeObstacle(3, kDoorB)}));
  ASSERT_EQ(planner.layer().parked().size(), 2u);
  GlobalPlan through = planner.Plan(start, goal, Vec2::Zero(), Budget(), &note);
  EXPECT_TRUE(through.ok()) << through.message;
  EXPECT_EQ(planner.map(), planner.base());
  EXPECT_NE(note.find("no route around"), std::string::npos) << note;
}

TEST(LayeredGlobalPlanner, CountsAWallClockCapOnlyWhenItRanOut) {
  int caps = 0;
  CountWallClockCap(Budget(1e9, 10), &caps);
  EXPECT_EQ(caps, 0);
  CountWallClockCap(Budget(0.0, 10), &caps);
  EXPECT_EQ(caps, 1);
  CountWallClockCap(Budget(0.0, 10), nullptr);  // no counter: nothing to do
}

TEST(SpatialHorizonWaypoints, ReplansRoundAParkedObstacleInTheDoorway) {
  SpatialHorizonWaypoints sh;
  const Vec2 start(3.0, 2.0), goal(9.0, 2.0);
  sh.Reset(TwoDoorMap(), start, goal);
  WaypointReport r = sh.Update(Query(0.0, start, {}));
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_LT(MaxY(sh.plan().path), 4.0);
  bool replanned = false;
  for (double t = 0.1; t <= 3.21; t += 0.1) {
    r = sh.Update(Query(t, start, {MakeObstacle(7, kDoorA)}));
    if (r.reason.find("obstacle layer changed") != std::string::npos) replanned = true;
  }
  EXPECT_TRUE(replanned);
  EXPECT_EQ(sh.layer().parked().size(), 1u);
  EXPECT_GT(MaxY(sh.plan().path), 5.0) << "SH-WP still plans through the parked obstacle";
  // The obstacle leaves: the plan comes back to door A.
  for (double t = 3.3; t <= 3.61; t += 0.1)
    r = sh.Update(
        Query(t, start, {MakeObstacle(7, kDoorA + Vec2(0.0, -0.4 * (t - 3.2)), Vec2(0.0, -0.4))}));
  EXPECT_TRUE(sh.layer().parked().empty());
  EXPECT_LT(MaxY(sh.plan().path), 4.0);
  // No progress: a replan from where the robot is, reported by the next Update.
  const std::string reaction = sh.OnNoProgress(Query(10.0, Vec2(4.0, 3.0), {}));
  EXPECT_NE(reaction.find("global replan from (4, 3)"), std::string::npos) << reaction;
  r = sh.Update(Query(10.1, Vec2(4.0, 3.0), {}));
  EXPECT_TRUE(r.global_replanned);
  EXPECT_NE(r.reason.find("no progress"), std::string::npos) << r.reason;
}

TEST(SubsamplingWaypoints, ReplansRoundAParkedObstacleAndOnNoProgress) {
  SubsamplingWaypoints sub;
  const Vec2 start(3.0, 2.0), goal(9.0, 2.0);
  sub.Reset(TwoDoorMap(), start, goal);
  sub.Update(Query(0.0, start, {}));
  ASSERT_TRUE(sub.plan().ok());
  for (double t = 0.1; t <= 3.21; t += 0.1) sub.Update(Query(t, start, {MakeObstacle(7, kDoorA)}));
  EXPECT_GT(MaxY(sub.plan().path), 5.0);
  double max_wp_y = -1.0;
  for (const Vec2& w : sub.waypoints()) max_wp_y = std::max(max_wp_y, w.y());
  EXPECT_GT(max_wp_y, 4.0) << "the waypoints follow the detour";
  const std::string reaction = sub.OnNoProgress(Query(5.0, start, {MakeObstacle(7, kDoorA)}));
  EXPECT_NE(reaction.find("global replan"), std::string::npos) << reaction;
}

TEST(GoalOnly, GivesTheGoalAndNothingElse) {
  GoalOnly g;
  g.Reset(TwoDoorMap(), Vec2(3.0, 2.0), Vec2(9.0, 2.0));
  for (int i = 0; i < 3; ++i) {
    const WaypointReport r =
        g.Update(Query(0.1 * i, Vec2(3.0 + i, 2.0), {MakeObstacle(1, kDoorA)}));
    EXPECT_EQ(r.subgoal, Vec2(9.0, 2.0));
    EXPECT_TRUE(r.subgoal_is_goal);
    EXPECT_EQ(r.subgoal_changed, i == 0);
    EXPECT_FALSE(r.global_replanned);
  }
  EXPECT_EQ(g.OnNoProgress(Query(5.0, Vec2(3.0, 2.0), {})), "none");
}

}  // namespace
}  // namespace stwp
