// Subgoal selection on the refined spline (docs/waypoints.md#subgoal-selection-and-st-wp).
#include "stwp/waypoints/subgoal_selector.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stwp/backend/initial_path.hpp"

namespace stwp {
namespace {

// A straight line along x from (0, 0) to (length, 0) at constant speed 1 m/s.
UniformBspline Line(double length) {
  std::vector<Vec2> points;
  std::vector<double> times;
  for (int k = 0; k <= 20; ++k) {
    points.emplace_back(length * k / 20.0, 0.0);
    times.push_back(length * k / 20.0);
  }
  return backend::SplineFromTimedPath(points, times, 0.2, Vec2(1.0, 0.0), Vec2::Zero());
}

TEST(SubgoalSelector, FurthestSampleInTheAnnulus) {
  const SubgoalSelector selector;
  const UniformBspline line = Line(8.0);
  const Subgoal s = selector.Select(line, Vec2(0.0, 0.0), Vec2(20.0, 0.0));
  EXPECT_EQ(s.reason, SubgoalReason::kAnnulus);
  const double d = s.point.norm();
  EXPECT_GT(d, 2.0);
  EXPECT_LT(d, 4.0);
  // Furthest: the next sample (0.1 s later) is outside the annulus.
  EXPECT_GE(line.Evaluate(s.time + 0.1).norm(), 4.0 - 1e-9);
}

TEST(SubgoalSelector, GoalWithinRadiusWins) {
  const SubgoalSelector selector;
  const Subgoal s = selector.Select(Line(8.0), Vec2(0.0, 0.0), Vec2(2.5, 1.0));
  EXPECT_EQ(s.reason, SubgoalReason::kGoal);
  EXPECT_TRUE(s.point == Vec2(2.5, 1.0));
}

TEST(SubgoalSelector, LastSampleWhenNothingQualifies) {
  const SubgoalSelector selector;
  const UniformBspline line = Line(1.5);  // never 2 m away
  const Subgoal s = selector.Select(line, Vec2(0.0, 0.0), Vec2(20.0, 0.0));
  EXPECT_EQ(s.reason, SubgoalReason::kLastSample);
  EXPECT_LT((s.point - line.Evaluate(line.duration())).norm(), 1e-12);
}

TEST(SubgoalSelector, IgnoresTheTraversedPart) {
  SubgoalOptions o;
  const SubgoalSelector selector(o);
  // Robot back at the start but 6 s already elapsed: the annulus samples lie before t = 6.
  const UniformBspline line = Line(8.0);
  const Subgoal s = selector.Select(line, Vec2(0.0, 0.0), Vec2(20.0, 0.0), 6.0);
  EXPECT_EQ(s.reason, SubgoalReason::kLastSample);
}

TEST(SubgoalSelector, SkipsSamplesHiddenByWalls) {
  // A corridor along x = 1.5 turning right at y = 7.5 over a block x in [3, 9], y in [0, 7].
  OccupancyGrid grid(200, 200, 0.05, Vec2::Zero());
  grid.FillPolygon({Vec2(3, 0), Vec2(9, 0), Vec2(9, 7), Vec2(3, 7)});
  const auto map = StaticMap::Build(std::move(grid), 0.3);
  std::vector<Vec2> points;
  std::vector<double> times;
  for (int k = 0; k <= 100; ++k) {
    const double s = 0.1 * k;  // arc length
    points.push_back(s <= 6.5 ? Vec2(1.5, 1.0 + s) : Vec2(1.5 + (s - 6.5), 7.5));
    times.push_back(s);
  }
  const UniformBspline path = backend::SplineFromTimedPath(points, times, 0.2, Vec2(0, 1), Vec2::Zero());
  const Vec2 robot(1.5, 4.0), goal(20.0, 20.0);
  const SubgoalSelector selector;
  const Subgoal blind = selector.Select(path, robot, goal);
  const Subgoal seeing = selector.Select(path, robot, goal, 0.0, map.get());
  // The reference rule's pick lies behind the block's corner; the line-of-sight pick does not.
  auto visible = [&](const Vec2& p) {
    for (double u = 0.0; u <= 1.0; u += 0.01) {
      if (map->esdf.Distance(robot + u * (p - robot)) < 0.1) return false;
    }
    return true;
  };
  EXPECT_EQ(blind.reason, SubgoalReason::kAnnulus);
  EXPECT_FALSE(visible(blind.point)) << blind.point.transpose();
  EXPECT_TRUE(visible(seeing.point)) << seeing.point.transpose();
  EXPECT_GT((seeing.point - robot).norm(), 2.0);
  EXPECT_LT(seeing.time, blind.time);
  SubgoalOptions off;
  off.require_line_of_sight = false;
  const Subgoal ignored = SubgoalSelector(off).Select(path, robot, goal, 0.0, map.get());
  EXPECT_TRUE(ignored.point == blind.point);
}

TEST(SubgoalSelector, AlongAPathCloseToAWallTheSubgoalMovesAhead) {
  // A wall along y = 0.9 (raw cells y >= 0.9); the path runs along y = 0.55, 0.35 m from it:
  // closer than robot radius + margin (0.4 m), as a refined path may be.
  OccupancyGrid grid(240, 60, 0.05, Vec2(-1.0, -1.5));
  grid.FillPolygon({Vec2(-1.0, 0.9), Vec2(11.0, 0.9), Vec2(11.0, 1.5), Vec2(-1.0, 1.5)});
  const auto map = StaticMap::Build(std::move(grid), 0.3);
  std::vector<Vec2> points;
  std::vector<double> times;
  for (int k = 0; k <= 80; ++k) {
    points.emplace_back(0.1 * k, 0.55);
    times.push_back(0.1 * k);
  }
  const UniformBspline path = backend::SplineFromTimedPath(points, times, 0.2, Vec2(1, 0), Vec2::Zero());
  const Vec2 robot(0.0, 0.55), goal(30.0, 0.55);
  ASSERT_LT(map->esdf.Distance(Vec2(4.0, 0.55)), 0.4);
  ASSERT_GT(map->esdf.Distance(Vec2(4.0, 0.55)), 0.3);
  const Subgoal s = SubgoalSelector().Select(path, robot, goal, 0.0, map.get());
  EXPECT_EQ(s.reason, SubgoalReason::kAnnulus);
  EXPECT_GT((s.point - robot).norm(), 2.0) << s.point.transpose();
  // A look that cuts through the wall is still refused: the same path bent over the wall.
  std::vector<Vec2> bent;
  for (int k = 0; k <= 80; ++k) {
    const double x = 0.1 * k;
    bent.emplace_back(x, x < 1.0 ? 0.55 : std::min(0.55 + 2.0 * (x - 1.0), 3.0));
  }
  const UniformBspline over = backend::SplineFromTimedPath(bent, times, 0.2, Vec2(1, 0), Vec2::Zero());
  const Subgoal t = SubgoalSelector().Select(over, robot, goal, 0.0, map.get());
  // The path runs into the wall, so it no longer lowers what the look must keep below the
  // robot's radius.
  for (double u = 0.0; u <= 1.0; u += 0.01) {
    EXPECT_GT(map->esdf.Distance(robot + u * (t.point - robot)), 0.29) << t.point.transpose();
  }
}

TEST(SubgoalSelector, NonFiniteInputIsATypedAnswerNotAHang) {
  const SubgoalSelector selector;
  OccupancyGrid grid(100, 100, 0.1, Vec2::Zero());
  const auto map = StaticMap::Build(std::move(grid), 0.3);
  const double nan = std::nan("");
  UniformBspline broken = Line(8.0);
  broken.mutable_control_points()(0, 3) = nan;  // as a diverged refinement leaves it
  const Vec2 robot(1.0, 1.0), goal(9.0, 1.0);
  for (const StaticMap* m : {static_cast<const StaticMap*>(nullptr), map.get()}) {
    const Subgoal s = selector.Select(broken, robot, goal, 0.0, m);
    EXPECT_EQ(s.reason, SubgoalReason::kInvalidInput);
    EXPECT_FALSE(s.point.allFinite()) << "the caller must fall back, not drive to it";
    EXPECT_EQ(selector.Select(Line(8.0), Vec2(nan, 1.0), goal, 0.0, m).reason,
              SubgoalReason::kInvalidInput);
    EXPECT_EQ(selector.Select(Line(8.0), robot, Vec2(9.0, nan), 0.0, m).reason,
              SubgoalReason::kInvalidInput);
    EXPECT_EQ(selector.Select(Line(8.0), robot, goal, nan, m).reason,
              SubgoalReason::kInvalidInput);
    EXPECT_EQ(selector.Select(UniformBspline(), robot, goal, 0.0, m).reason,
              SubgoalReason::kInvalidInput);
    // The same inputs made finite are answered as usual.
    EXPECT_NE(selector.Select(Line(8.0), robot, goal, 0.0, m).reason,
              SubgoalReason::kInvalidInput);
  }
  EXPECT_STREQ(ToString(SubgoalReason::kInvalidInput), "invalid_input");
}

TEST(SubgoalSelector, RejectsBadOptions) {
  SubgoalOptions o;
  o.horizon = 0.5;  // <= tolerance
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("horizon"), std::string::npos) << error;
  EXPECT_THROW(SubgoalSelector{o}, InputError);
  o = SubgoalOptions();
  o.sample_dt = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("sample_dt"), std::string::npos) << error;
  for (double lead : {0.0, -1.0, std::nan("")}) {
    o = SubgoalOptions();
    o.max_lead_time = lead;
    EXPECT_FALSE(o.IsValid(&error)) << lead;
    EXPECT_NE(error.find("max_lead_time"), std::string::npos) << error;
  }
}

