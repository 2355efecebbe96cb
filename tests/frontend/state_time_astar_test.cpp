// State-time A* / PlanFrontend: every returned path is kinematically consistent and keeps
// SAFE_DIST from every constant-velocity obstacle at every time (checked by simulating both
// densely), crafted scenes behave as they must, and random scenes never crash or hang.
#include <gtest/gtest.h>

#include <cmath>

#include "stwp/core/random.hpp"
#include "stwp/frontend/frontend.hpp"

namespace stwp {
namespace {

constexpr double kPi = 3.14159265358979323846;

Obstacle MakeObstacle(int id, Vec2 p, Vec2 v = Vec2::Zero(), double r = 0.3) {
  Obstacle o;
  o.id = id;
  o.position = p;
  o.velocity = v;
  o.radius = r;
  return o;
}

FrontendQuery Query(Vec2 target, std::vector<Obstacle> obs, double yaw = 0.0,
                    Vec2 start = Vec2::Zero()) {
  FrontendQuery q;
  q.robot.position = start;
  q.robot.yaw = yaw;
  q.target = target;
  q.obstacles = std::move(obs);
  return q;
}

// Robot position at time t along the actions (the robot waits at the end afterwards).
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

// Kinematic consistency of actions and timed path; returns the path end time.
void ExpectConsistent(const FrontendResult& r, const FrontendQuery& q, const FrontendOptions& opt) {
  ASSERT_FALSE(r.path.empty());
  EXPECT_NEAR((r.path.front().p - q.robot.position).norm(), 0.0, 1e-9);
  EXPECT_EQ(r.path.front().t, 0.0);
  Vec2 p = q.robot.position;
  double yaw = WrapAngle(q.robot.yaw), t = 0.0;
  for (const FrontendAction& a : r.actions) {
    EXPECT_NEAR((a.start - p).norm(), 0.0, 1e-9);
    EXPECT_NEAR(a.start_time, t, 1e-9);
    EXPECT_NEAR(WrapAngle(a.start_yaw - yaw), 0.0, 1e-9);
    EXPECT_GE(a.turn_duration, 0.0);
    EXPECT_GE(a.drive_duration, 0.0);
    EXPECT_LE(std::abs(a.omega), RobotParams().omega_max + 1e-12);
    EXPECT_NEAR(WrapAngle(a.start_yaw + a.omega * a.turn_duration - a.end_yaw), 0.0, 1e-9);
    EXPECT_LE(a.v, RobotParams().v_max + 1e-12);
    EXPECT_NEAR((a.end - a.start).norm(), a.v * a.drive_duration, 1e-9);
    if ((a.end - a.start).norm() > 1e-9) {
      const Vec2 d = a.end - a.start;
      EXPECT_NEAR(WrapAngle(std::atan2(d.y(), d.x()) - a.end_yaw), 0.0, 1e-9);
    }
    p = a.end;
    yaw = a.end_yaw;
    t = a.end_time();
  }
  EXPECT_NEAR(r.path.back().t, t, 1e-9);
  EXPECT_NEAR((r.path.back().p - p).norm(), 0.0, 1e-9);
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(r.path[i].t, r.path[i - 1].t);
      EXPECT_LE(r.path[i].t - r.path[i - 1].t, opt.search.output_dt + 1e-9);
    }
    EXPECT_NEAR((r.path[i].p - PositionAt(r, q.robot.position, r.path[i].t)).norm(), 0.0, 1e-9);
  }
  for (double tq = -0.5; tq <= t + 1.0; tq += 0.05) {
    EXPECT_NEAR((r.PositionAt(tq) - PositionAt(r, q.robot.position, std::max(tq, 0.0))).norm(), 0.0,
                1e-9)
        << "t = " << tq;
  }
  EXPECT_NEAR(r.distance_to_target, (p - r.target).norm(), 1e-9);
}

// Smallest margin (distance - SAFE_DIST) over the path, sampled every 2 ms; obstacles move
// at constant velocity. Returns +inf without obstacles.
double MinSafetyMargin(const FrontendResult& r, const FrontendQuery& q,
                       const FrontendOptions& opt) {
  double worst = INFINITY;
  const double t_end = r.path.back().t;
  for (double t = 0.0; t <= t_end + 1e-12; t += 0.002) {
    const Vec2 p = PositionAt(r, q.robot.position, t);
    for (const Obstacle& o : q.obstacles) {
      const double safe = RobotParams().radius + o.radius + opt.search.safety_margin;
      worst = std::min(worst, (p - o.PositionAt(t)).norm() - safe);
    }
  }
  return worst;
}

