// The path distance field (GridDistanceField) and what RunEpisode does with it: unreachable
// goals and invalid starts end at t = 0 with a named status, and the no-progress detector
// fires, tells the generator and is recorded.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "rooms.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp {
namespace {

constexpr double kRes = 0.05;

/// A free room [0, w] x [0, h] with a one-cell border wall, and optionally a full-height
/// wall at x = wall_x with a gap [gap_lo, gap_hi] in y (no gap when gap_hi <= gap_lo).
OccupancyGrid Room(double w, double h, double wall_x = -1.0, double gap_lo = 0.0,
                   double gap_hi = 0.0) {
  OccupancyGrid g = testing::WalledRoom(w, h, kRes);
  const int ny = g.height();
  if (wall_x > 0.0) {
    const int wx = static_cast<int>(wall_x / kRes);
    for (int y = 0; y < ny; ++y) {
      const double cy = (y + 0.5) * kRes;
      if (gap_hi > gap_lo && cy > gap_lo && cy < gap_hi) continue;
      for (int x = wx; x < wx + 3; ++x) g.set(x, y, Cell::kOccupied);
    }
  }
  return g;
}

Scenario MakeScenario(const Vec2& start, const Vec2& goal) {
  Scenario s;
  s.name = "progress";
  s.start = start;
  s.goal = goal;
  return s;
}

/// Drives straight at the subgoal (turn, then go).
class Straight : public LocalPlanner {
 public:
  std::string name() const override { return "straight"; }
  VelocityCommand Act(const LocalObservation& o) override {
    const Vec2 d = o.subgoal - o.robot.position;
    VelocityCommand c;
    const double err = WrapAngle(std::atan2(d.y(), d.x()) - o.robot.yaw);
    c.omega = std::clamp(2.0 * err, -1.0, 1.0);
    c.v = std::abs(err) < 0.3 ? std::min(o.params.v_max, d.norm()) : 0.0;
    return c;
  }
};

/// Sends the robot to a fixed point; counts OnNoProgress calls and then moves the subgoal.
class Stubborn : public WaypointGenerator {
 public:
  explicit Stubborn(Vec2 hold, Vec2 after) : hold_(hold), after_(after) {}
  std::string name() const override { return "stubborn"; }
  void Reset(std::shared_ptr<const StaticMap>, const Vec2&, const Vec2& goal) override {
    goal_ = goal;
  }
  WaypointReport Update(const WaypointQuery&) override {
    WaypointReport r;
    r.subgoal = calls_ == 0 ? hold_ : after_;
    r.subgoal_is_goal = calls_ > 0 && (after_ - goal_).norm() < 1e-9;
    return r;
  }
  std::string OnNoProgress(const WaypointQuery& q) override {
    ++calls_;
    last_time_ = q.time;
    return "moved the subgoal";
  }
  int calls_ = 0;
  double last_time_ = -1.0;

 private:
  Vec2 hold_, after_, goal_ = Vec2::Zero();
};

TEST(GridDistanceField, EqualsTheGridPathLengthOnRandomGrids) {
  std::mt19937_64 rng = MakeRng(7, 0, "distance_field");
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyGrid g(40, 30, 0.1, Vec2(-1.0, 2.0));
    for (int y = 0; y < g.height(); ++y)
      for (int x = 0; x < g.width(); ++x)
        if (UniformReal(rng, 0.0, 1.0) < 0.25) g.set(x, y, Cell::kOccupied);
    const Vec2i gc(UniformIndex(rng, g.width()), UniformIndex(rng, g.height()));
    g.set(gc.x(), gc.y(), Cell::kFree);
    const Vec2 goal = g.CellToWorld(gc.x(), gc.y());
    const GridDistanceField field(g, goal, 0.0);
    ASSERT_TRUE(field.has_seed());
    for (int q = 0; q < 30; ++q) {
      const int x = UniformIndex(rng, g.width()), y = UniformIndex(rng, g.height());
      if (g.IsBlocked(x, y)) continue;
      const Vec2 p = g.CellToWorld(x, y);
      const GridPathResult path = FindGridPath(g, p, goal);
      const double d = field.At(p, 0.0);
      if (path.ok()) {
        // The A* counts steps between cell centres: res per straight, res sqrt(2) per diagonal.
        double steps = 0.0;
        for (std::size_t i = 1; i < path.cells.size(); ++i) {
          steps += (path.cells[i] - path.cells[i - 1]).cast<double>().norm();
        }
        EXPECT_NEAR(d, steps * g.resolution(), 1e-4) << "trial " << trial;
      } else {
        EXPECT_TRUE(std::isinf(d)) << "trial " << trial << ": reachable by the field only";
      }
    }
  }
}

