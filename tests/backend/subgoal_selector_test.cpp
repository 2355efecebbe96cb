// Subgoal selection on the refined spline (SPEC §4).
#include "stwp/backend/subgoal_selector.hpp"

#include <gtest/gtest.h>

#include "stwp/backend/initial_path.hpp"

namespace stwp::backend {
namespace {

// A straight line along x from (0, 0) to (length, 0) at constant speed 1 m/s.
UniformBspline Line(double length) {
  std::vector<Vec2> points;
  std::vector<double> times;
  for (int k = 0; k <= 20; ++k) {
    points.emplace_back(length * k / 20.0, 0.0);
    times.push_back(length * k / 20.0);
  }
  return SplineFromTimedPath(points, times, 0.2, Vec2(1.0, 0.0), Vec2::Zero());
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
}

}  // namespace
}  // namespace stwp::backend