bool Succeeded(const FrontendResult& r) {
  return r.status == FrontendStatus::kReached || r.status == FrontendStatus::kApproximate ||
         r.status == FrontendStatus::kTimeout;
}

TEST(StateTimeAStarOptions, DefaultsValidAndBadFieldsNamed) {
  FrontendOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  // A drive speed above the robot's v_max is an error of the options for that robot (the
  // robot is not an option: it is passed in), named with its index.
  o.search.drive_speeds = {1.0, 2.0};
  EXPECT_TRUE(o.IsValid(&error)) << error;
  EXPECT_FALSE(o.IsValidFor(RobotParams(), &error));
  EXPECT_NE(error.find("drive_speeds[1]"), std::string::npos) << error;
  RobotParams fast;
  fast.v_max = 2.0;
  EXPECT_TRUE(o.IsValidFor(fast, &error)) << error;
  EXPECT_EQ(PlanFrontend(Query(Vec2(1, 0), {}), RobotParams(), o).status,
            FrontendStatus::kInvalidInput);
  RobotParams bad;
  bad.omega_max = 0.0;
  EXPECT_FALSE(FrontendOptions().IsValidFor(bad, &error));
  EXPECT_NE(error.find("omega_max"), std::string::npos) << error;
  o = FrontendOptions();
  o.search.t_safe = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("t_safe"), std::string::npos) << error;
  o = FrontendOptions();
  o.search.max_nodes = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_nodes"), std::string::npos) << error;
  o = FrontendOptions();
  o.graph.horizon = NAN;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("horizon"), std::string::npos) << error;
  // PlanFrontend turns invalid options into a status, not a crash.
  const FrontendResult r = PlanFrontend(Query(Vec2(1, 0), {}), RobotParams(), o);
  EXPECT_EQ(r.status, FrontendStatus::kInvalidInput);
  EXPECT_NE(r.message.find("horizon"), std::string::npos) << r.message;
  // The nested field is named by its whole path, with its value.
  EXPECT_EQ(r.message.find("FrontendOptions.graph.horizon = nan"), 0u) << r.message;
  EXPECT_STREQ(ToString(FrontendStatus::kReached), "reached");
  EXPECT_STREQ(ToString(FrontendStatus::kInvalidInput), "invalid_input");
}

TEST(TimeToCollision, MatchesBruteForce) {
  auto rng = MakeRng(1, 0, "ttc_test");
  for (int i = 0; i < 600; ++i) {
    const Vec2 p(UniformReal(rng, -3, 3), UniformReal(rng, -3, 3));
    const Vec2 v(UniformReal(rng, -2, 2), UniformReal(rng, -2, 2));
    const double safe = UniformReal(rng, 0.1, 1.0);
    const double ttc = TimeToCollision(p, v, safe);
    auto inside = [&](double t) { return (p + v * t).norm() < safe; };
    // Brute force: the first 1 ms step within 10 s that is inside, refined by bisection.
    double brute = INFINITY;
    for (double t = 0.0; t <= 10.0; t += 1e-3) {
      if (inside(t)) {
        double lo = std::max(0.0, t - 1e-3), hi = t;
        if (inside(lo)) hi = lo;
        for (int k = 0; k < 60 && lo < hi; ++k) {
          const double mid = 0.5 * (lo + hi);
          (inside(mid) ? hi : lo) = mid;
        }
        brute = hi;
        break;
      }
    }
    if (std::isinf(brute)) {
      // Never inside on the grid: no contact within 10 s, or only a graze.
      const double t_close = std::max(0.0, -p.dot(v) / v.squaredNorm());
      EXPECT_TRUE(ttc > 10.0 - 1e-3 || (p + v * t_close).norm() > safe - 1e-2) << ttc;
    } else {
      EXPECT_NEAR(ttc, brute, 1e-7);
    }
  }
  EXPECT_EQ(TimeToCollision(Vec2(0.1, 0), Vec2(1, 0), 0.5), 0.0);         // already inside
  EXPECT_TRUE(std::isinf(TimeToCollision(Vec2(1, 0), Vec2(1, 0), 0.5)));  // moving apart
  EXPECT_TRUE(std::isinf(TimeToCollision(Vec2(1, 0), Vec2(0, 0), 0.5)));  // both still
}