TEST(GridDistanceField, MeasuresAroundWallsAndIsInfiniteBehindThem) {
  // A wall at x = 5 with a gap at y in (7, 8): the way from (3, 2) to (8, 2) goes through it.
  const OccupancyGrid open = Room(10.0, 10.0, 5.0, 7.0, 8.0);
  const GridDistanceField field(open, Vec2(8.0, 2.0), 0.5);
  const double d = field.At(Vec2(3.0, 2.0));
  EXPECT_GT(d, 2.0 * std::hypot(2.1, 5.5));  // at least via the gap, straight
  EXPECT_LT(d, 1.1 * 2.0 * std::hypot(2.1, 5.5) + 1.0);
  const OccupancyGrid closed = Room(10.0, 10.0, 5.0);
  const GridDistanceField none(closed, Vec2(8.0, 2.0), 0.5);
  EXPECT_TRUE(none.has_seed());
  EXPECT_TRUE(std::isinf(none.At(Vec2(3.0, 2.0))));
  EXPECT_NEAR(none.At(Vec2(8.0, 2.0)), 0.0, kRes * std::sqrt(2.0) + 1e-6);  // via the nearest cell centre
}

TEST(RunEpisodeOutcomes, UnreachableGoalEndsAtTimeZero) {
  auto map = StaticMap::Build(Room(10.0, 10.0, 5.0), 0.3);
  Straight local;
  const EpisodeResult r =
      RunEpisode(MakeScenario(Vec2(2.0, 5.0), Vec2(8.0, 5.0)), map, nullptr, &local, {}, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kUnreachable) << r.message;
  EXPECT_EQ(r.time, 0.0);
  EXPECT_NE(r.message.find("no path"), std::string::npos) << r.message;
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.success_lt3);
  // A gap narrower than the robot (0.5 m < 0.6 m) is no way through either.
  auto narrow = StaticMap::Build(Room(10.0, 10.0, 5.0, 4.75, 5.25), 0.3);
  EXPECT_EQ(RunEpisode(MakeScenario(Vec2(2.0, 5.0), Vec2(8.0, 5.0)), narrow, nullptr, &local,
                       {}, 1)
                .status,
            EpisodeStatus::kUnreachable);
  // With the check off, the same scene runs to its time limit.
  SimOptions off;
  off.check_reachable = false;
  off.time_limit = 5.0;
  EXPECT_EQ(RunEpisode(MakeScenario(Vec2(2.0, 5.0), Vec2(8.0, 5.0)), map, nullptr, &local, off, 1)
                .status,
            EpisodeStatus::kTimeout);
}

TEST(RunEpisodeOutcomes, StartOrGoalInAWallIsNamed) {
  auto map = StaticMap::Build(Room(10.0, 10.0, 5.0, 2.0, 8.0), 0.3);
  Straight local;
  const EpisodeResult start =
      RunEpisode(MakeScenario(Vec2(5.05, 1.0), Vec2(8.0, 5.0)), map, nullptr, &local, {}, 1);
  EXPECT_EQ(start.status, EpisodeStatus::kInvalidStart) << start.message;
  EXPECT_NE(start.message.find("robot.start_pos"), std::string::npos) << start.message;
  const EpisodeResult goal =
      RunEpisode(MakeScenario(Vec2(2.0, 5.0), Vec2(20.0, 5.0)), map, nullptr, &local, {}, 1);
  EXPECT_EQ(goal.status, EpisodeStatus::kInvalidGoal) << goal.message;
  EXPECT_EQ(std::string(ToString(goal.status)), "invalid_goal");
}

TEST(RunEpisodeOutcomes, NoProgressIsDetectedToldAndRecorded) {
  auto map = StaticMap::Build(Room(10.0, 6.0), 0.3);
  Straight local;
  // The generator holds the robot at its start until told; then it sends it to the goal.
  Stubborn generator(Vec2(2.0, 3.0), Vec2(8.0, 3.0));
  SimOptions o;
  o.stuck_after_s = 4.0;
  o.time_limit = 60.0;
  const EpisodeResult r =
      RunEpisode(MakeScenario(Vec2(2.0, 3.0), Vec2(8.0, 3.0)), map, &generator, &local, o, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kSuccess) << r.message;
  ASSERT_EQ(r.stuck_events.size(), 1u);
  EXPECT_EQ(generator.calls_, 1);
  EXPECT_NEAR(r.stuck_events[0].time, 4.0, 0.11);
  EXPECT_NEAR(r.stuck_events[0].since_progress_s, 4.0, 0.11);
  EXPECT_EQ(r.stuck_events[0].reaction, "moved the subgoal");
  EXPECT_NEAR(r.stuck_events[0].distance_to_goal, 6.0, 0.1);  // to the goal point
  EXPECT_GE(r.max_still_s, 3.9);
  EXPECT_FALSE(r.frozen);
  const std::string json = EpisodeResultToJson(r, false);
  EXPECT_NE(json.find("\"stuck_events\""), std::string::npos);
  EXPECT_NE(json.find("moved the subgoal"), std::string::npos);
  // Off: the same robot waits until the time limit, and that timeout is a frozen one.
  Stubborn never(Vec2(2.0, 3.0), Vec2(8.0, 3.0));
  o.stuck_after_s = 0.0;
  o.time_limit = 40.0;
  const EpisodeResult frozen =
      RunEpisode(MakeScenario(Vec2(2.0, 3.0), Vec2(8.0, 3.0)), map, &never, &local, o, 1);
  EXPECT_EQ(frozen.status, EpisodeStatus::kTimeout);
  EXPECT_TRUE(frozen.stuck_events.empty());
  EXPECT_EQ(never.calls_, 0);
  EXPECT_TRUE(frozen.frozen);
  EXPECT_NEAR(frozen.max_still_s, 40.0, 0.11);
}

