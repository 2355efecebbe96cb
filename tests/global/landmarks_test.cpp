#include "stwp/global/landmarks.hpp"

#include <gtest/gtest.h>

#include "shared_data.hpp"

#include <cmath>

#include "stwp/global/global_planner.hpp"
#include "test_worlds.hpp"

namespace stwp {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Invariants of every landmark list: the goal is last (and only there), consecutive
// landmarks (starting from the start) are more than D_th apart, and no other landmark lies
// within the goal exclusion distance.
void ExpectInvariants(const std::vector<Landmark>& landmarks, const Vec2& start, const Vec2& goal,
                      const LandmarkOptions& o) {
  ASSERT_FALSE(landmarks.empty());
  EXPECT_EQ(landmarks.back().position, goal);
  EXPECT_EQ(landmarks.back().reason, LandmarkReason::kGoal);
  Vec2 previous = start;
  for (std::size_t i = 0; i + 1 < landmarks.size(); ++i) {
    EXPECT_NE(landmarks[i].reason, LandmarkReason::kGoal);
    EXPECT_GT((landmarks[i].position - previous).norm(), o.min_distance) << "landmark " << i;
    EXPECT_GT((landmarks[i].position - goal).norm(), o.goal_exclusion_distance);
    if (i > 0) {
      EXPECT_GT(landmarks[i].time, landmarks[i - 1].time);
    }
    previous = landmarks[i].position;
  }
}

struct CorridorCase {
  std::vector<Vec2> centre_line;
  double width;
};

// Plans along a corridor with sharp corners and checks: a landmark near every corner, every
// landmark near some corner (so none on the long straights), and the invariants.
void CheckCorridor(const CorridorCase& c) {
  auto map = StaticMap::Build(testing::MakeCorridor(c.centre_line, c.width), 0.3);
  GlobalPlanner planner(map);
  const Vec2 start =
      c.centre_line.front() + 0.3 * (c.centre_line[1] - c.centre_line[0]).normalized();
  const Vec2 goal =
      c.centre_line.back() +
      0.3 * (c.centre_line[c.centre_line.size() - 2] - c.centre_line.back()).normalized();
  const GlobalPlan plan = planner.Plan(start, goal);
  ASSERT_TRUE(plan.ok()) << plan.message;
  LandmarkOptions o;
  const std::vector<Landmark> landmarks = ComputeLandmarks(plan.trajectory, goal, o);
  ExpectInvariants(landmarks, start, goal, o);
  const std::vector<Vec2> corners(c.centre_line.begin() + 1, c.centre_line.end() - 1);
  for (const Vec2& corner : corners) {
    double nearest = 1e9;
    for (const Landmark& l : landmarks) nearest = std::min(nearest, (l.position - corner).norm());
    EXPECT_LT(nearest, 1.5) << "no landmark at the corner (" << corner.transpose() << ")";
  }
  // Alg. 1 emits when 20 deg have accumulated (early in a turn) and again for the rest of the
  // turn once D_th further on: all within D_th + 0.5 m of a corner.
  for (std::size_t i = 0; i + 1 < landmarks.size(); ++i) {
    double nearest = 1e9;
    for (const Vec2& corner : corners) {
      nearest = std::min(nearest, (landmarks[i].position - corner).norm());
    }
    EXPECT_LT(nearest, o.min_distance + 0.5)
        << "landmark " << i << " at (" << landmarks[i].position.transpose()
        << ") lies on a straight";
  }
}

TEST(Landmarks, LShapedCorridor) {
  for (double width : {1.2, 1.5}) {
    SCOPED_TRACE("width " + std::to_string(width));
    CheckCorridor({{Vec2(0, 0), Vec2(12, 0), Vec2(12, 12)}, width});
  }
}

TEST(Landmarks, UShapedCorridor) {
  for (double width : {1.2, 1.5}) {
    SCOPED_TRACE("width " + std::to_string(width));
    CheckCorridor({{Vec2(0, 0), Vec2(12, 0), Vec2(12, 6), Vec2(0, 6)}, width});
  }
}

TEST(Landmarks, ZShapedCorridorTurnsBothWays) {
  CheckCorridor({{Vec2(0, 0), Vec2(10, 0), Vec2(10, 5), Vec2(20, 5)}, 1.2});
}

TEST(Landmarks, StraightCorridorHasOnlyTheGoal) {
  auto map = StaticMap::Build(testing::MakeCorridor({Vec2(0, 0), Vec2(20, 0)}, 1.2), 0.3);
  GlobalPlanner planner(map);
  const GlobalPlan plan = planner.Plan(Vec2(0.3, 0.0), Vec2(19.7, 0.0));
  ASSERT_TRUE(plan.ok()) << plan.message;
  const std::vector<Landmark> landmarks = ComputeLandmarks(plan.trajectory, Vec2(19.7, 0.0));
  ASSERT_EQ(landmarks.size(), 1u);
  EXPECT_EQ(landmarks[0].reason, LandmarkReason::kGoal);
}

TEST(Landmarks, Map1AndFinalGoalOnlyAblation) {
  auto map = testing::LoadMap1();
  if (map == nullptr) STWP_REQUIRE_SHARED_DATA(testing::Map1Path());
  GlobalPlanner planner(map);
  const Vec2 start(-3.0, 12.0), goal(23.0, 1.0);
  const GlobalPlan plan = planner.Plan(start, goal);
  ASSERT_TRUE(plan.ok()) << plan.message;
  LandmarkOptions o;
  const std::vector<Landmark> landmarks = ComputeLandmarks(plan.trajectory, goal, o);
  ExpectInvariants(landmarks, start, goal, o);
  // Every landmark lies on the trajectory.
  for (const Landmark& l : landmarks) {
    EXPECT_LT((plan.trajectory.Evaluate(l.time) - l.position).norm(), 1e-9);
  }
  o.final_goal_only = true;
  const std::vector<Landmark> only_goal = ComputeLandmarks(plan.trajectory, goal, o);
  ASSERT_EQ(only_goal.size(), 1u);
  EXPECT_EQ(only_goal[0].position, goal);
}

// A planar curve from pieces of (length, total turn); straight pieces have zero turn.
struct Piece {
  double length;
  double turn_deg;
};

// Cubic spline at 1 m/s through the curve sampled every 5 cm; also returns the arc length at
// the end of each piece.
UniformBspline SplineFromPieces(const std::vector<Piece>& pieces, std::vector<Vec2>* ends) {
  const double ts = 0.05;  // 5 cm at 1 m/s
  std::vector<Vec2> points = {Vec2::Zero()};
  Vec2 p = Vec2::Zero();
  double heading = 0.0;
  for (const Piece& piece : pieces) {
    const int n = static_cast<int>(std::round(piece.length / ts));
    const double dtheta = piece.turn_deg * kDeg / n;
    for (int k = 0; k < n; ++k) {
      // Exact chord of a constant-curvature step.
      const double mid = heading + 0.5 * dtheta;
      const double chord = dtheta == 0.0 ? ts : 2.0 * ts / dtheta * std::sin(0.5 * dtheta);
      p += chord * Vec2(std::cos(mid), std::sin(mid));
      heading += dtheta;
      points.push_back(p);
    }
    if (ends != nullptr) ends->push_back(p);
  }
  const Vec2 v0(1.0, 0.0), v1(std::cos(heading), std::sin(heading));
  return UniformBspline::FitCubic(points, ts, v0, v1, Vec2::Zero(), Vec2::Zero());
}

TEST(Landmarks, ReversalRule) {
  // Straight 3 m, 15 deg left over 0.8 m, 15 deg right over 0.8 m, straight 4 m: each turn is
  // below the 20 deg threshold; only the reversal rule marks the S-bend, at the inflection.
  std::vector<Vec2> ends;
  const UniformBspline s =
      SplineFromPieces({{3.0, 0.0}, {0.8, 15.0}, {0.8, -15.0}, {4.0, 0.0}}, &ends);
  const Vec2 goal = s.Evaluate(s.duration());
  LandmarkOptions o;
  o.reversal_min_turn = 10.0 * kDeg;
  const std::vector<Landmark> with = ComputeLandmarks(s, goal, o);
  ExpectInvariants(with, s.Evaluate(0.0), goal, o);
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(with[0].reason, LandmarkReason::kReversal);
  EXPECT_NEAR(with[0].turn_angle, 15.0 * kDeg, 1.5 * kDeg);
  EXPECT_LT((with[0].position - ends[1]).norm(), 0.15);
  o.landmark_on_reversal = false;
  EXPECT_EQ(ComputeLandmarks(s, goal, o).size(), 1u);
  o.reversal_min_turn = 20.0 * kDeg;  // the default: this S-bend is too gentle
  o.landmark_on_reversal = true;
  EXPECT_EQ(ComputeLandmarks(s, goal, o).size(), 1u);
}

TEST(Landmarks, SignChangeReset) {
  // 15 deg left then 25 deg right. With the reset the right turn alone exceeds 20 deg; without
  // it the two partly cancel (15 - 25 = -10 deg) and nothing is emitted.
  const UniformBspline s =
      SplineFromPieces({{3.0, 0.0}, {0.8, 15.0}, {1.2, -25.0}, {4.0, 0.0}}, nullptr);
  const Vec2 goal = s.Evaluate(s.duration());
  LandmarkOptions o;
  o.landmark_on_reversal = false;
  const std::vector<Landmark> reset = ComputeLandmarks(s, goal, o);
  ASSERT_EQ(reset.size(), 2u);
  EXPECT_EQ(reset[0].reason, LandmarkReason::kTurn);
  EXPECT_LT(reset[0].turn_angle, -20.0 * kDeg);
  o.reset_on_sign_change = false;
  EXPECT_EQ(ComputeLandmarks(s, goal, o).size(), 1u);
}

TEST(Landmarks, ThresholdAndSpacingOnACircle) {
  // A 270 deg arc of radius 3 m (14.1 m): one landmark per 20 deg once D_th = 2 m has been
  // covered, so they come every ~2 m (an arc of 38 deg > 20 deg).
  const UniformBspline s = SplineFromPieces({{1.0, 0.0}, {3.0 * 270.0 * kDeg, 270.0}}, nullptr);
  const Vec2 goal = s.Evaluate(s.duration());
  LandmarkOptions o;
  const std::vector<Landmark> landmarks = ComputeLandmarks(s, goal, o);
  ExpectInvariants(landmarks, s.Evaluate(0.0), goal, o);
  // The chord of a 2 m arc on r = 3 m is 1.97 m < D_th, so each step covers a bit more arc.
  EXPECT_GE(landmarks.size(), 5u);
  EXPECT_LE(landmarks.size(), 7u);
  for (std::size_t i = 0; i + 1 < landmarks.size(); ++i) {
    EXPECT_GT(std::abs(landmarks[i].turn_angle), o.delta_theta_threshold);
  }
}

TEST(Landmarks, StopAndTurnCountsTheHeadingJump) {
  // East 4 m, stop, then north 5 m: the heading jumps by +90 deg at the stop.
  PolynomialTrajectory t;
  auto add = [&t](const Vec2& u, double tau) {
    Vec2 p = Vec2::Zero(), v = Vec2::Zero();
    if (!t.empty()) {
      p = t.Position(t.duration());
      v = t.Velocity(t.duration());
    }
    t.Append(TrajectorySegment::ConstantInput(p, v, u, tau));
  };
  add(Vec2(0.5, 0), 2.0);   // to (1, 0) at 1 m/s
  add(Vec2(0, 0), 2.0);     // to (3, 0)
  add(Vec2(-0.5, 0), 2.0);  // stop at (4, 0)
  add(Vec2(0, 0.5), 2.0);   // to (4, 1)
  add(Vec2(0, 0), 3.0);     // to (4, 4)
  add(Vec2(0, -0.5), 2.0);  // stop at (4, 5)
  const Vec2 goal = t.Position(t.duration());
  const std::vector<Landmark> landmarks = ComputeLandmarks(t, goal);
  ASSERT_EQ(landmarks.size(), 2u);
  EXPECT_LT((landmarks[0].position - Vec2(4.0, 0.0)).norm(), 0.05);
  EXPECT_NEAR(landmarks[0].turn_angle, 90.0 * kDeg, 1e-6);
}

TEST(Landmarks, OptionsAreValidated) {
  LandmarkOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.dt = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("dt"), std::string::npos);
  EXPECT_THROW(ComputeLandmarks(UniformBspline(), Vec2::Zero(), o), InputError);
  o = LandmarkOptions();
  o.min_distance = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("min_distance"), std::string::npos);
  // An empty trajectory still ends with the goal.
  const std::vector<Landmark> only = ComputeLandmarks(UniformBspline(), Vec2(1, 2));
  ASSERT_EQ(only.size(), 1u);
  EXPECT_EQ(only[0].position, Vec2(1, 2));
}

}  // namespace
}  // namespace stwp