TEST(PlanFrontend, NoObstaclesGoesStraightToTarget) {
  const FrontendOptions opt;
  for (double angle : {0.0, 0.7, kPi / 2, -2.5, kPi}) {
    const Vec2 target = 3.0 * Vec2(std::cos(angle), std::sin(angle));
    const FrontendQuery q = Query(target, {});
    const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
    ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
    ExpectConsistent(r, q, opt);
    EXPECT_LE(r.distance_to_target, 1e-9);
    // Every path point lies on the segment start -> target.
    for (const TimedPoint& tp : r.path) {
      EXPECT_LE(std::abs(Cross(target.normalized(), tp.p)), 1e-9);
      EXPECT_GE(tp.p.dot(target), -1e-9);
    }
    // Turn in place then drive at v_max: the fastest possible.
    EXPECT_NEAR(r.path_duration, std::abs(angle) / RobotParams().omega_max + 3.0 / RobotParams().v_max,
                1e-9);
  }
}

TEST(PlanFrontend, TargetBeyondSensingRangeIsClipped) {
  const FrontendOptions opt;
  const FrontendQuery q = Query(Vec2(0.0, 20.0), {}, kPi / 2);
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  EXPECT_TRUE(r.target_clipped);
  EXPECT_NEAR((r.target - Vec2(0.0, RobotParams().sensing_range)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.path.back().p - r.target).norm(), 0.0, 1e-9);
}

TEST(PlanFrontend, HeadOnObstacleIsPassedOnTheSide) {
  const FrontendOptions opt;
  const FrontendQuery q = Query(Vec2(3.4, 0.0), {MakeObstacle(0, Vec2(3.0, 0.0), Vec2(-0.6, 0.0))});
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  ExpectConsistent(r, q, opt);
  EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
  // When the robot is level with the obstacle it is beside it, not in front of it.
  bool passed = false;
  for (double t = 0.0; t <= r.path_duration; t += 0.01) {
    const Vec2 p = PositionAt(r, q.robot.position, t);
    const Vec2 o = q.obstacles[0].PositionAt(t);
    if (p.x() >= o.x()) {
      EXPECT_GE(std::abs(p.y() - o.y()), 0.6) << "t = " << t;
      passed = true;
      break;
    }
  }
  EXPECT_TRUE(passed);
}

TEST(PlanFrontend, CrossingObstacleIsPassedBehindNotAhead) {
  const FrontendOptions opt;
  // The obstacle crosses the straight line start -> target from below at x = 1.5 (t = 2.4 s).
  const Obstacle o = MakeObstacle(0, Vec2(1.5, -1.2), Vec2(0.0, 0.5));
  const FrontendQuery q = Query(Vec2(3.2, 0.0), {o});
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  ExpectConsistent(r, q, opt);
  EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
  // Where the robot crosses the obstacle's track (x = 1.5), the obstacle has already gone by.
  bool crossed = false;
  for (double t = 0.0; t <= r.path_duration; t += 0.005) {
    const Vec2 p = PositionAt(r, q.robot.position, t);
    if (p.x() >= 1.5) {
      const Vec2 po = o.PositionAt(t);
      EXPECT_LT(p.y(), po.y()) << "passed ahead of the obstacle at t = " << t;
      crossed = true;
      break;
    }
  }
  EXPECT_TRUE(crossed);
}

TEST(PlanFrontend, GapThatClosesInTimeIsNotTaken) {
  const FrontendOptions opt;
  // Two obstacles at x = 2.5 close in on the straight line: the gap between them is wide
  // enough at t = 0 but shut (narrower than 2 SAFE_DIST) from t = 1.67 s until t = 6.3 s.
  const std::vector<Obstacle> obs = {MakeObstacle(0, Vec2(2.5, 1.2), Vec2(0.0, -0.3)),
                                     MakeObstacle(1, Vec2(2.5, -1.2), Vec2(0.0, 0.3))};
  const FrontendQuery q = Query(Vec2(3.4, 0.0), obs);
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_TRUE(Succeeded(r)) << r.BriefReport();
  ExpectConsistent(r, q, opt);
  EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
  for (double t = 0.0; t <= r.path_duration; t += 0.005) {
    const Vec2 p = PositionAt(r, q.robot.position, t);
    if (p.x() >= 2.5) {
      const double upper = obs[0].position.y() + obs[0].velocity.y() * t;
      const double lower = obs[1].position.y() + obs[1].velocity.y() * t;
      const bool between = p.y() < std::max(upper, lower) && p.y() > std::min(upper, lower);
      const double safe = RobotParams().radius + 0.3 + opt.search.safety_margin;
      // Going between them is fine only once they have passed each other and parted again.
      if (between) {
        EXPECT_GE(std::abs(upper - lower), 2.0 * safe - 1e-6) << "t = " << t;
        EXPECT_LT(upper, lower) << "went through the closing gap at t = " << t;
      }
      break;
    }
  }
}