/// Drives at the subgoal but stops when an obstacle is within 1 m.
class Cautious : public Straight {
 public:
  VelocityCommand Act(const LocalObservation& o) override {
    VelocityCommand c = Straight::Act(o);
    for (const Obstacle& ob : o.obstacles)
      if ((ob.position - o.robot.position).norm() - ob.radius < 1.0) c.v = 0.0;
    return c;
  }
};

/// The goal, always.
class ToGoal : public WaypointGenerator {
 public:
  std::string name() const override { return "to-goal"; }
  void Reset(std::shared_ptr<const StaticMap>, const Vec2&, const Vec2& goal) override {
    goal_ = goal;
  }
  WaypointReport Update(const WaypointQuery&) override {
    WaypointReport r;
    r.subgoal = goal_;
    r.subgoal_is_goal = true;
    return r;
  }

 private:
  Vec2 goal_ = Vec2::Zero();
};

TEST(RunEpisodeOutcomes, ADoorBlockedForGoodEndsAsBlocked) {
  // One door at y in (4, 5.2) in the wall at x = 5; an obstacle waits in it for a watcher the
  // robot never reaches.
  auto map = StaticMap::Build(Room(10.0, 10.0, 5.0, 4.0, 5.2), 0.3);
  Scenario s = MakeScenario(Vec2(2.0, 4.6), Vec2(8.0, 4.6));
  s.watchers = {Watcher{"never", Vec2(9.0, 9.0), 0.1}};
  DynamicObstacle parked;
  parked.name = "parked";
  parked.path = {Vec2(5.1, 4.6), Vec2(5.1, 4.7)};
  parked.triggers = {"never"};
  s.dynamic_obstacles = {parked};
  Cautious local;
  ToGoal generator;
  SimOptions o;
  o.stuck_after_s = 5.0;
  const EpisodeResult r = RunEpisode(s, map, &generator, &local, o, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kBlocked) << ToString(r.status) << ": " << r.message;
  EXPECT_EQ(r.stuck_events.size(), 3u);
  EXPECT_LT(r.time, 20.0);
  EXPECT_NE(r.message.find("standing still"), std::string::npos) << r.message;
  // With two doors the way round stays open: stuck, but not blocked.
  auto two = StaticMap::Build(Room(10.0, 10.0, 5.0, 4.0, 5.2), 0.3);
  OccupancyGrid raw = two->raw;
  for (int y = static_cast<int>(7.0 / kRes); y < static_cast<int>(8.4 / kRes); ++y)
    for (int x = 100; x < 103; ++x) raw.set(x, y, Cell::kFree);
  o.time_limit = 40.0;
  const EpisodeResult open =
      RunEpisode(s, StaticMap::Build(std::move(raw), 0.3), &generator, &local, o, 1);
  EXPECT_EQ(open.status, EpisodeStatus::kTimeout) << ToString(open.status);
  EXPECT_GE(open.stuck_events.size(), 3u);
  // Off: the first case runs to the limit too.
  o.blocked_after_stuck = 0;
  EXPECT_EQ(RunEpisode(s, map, &generator, &local, o, 1).status, EpisodeStatus::kTimeout);
}

TEST(RunEpisodeOutcomes, BothSuccessRulesFollowTheCollisionCount) {
  // Success (the paper, < 2 collisions) implies the authors' rule (< 3 collisions).
  auto map = StaticMap::Build(Room(10.0, 6.0), 0.3);
  Straight local;
  Scenario s = MakeScenario(Vec2(2.0, 3.0), Vec2(8.0, 3.0));
  for (int n = 0; n <= 3; ++n) {
    SCOPED_TRACE(n);
    s.dynamic_obstacles.clear();
    // n obstacles waiting on the straight line (watchers never fire).
    s.watchers = {Watcher{"never", Vec2(100.0, 100.0), 0.1}};
    for (int i = 0; i < n; ++i) {
      DynamicObstacle o;
      o.name = "o" + std::to_string(i);
      o.radius = 0.2;
      o.speed = 0.1;
      o.path = {Vec2(3.5 + 1.2 * i, 3.0), Vec2(3.5 + 1.2 * i, 3.1)};
      o.triggers = {"never"};
      s.dynamic_obstacles.push_back(o);
    }
    SimOptions o;
    o.time_limit = 30.0;
    const EpisodeResult r = RunEpisode(s, map, nullptr, &local, o, 1);
    ASSERT_TRUE(r.reached_goal) << r.message;
    EXPECT_EQ(r.collisions, n);
    EXPECT_EQ(r.success, n < 2);
    EXPECT_EQ(r.success_lt3, n < 3);
  }
}

}  // namespace
}  // namespace stwp
