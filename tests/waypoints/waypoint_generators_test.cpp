#include "stwp/waypoints/waypoint_generators.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stwp/global/polyline.hpp"
#include "test_worlds.hpp"

namespace stwp {
namespace {

// A U-shaped corridor whose legs (centre lines y = 0 and y = 3.5) are 3.5 m apart: from the
// bottom leg the top leg is within the SH-WP annulus, behind a 2.3 m wall.
std::shared_ptr<const StaticMap> UCorridor() {
  static auto map = StaticMap::Build(
      testing::MakeCorridor({Vec2(0, 0), Vec2(12, 0), Vec2(12, 3.5), Vec2(0, 3.5)}, 1.2), 0.3);
  return map;
}
const Vec2 kUStart(0.3, 0.0), kUGoal(0.3, 3.5);

WaypointQuery QueryAt(const Vec2& p, double time) {
  WaypointQuery q;
  q.time = time;
  q.robot.position = p;
  return q;
}

// Moves a holonomic point towards the subgoal at 1 m/s for dt.
Vec2 Step(const Vec2& p, const Vec2& subgoal, double dt) {
  const Vec2 d = subgoal - p;
  const double n = d.norm();
  return n <= dt ? subgoal : Vec2(p + d / n * dt);
}

TEST(SubsamplingWaypoints, WaypointsEveryThreeMetresAlongThePath) {
  SubsamplingWaypoints sub;
  sub.Reset(UCorridor(), kUStart, kUGoal);
  ASSERT_TRUE(sub.plan().ok()) << sub.plan().message;
  const std::vector<Vec2>& w = sub.waypoints();
  ASSERT_GE(w.size(), 3u);
  EXPECT_EQ(w.back(), kUGoal);
  // Arc length of each waypoint along the path is a multiple of 3 m.
  const std::vector<Vec2>& path = sub.plan().path;
  double arc = 0.0;
  std::size_t next = 0;
  for (std::size_t i = 1; i < path.size() && next + 1 < w.size(); ++i) {
    const double seg = (path[i] - path[i - 1]).norm();
    // Is w[next] on this segment?
    const Vec2 a = path[i - 1], b = path[i];
    const double t = std::clamp((w[next] - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    if ((a + t * (b - a) - w[next]).norm() < 1e-6) {
      EXPECT_NEAR(arc + t * seg, 3.0 * (next + 1), 1e-6);
      ++next;
    }
    arc += seg;
  }
  EXPECT_EQ(next + 1, w.size());
}

TEST(SubsamplingWaypoints, AdvancesAndSwitchesToTheGoal) {
  SubsamplingWaypointsOptions options;
  SubsamplingWaypoints sub(options);
  sub.Reset(UCorridor(), kUStart, kUGoal);
  Vec2 p = kUStart;
  int previous_index = -1, replans = 0;
  bool reached = false;
  for (int k = 0; k < 600 && !reached; ++k) {
    const WaypointReport r = sub.Update(QueryAt(p, 0.1 * k));
    ASSERT_TRUE(r.ok()) << r.reason;
    replans += r.global_replanned ? 1 : 0;
    EXPECT_GE(sub.current_index(), previous_index);
    if (sub.current_index() != previous_index) {
      EXPECT_TRUE(r.subgoal_changed) << r.reason;
    }
    if (k > 0 && sub.current_index() != previous_index) {
      EXPECT_NE(r.reason.find("advanced"), std::string::npos) << r.reason;
    }
    previous_index = sub.current_index();
    if ((p - kUGoal).norm() <= options.goal_radius) {
      EXPECT_TRUE(r.subgoal_is_goal);
      EXPECT_EQ(r.subgoal, kUGoal);
    }
    if (!r.subgoal_is_goal) {
      EXPECT_GT((p - r.subgoal).norm(), options.reach_radius - 1e-9);
    }
    p = Step(p, r.subgoal, 0.1);
    reached = (p - kUGoal).norm() < 1e-6;
  }
  EXPECT_TRUE(reached);
  EXPECT_EQ(replans, 1);  // only the initial plan (reported on the first call)
  EXPECT_EQ(sub.current_index(), static_cast<int>(sub.waypoints().size()) - 1);
}

TEST(SubsamplingWaypoints, UpdateBeforeResetAndFailedPlan) {
  SubsamplingWaypoints sub;
  const WaypointReport none = sub.Update(QueryAt(Vec2(1, 1), 0.0));
  EXPECT_FALSE(none.ok());
  // Goal outside the map: the plan fails and the goal itself is the only waypoint.
  sub.Reset(UCorridor(), kUStart, Vec2(100.0, 100.0));
  const WaypointReport r = sub.Update(QueryAt(kUStart, 0.0));
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.global_replanned);
  EXPECT_NE(r.reason.find("failed"), std::string::npos) << r.reason;
  EXPECT_EQ(r.subgoal, Vec2(100.0, 100.0));
  SubsamplingWaypointsOptions bad;
  bad.spacing = 0.0;
  EXPECT_THROW(SubsamplingWaypoints{bad}, InputError);
}

TEST(SpatialHorizonWaypoints, SubgoalInTheAnnulusAndGoalNearTheEnd) {
  SpatialHorizonWaypointsOptions options;
  SpatialHorizonWaypoints sh(options);
  sh.Reset(UCorridor(), kUStart, kUGoal);
  ASSERT_TRUE(sh.plan().ok()) << sh.plan().message;
  Vec2 p = kUStart;
  bool reached = false;
  double last_arc = -1.0;
  int corner_calls = 0;
  for (int k = 0; k < 600 && !reached; ++k) {
    const WaypointReport r = sh.Update(QueryAt(p, 0.1 * k));
    ASSERT_TRUE(r.ok()) << r.reason;
    if (k > 0) {
      EXPECT_FALSE(r.global_replanned) << r.reason;
    }
    const double d = (r.subgoal - p).norm();
    if ((p - kUGoal).norm() <= options.goal_radius) {
      EXPECT_TRUE(r.subgoal_is_goal);
      EXPECT_EQ(r.subgoal, kUGoal);
    } else {
      // In the annulus, except at corners: then the subgoal ends the visible part of the path
      // (the next path point is hidden from the robot).
      const std::vector<Vec2>& path = sh.plan().path;
      const auto it = std::find(path.begin(), path.end(), r.subgoal);
      ASSERT_NE(it, path.end());
      if (d <= options.horizon - options.tolerance) {
        ++corner_calls;
        ASSERT_NE(it + 1, path.end());
        // Hidden for the robot's disc (plus the margin, capped at the robot's own clearance)
        // swept towards the next path point: some point of the sweep, 1/500 of it apart, puts
        // that disc over a blocked square (exact point test against the squares).
        const StaticMap& m = *UCorridor();
        const double clearance = m.SightClearance(p, m.robot_radius + options.line_of_sight_margin);
        bool hidden = false;
        for (int j = 0; j <= 500 && !hidden; ++j) {
          hidden = !m.DiscClear(p + (j / 500.0) * (*(it + 1) - p), clearance);
        }
        EXPECT_TRUE(hidden) << "subgoal " << d << " m away while more of the path is visible";
      }
      EXPECT_LT(d, options.horizon + options.tolerance);
      // It only moves forward along the path ...
      const double arc = PolylineLength(std::vector<Vec2>(path.begin(), it + 1));
      EXPECT_GE(arc, last_arc - 1e-9);
      last_arc = arc;
      // ... and is never behind a wall.
      const double visible = std::min(0.1, UCorridor()->esdf.Distance(p));
      for (double s = 0.0; s <= 1.0; s += 0.01) {
        EXPECT_GE(UCorridor()->esdf.Distance(p + s * (r.subgoal - p)), visible - 1e-9);
      }
    }
    p = Step(p, r.subgoal, 0.1);
    reached = (p - kUGoal).norm() < 1e-6;
  }
  EXPECT_TRUE(reached);
  EXPECT_EQ(sh.replans(), 0);
  EXPECT_LT(corner_calls, 100);  // a few seconds around the two corners, not the whole way
}

TEST(SpatialHorizonWaypoints, LiteralRuleLooksThroughTheWall) {
  // The reference SH-WP rule without the line-of-sight check picks a point of the top leg, behind
  // the wall, when the robot starts the bottom leg.
  SpatialHorizonWaypointsOptions literal;
  literal.require_line_of_sight = false;
  SpatialHorizonWaypoints sh(literal);
  sh.Reset(UCorridor(), kUStart, kUGoal);
  const WaypointReport r = sh.Update(QueryAt(kUStart, 0.0));
  EXPECT_GT(r.subgoal.y(), 2.0);
  SpatialHorizonWaypoints seeing;
  seeing.Reset(UCorridor(), kUStart, kUGoal);
  EXPECT_LT(seeing.Update(QueryAt(kUStart, 0.0)).subgoal.y(), 1.0);
}

TEST(SpatialHorizonWaypoints, ReplansWhenTheRobotLeavesTheAnnulus) {
  // An open room with a pillar: the robot is pushed 5 m sideways off the path.
  OccupancyGrid grid(400, 300, 0.05, Vec2::Zero(), Cell::kFree);
  grid.FillCircle(Vec2(10.0, 7.5), 1.0);
  auto map = StaticMap::Build(grid, 0.3);
  SpatialHorizonWaypointsOptions options;
  options.min_replan_interval = 1.0;
  SpatialHorizonWaypoints sh(options);
  const Vec2 start(2.0, 7.5), goal(18.0, 7.5);
  sh.Reset(map, start, goal);
  const WaypointReport first = sh.Update(QueryAt(start, 0.0));
  ASSERT_TRUE(first.ok()) << first.reason;
  EXPECT_TRUE(first.global_replanned);  // the initial plan is reported once
  EXPECT_EQ(sh.replans(), 0);
  const WaypointReport second = sh.Update(QueryAt(start + Vec2(0.5, 0.0), 0.5));
  EXPECT_FALSE(second.global_replanned);
  // Off the path: every path point is more than 4 m away.
  const Vec2 off(6.0, 13.5);
  const WaypointReport r = sh.Update(QueryAt(off, 2.0));
  EXPECT_TRUE(r.global_replanned);
  EXPECT_EQ(sh.replans(), 1);
  EXPECT_NE(r.reason.find("replanned"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.ok()) << r.reason;
  EXPECT_LT((sh.plan().path.front() - off).norm(), 1e-9);  // the new plan starts at the robot
  const double d = (r.subgoal - off).norm();
  EXPECT_GT(d, 2.0);
  EXPECT_LT(d, 4.0);
  // Pushed off again at once: no replan within min_replan_interval; the old subgoal stays.
  const WaypointReport again = sh.Update(QueryAt(Vec2(18.0, 1.0), 2.5));
  EXPECT_FALSE(again.global_replanned);
  EXPECT_FALSE(again.ok());
  EXPECT_EQ(again.subgoal, r.subgoal);
  EXPECT_EQ(sh.replans(), 1);
  // After the interval it replans.
  const WaypointReport later = sh.Update(QueryAt(Vec2(18.0, 1.0), 3.5));
  EXPECT_TRUE(later.global_replanned);
  EXPECT_EQ(sh.replans(), 2);
}

TEST(SpatialHorizonWaypoints, StartInAWallIsNudged) {
  // Replans start wherever the robot is, possibly inside the inflated wall band.
  SpatialHorizonWaypoints sh;
  const Vec2 start(0.3, 0.45);  // 0.15 m from the corridor wall: inside the inflation
  ASSERT_TRUE(UCorridor()->inflated.IsBlockedWorld(start));
  sh.Reset(UCorridor(), start, kUGoal);
  EXPECT_TRUE(sh.plan().ok()) << sh.plan().message;
  EXPECT_TRUE(sh.plan().search.start_adjusted);
  SpatialHorizonWaypointsOptions bad;
  bad.horizon = 0.5;
  EXPECT_THROW(SpatialHorizonWaypoints{bad}, InputError);
}

}  // namespace
}  // namespace stwp