TEST(PlanFrontend, StationaryObstacleCounts) {
  const FrontendOptions opt;
  const FrontendQuery q = Query(Vec2(3.0, 0.0), {MakeObstacle(0, Vec2(1.5, 0.0), Vec2::Zero())});
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  ASSERT_EQ(r.status, FrontendStatus::kReached) << r.BriefReport();
  ExpectConsistent(r, q, opt);
  EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
}

TEST(PlanFrontend, UnreachableTargetGivesNearestNode) {
  const FrontendOptions opt;
  // A stationary obstacle sits on the target: the target can never be reached.
  const FrontendQuery q = Query(Vec2(2.5, 0.0), {MakeObstacle(0, Vec2(2.5, 0.0))});
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt, Budget(1.0, 3000));
  ASSERT_TRUE(r.status == FrontendStatus::kApproximate || r.status == FrontendStatus::kTimeout)
      << r.BriefReport();
  ExpectConsistent(r, q, opt);
  EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
  EXPECT_LT(r.distance_to_target, 1.2);  // got near
  EXPECT_GT(r.distance_to_target, opt.search.goal_tolerance);
}

TEST(PlanFrontend, BadInputIsAStatus) {
  const FrontendOptions opt;
  FrontendQuery q = Query(Vec2(2.0, 0.0), {});
  q.robot.position.x() = NAN;
  EXPECT_EQ(PlanFrontend(q, RobotParams(), opt).status, FrontendStatus::kInvalidStart);
  q = Query(Vec2(INFINITY, 0.0), {});
  EXPECT_EQ(PlanFrontend(q, RobotParams(), opt).status, FrontendStatus::kInvalidInput);
  q = Query(Vec2(2.0, 0.0), {MakeObstacle(0, Vec2(1, 1), Vec2(NAN, 0))});
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  EXPECT_EQ(r.status, FrontendStatus::kInvalidInput);
  EXPECT_NE(r.message.find("obstacles[0]"), std::string::npos) << r.message;
}

TEST(PlanFrontend, ObstacleOnTheRobotEscapes) {
  const FrontendOptions opt;
  // An obstacle exactly on the robot and one closing in: escape mode, never closer than the
  // start distance minus escape_allowance.
  const FrontendQuery q = Query(Vec2(3.0, 0.0), {MakeObstacle(0, Vec2(0.0, 0.0), Vec2(0.0, 0.3)),
                                                 MakeObstacle(1, Vec2(-0.5, 0.2), Vec2(0.2, 0.0))});
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  EXPECT_TRUE(r.start_in_collision);
  ASSERT_TRUE(Succeeded(r) || r.status == FrontendStatus::kNoPath) << r.BriefReport();
  ExpectConsistent(r, q, opt);
  for (double t = 0.0; t <= r.path_duration; t += 0.002) {
    const Vec2 p = PositionAt(r, q.robot.position, t);
    for (const Obstacle& o : q.obstacles) {
      const double d0 = (q.robot.position - o.position).norm();
      const double safe = RobotParams().radius + o.radius + opt.search.safety_margin;
      const double required = std::min(safe, std::max(0.0, d0 - opt.search.escape_allowance));
      EXPECT_GE((p - o.PositionAt(t)).norm(), required - 1e-6);
    }
  }
}

TEST(PlanFrontend, SameInputSameResult) {
  const FrontendOptions opt;
  auto rng = MakeRng(7, 0, "determinism");
  std::vector<Obstacle> obs;
  for (int i = 0; i < 20; ++i) {
    obs.push_back(MakeObstacle(i, Vec2(UniformReal(rng, -3, 3), UniformReal(rng, -3, 3)),
                               Vec2(UniformReal(rng, -0.5, 0.5), UniformReal(rng, -0.5, 0.5))));
  }
  const FrontendQuery q = Query(Vec2(3.0, 1.0), obs);
  const FrontendResult a = PlanFrontend(q, RobotParams(), opt, Budget(INFINITY, 5000));
  const FrontendResult b = PlanFrontend(q, RobotParams(), opt, Budget(INFINITY, 5000));
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.expansions, b.expansions);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(a.path[i].p, b.path[i].p);
    EXPECT_EQ(a.path[i].t, b.path[i].t);
  }
}