TEST(SubgoalSelector, LeadTimeKeepsTheSubgoalInStepWithTheTrajectory) {
  const UniformBspline line = Line(8.0);  // 1 m/s along x
  const Vec2 goal(20.0, 0.0);
  SubgoalOptions o;
  o.max_lead_time = 1.5;
  const SubgoalSelector selector(o);
  // Robot at the start: nothing within 1.5 s lies in the (2, 4) m annulus, so the subgoal is
  // the last sample within the lead, not the reference rule's pick 4 m ahead.
  const Subgoal near = selector.Select(line, Vec2(0.0, 0.0), goal);
  EXPECT_EQ(near.reason, SubgoalReason::kVisible);
  EXPECT_LE(near.time, 1.5 + 1e-9);
  EXPECT_NEAR(near.point.x(), line.Evaluate(1.5).x(), 1e-9);
  EXPECT_GT(SubgoalSelector().Select(line, Vec2(0.0, 0.0), goal).point.x(), 3.0);
  // The lead counts from the robot's place on the trajectory (from_time), and a robot that
  // fell behind its trajectory gets a subgoal in the annulus again.
  const Subgoal later = selector.Select(line, Vec2(2.0, 0.0), goal, 3.0);
  EXPECT_LE(later.time, 4.5 + 1e-9);
  EXPECT_GE(later.time, 3.0);
  const Subgoal behind = selector.Select(line, Vec2(0.0, 0.0), goal, 2.0);
  EXPECT_EQ(behind.reason, SubgoalReason::kAnnulus);
  EXPECT_LE(behind.time, 3.5 + 1e-9);
  // With the map (line of sight on) the same cap applies.
  OccupancyGrid grid(240, 80, 0.05, Vec2(-1.0, -2.0));
  const auto map = StaticMap::Build(std::move(grid), 0.3);
  const Subgoal seen = selector.Select(line, Vec2(0.0, 0.0), goal, 0.0, map.get());
  EXPECT_EQ(seen.reason, SubgoalReason::kVisible);
  EXPECT_LE(seen.time, 1.5 + 1e-9);
}

}  // namespace
}  // namespace stwp