// Random scenes: obstacles anywhere in and around the window, mixed speeds, some still.
TEST(PlanFrontend, RandomScenesAreSafeAndHonourTheBudget) {
  FrontendOptions opt;
  int reached = 0, usable = 0, runs = 0;
  for (int seed = 0; seed < 300; ++seed) {
    auto rng = MakeRng(2024, static_cast<std::uint64_t>(seed), "random_scene");
    const int n = static_cast<int>(UniformIndex(rng, 40));
    std::vector<Obstacle> obs;
    for (int i = 0; i < n; ++i) {
      const double speed = UniformIndex(rng, 5) == 0 ? 0.0 : UniformReal(rng, 0.1, 1.0);
      const double heading = UniformReal(rng, -kPi, kPi);
      obs.push_back(MakeObstacle(i, Vec2(UniformReal(rng, -4, 4), UniformReal(rng, -4, 4)),
                                 speed * Vec2(std::cos(heading), std::sin(heading)),
                                 UniformReal(rng, 0.15, 0.5)));
    }
    const double ta = UniformReal(rng, -kPi, kPi), td = UniformReal(rng, 1.0, 6.0);
    const FrontendQuery q =
        Query(td * Vec2(std::cos(ta), std::sin(ta)), obs, UniformReal(rng, -kPi, kPi));
    const std::int64_t max_expansions = 1 + static_cast<std::int64_t>(UniformIndex(rng, 400));
    const FrontendResult r = PlanFrontend(q, RobotParams(), opt, Budget(5.0, max_expansions));
    ++runs;
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + r.BriefReport());
    ASSERT_NE(r.status, FrontendStatus::kInvalidInput);
    ASSERT_NE(r.status, FrontendStatus::kInvalidStart);
    EXPECT_LE(r.expansions, max_expansions);
    EXPECT_LE(r.candidates, opt.search.max_nodes);
    ExpectConsistent(r, q, opt);
    if (r.status == FrontendStatus::kReached) {
      ++reached;
      EXPECT_LE(r.distance_to_target, opt.search.goal_tolerance);
    }
    if (r.ok()) ++usable;
    if (!r.start_in_collision) {
      EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
    }
  }
  // Not a tuning target, only a guard against a search that never gets anywhere.
  EXPECT_GT(reached, runs / 4);
  EXPECT_GT(usable, runs / 2);
}

TEST(PlanFrontend, ExhaustedBudgetReturnsAtOnce) {
  const FrontendOptions opt;
  const FrontendQuery q = Query(Vec2(3.0, 0.0), {MakeObstacle(0, Vec2(1.5, 0.0))});
  // No time at all: the start alone, flagged as a timeout.
  FrontendResult r = PlanFrontend(q, RobotParams(), opt, Budget(0.0));
  EXPECT_EQ(r.status, FrontendStatus::kTimeout) << r.BriefReport();
  EXPECT_EQ(r.expansions, 0);
  EXPECT_FALSE(r.ok());
  ExpectConsistent(r, q, opt);
  // One expansion: the best child of the start, safe.
  r = PlanFrontend(q, RobotParams(), opt, Budget(INFINITY, 1));
  EXPECT_EQ(r.status, FrontendStatus::kTimeout) << r.BriefReport();
  EXPECT_EQ(r.expansions, 1);
  ExpectConsistent(r, q, opt);
  EXPECT_GE(MinSafetyMargin(r, q, opt), -1e-6);
}

TEST(PlanFrontend, NodePoolBoundIsHonoured) {
  FrontendOptions opt;
  opt.search.max_nodes = 50;
  auto rng = MakeRng(3, 0, "pool");
  std::vector<Obstacle> obs;
  for (int i = 0; i < 30; ++i) {
    obs.push_back(MakeObstacle(i, Vec2(UniformReal(rng, -3, 3), UniformReal(rng, -3, 3)),
                               Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1))));
  }
  const FrontendQuery q = Query(Vec2(0.0, 3.4), obs);
  const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
  EXPECT_LE(r.candidates, 50);
  EXPECT_LE(r.nodes, r.candidates);
  ExpectConsistent(r, q, opt);
}

}  // namespace
}  // namespace stwp
