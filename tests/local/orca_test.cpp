#include "stwp/local/orca.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "stwp/core/random.hpp"

namespace stwp {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec2 RandomInDisc(std::mt19937_64& rng, double radius) {
  const double a = UniformReal(rng, 0.0, 2.0 * kPi);
  const double r = radius * std::sqrt(UniformReal(rng, 0.0, 1.0));
  return r * Vec2(std::cos(a), std::sin(a));
}

Vec2 RandomUnit(std::mt19937_64& rng) {
  const double a = UniformReal(rng, 0.0, 2.0 * kPi);
  return Vec2(std::cos(a), std::sin(a));
}

double WorstViolation(const std::vector<VelocityHalfPlane>& h, std::size_t begin, const Vec2& x) {
  double worst = 0.0;
  for (std::size_t i = begin; i < h.size(); ++i) worst = std::max(worst, -h[i].Margin(x));
  return worst;
}

// Minimum distance between two discs' centres moving with constant relative velocity over
// [0, horizon], from relative position p and relative velocity v.
double MinDistanceWithin(const Vec2& p, const Vec2& v, double horizon) {
  const double vv = v.squaredNorm();
  double t = vv > 0.0 ? std::clamp(-p.dot(v) / vv, 0.0, horizon) : 0.0;
  return (p + t * v).norm();
}

TEST(OrcaPlannerOptions, NestedFieldIsNamedByItsWholePath) {
  OrcaPlannerOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.orca.time_horizon = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error,
            "OrcaPlannerOptions.orca.time_horizon = -1. Violated constraint: finite and > 0");
  EXPECT_THROW(OrcaPlanner{o}, InputError);
}

TEST(VelocityLp, FeasibleSolutionSatisfiesEveryHalfPlaneAndIsOptimal) {
  std::mt19937_64 rng = MakeRng(7, 0, "lp-feasible");
  for (int trial = 0; trial < 300; ++trial) {
    const double speed = UniformReal(rng, 0.5, 2.0);
    // Every half-plane contains x0, so the program is feasible.
    const Vec2 x0 = RandomInDisc(rng, speed);
    const int k = 1 + static_cast<int>(UniformIndex(rng, 12));
    std::vector<VelocityHalfPlane> planes;
    for (int i = 0; i < k; ++i) {
      VelocityHalfPlane h;
      h.normal = RandomUnit(rng);
      h.point = x0 - UniformReal(rng, 0.0, 1.0) * h.normal;
      planes.push_back(h);
    }
    const Vec2 preferred = RandomInDisc(rng, 2.5 * speed);
    const VelocityLpResult r = SolveVelocityLp(planes, 0, preferred, speed);
    ASSERT_EQ(r.status, VelocityLpStatus::kFeasible) << "trial " << trial;
    EXPECT_LE(r.velocity.norm(), speed + 1e-9);
    for (const VelocityHalfPlane& h : planes) EXPECT_GE(h.Margin(r.velocity), -1e-7);
    // No sampled feasible velocity is nearer the preferred one.
    const double best = (r.velocity - preferred).norm();
    EXPECT_LE(best, (x0 - preferred).norm() + 1e-9);
    for (int s = 0; s < 400; ++s) {
      const Vec2 x = RandomInDisc(rng, speed);
      bool feasible = true;
      for (const VelocityHalfPlane& h : planes) feasible = feasible && h.Margin(x) >= 0.0;
      if (feasible) {
        EXPECT_GE((x - preferred).norm(), best - 1e-7) << "trial " << trial;
      }
    }
  }
}

TEST(VelocityLp, FallbackMinimisesTheWorstViolationOfTwoOpposedHalfPlanes) {
  // x >= 1 and x <= -1 cannot both hold: the minimax velocity has x = 0, violating both by 1.
  std::vector<VelocityHalfPlane> planes(2);
  planes[0].point = Vec2(1.0, 0.0);
  planes[0].normal = Vec2(1.0, 0.0);
  planes[1].point = Vec2(-1.0, 0.0);
  planes[1].normal = Vec2(-1.0, 0.0);
  const VelocityLpResult r = SolveVelocityLp(planes, 0, Vec2(0.3, 0.4), 2.0);
  EXPECT_EQ(r.status, VelocityLpStatus::kFallback);
  EXPECT_EQ(r.failed_constraint, 1);
  EXPECT_NEAR(r.velocity.x(), 0.0, 1e-9);
  EXPECT_NEAR(r.max_violation, 1.0, 1e-9);
  EXPECT_NEAR(WorstViolation(planes, 0, r.velocity), 1.0, 1e-9);
}

TEST(VelocityLp, FallbackMatchesBruteForceMinimaxOnRandomInfeasibleSets) {
  std::mt19937_64 rng = MakeRng(11, 0, "lp-infeasible");
  int infeasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double speed = 1.0;
    const int k = 2 + static_cast<int>(UniformIndex(rng, 8));
    std::vector<VelocityHalfPlane> planes;
    for (int i = 0; i < k; ++i) {
      VelocityHalfPlane h;
      h.normal = RandomUnit(rng);
      // Points pushed away from the origin along the normal make the set often infeasible.
      h.point = RandomInDisc(rng, 0.5) + UniformReal(rng, 0.0, 1.5) * h.normal;
      planes.push_back(h);
    }
    const VelocityLpResult r = SolveVelocityLp(planes, 0, Vec2(0.5, 0.0), speed);
    if (r.status != VelocityLpStatus::kFallback) continue;
    ++infeasible;
    EXPECT_LE(r.velocity.norm(), speed + 1e-9);
    const double achieved = WorstViolation(planes, 0, r.velocity);
    EXPECT_NEAR(achieved, r.max_violation, 1e-7);
    EXPECT_GT(achieved, 0.0);
    double sampled = std::numeric_limits<double>::infinity();
    for (int s = 0; s < 3000; ++s) {
      sampled = std::min(sampled, WorstViolation(planes, 0, RandomInDisc(rng, speed)));
    }
    EXPECT_LE(achieved, sampled + 1e-7) << "trial " << trial;
  }
  EXPECT_GT(infeasible, 50);  // the generator really exercised the fallback
}

TEST(VelocityLp, FallbackKeepsHardHalfPlanes) {
  // Hard: x <= 0.2. Soft: x >= 1 and y >= 0.5, y <= -0.5 (infeasible among themselves).
  std::vector<VelocityHalfPlane> planes(4);
  planes[0] = {Vec2(0.2, 0.0), Vec2(-1.0, 0.0)};
  planes[1] = {Vec2(1.0, 0.0), Vec2(1.0, 0.0)};
  planes[2] = {Vec2(0.0, 0.5), Vec2(0.0, 1.0)};
  planes[3] = {Vec2(0.0, -0.5), Vec2(0.0, -1.0)};
  const VelocityLpResult r = SolveVelocityLp(planes, 1, Vec2::Zero(), 2.0);
  EXPECT_EQ(r.status, VelocityLpStatus::kFallback);
  EXPECT_FALSE(r.hard_softened);
  EXPECT_GE(planes[0].Margin(r.velocity), -1e-9);
  // Best: x = 0.2 (violation 0.8 of plane 1), y = 0 (0.5 each): worst = 0.8.
  EXPECT_NEAR(r.max_violation, 0.8, 1e-9);
  EXPECT_NEAR(r.velocity.x(), 0.2, 1e-9);
}

TEST(Orca, ComputedVelocitySatisfiesEveryHalfPlaneWhenFeasible) {
  std::mt19937_64 rng = MakeRng(3, 0, "orca-random");
  const OrcaOptions options;
  int feasible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Obstacle self{-1, RandomInDisc(rng, 1.0), RandomInDisc(rng, 1.0), 0.3};
    std::vector<Obstacle> neighbors;
    const int k = 1 + static_cast<int>(UniformIndex(rng, 8));
    for (int i = 0; i < k; ++i) {
      Obstacle o;
      do {
        o.position = self.position + RandomInDisc(rng, 5.0);
      } while ((o.position - self.position).norm() < 0.7);
      o.velocity = RandomInDisc(rng, 1.0);
      o.radius = UniformReal(rng, 0.2, 0.4);
      o.reactive = UniformIndex(rng, 2) == 0;
      neighbors.push_back(o);
    }
    const Vec2 preferred = RandomInDisc(rng, 1.0);
    const OrcaVelocityResult r = ComputeOrcaVelocity(self, preferred, 1.0, neighbors, {}, options);
    EXPECT_EQ(r.num_agent_constraints, k);
    if (r.lp.status != VelocityLpStatus::kFeasible) continue;
    ++feasible;
    for (const Obstacle& o : neighbors) {
      const VelocityHalfPlane h =
          OrcaHalfPlane(self, o, options.time_horizon, o.reactive ? options.responsibility : 1.0,
                        options.collision_time_step);
      EXPECT_GE(h.Margin(r.lp.velocity), -1e-7) << "trial " << trial;
    }
  }
  EXPECT_GT(feasible, 100);
}

TEST(Orca, ReciprocalPairChoosesVelocitiesThatAvoidCollisionWithinTheHorizon) {
  // Paper Thm.: if A picks from ORCA_A|B and B from ORCA_B|A, they do not collide within tau.
  std::mt19937_64 rng = MakeRng(5, 0, "orca-pair");
  const OrcaOptions options;
  int checked = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Obstacle a{-1, Vec2::Zero(), RandomInDisc(rng, 1.0), 0.3, true};
    const Obstacle b{-1, RandomInDisc(rng, 6.0), RandomInDisc(rng, 1.0), UniformReal(rng, 0.2, 0.5),
                     true};
    const double r = a.radius + b.radius;
    if ((b.position - a.position).norm() <= r + 1e-3) continue;
    const OrcaVelocityResult ra =
        ComputeOrcaVelocity(a, RandomInDisc(rng, 1.0), 1.0, {b}, {}, options);
    const OrcaVelocityResult rb =
        ComputeOrcaVelocity(b, RandomInDisc(rng, 1.0), 1.0, {a}, {}, options);
    if (ra.lp.status != VelocityLpStatus::kFeasible ||
        rb.lp.status != VelocityLpStatus::kFeasible) {
      continue;
    }
    ++checked;
    const double d = MinDistanceWithin(b.position - a.position, rb.lp.velocity - ra.lp.velocity,
                                       options.time_horizon);
    EXPECT_GE(d, r - 1e-6) << "trial " << trial;
  }
  EXPECT_GT(checked, 500);
}

std::vector<CrowdAgent> SwapCircle(int n, double radius) {
  std::vector<CrowdAgent> agents;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    CrowdAgent agent;
    agent.disc.position = radius * Vec2(std::cos(a), std::sin(a));
    agent.goal = -agent.disc.position;
    agents.push_back(agent);
  }
  return agents;
}

double MinPairGap(const std::vector<CrowdAgent>& agents) {
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < agents.size(); ++i) {
    for (std::size_t j = i + 1; j < agents.size(); ++j) {
      gap = std::min(gap, (agents[i].disc.position - agents[j].disc.position).norm() -
                              agents[i].disc.radius - agents[j].disc.radius);
    }
  }
  return gap;
}

TEST(OrcaCrowd, TwoAgentsHeadOnSwapWithoutCollision) {
  // Exactly symmetric head-on approach: the leg choice must break the tie consistently.
  std::vector<CrowdAgent> agents = SwapCircle(2, 3.0);
  const OrcaCrowdOptions options;
  double gap = MinPairGap(agents);
  for (int step = 0; step < 200; ++step) {
    StepOrcaCrowd(&agents, {}, nullptr, options, 0.1);
    gap = std::min(gap, MinPairGap(agents));
  }
  EXPECT_GE(gap, -1e-6);
  for (const CrowdAgent& a : agents) EXPECT_LT((a.disc.position - a.goal).norm(), 0.1);
}

TEST(OrcaCrowd, EightAgentsSwapAcrossACircleWithoutCollision) {
  // Start positions perturbed: an exactly symmetric ring is ORCA's known deadlock (every
  // agent's half-planes from its two ring neighbours pin it to the radial line).
  std::vector<CrowdAgent> agents = SwapCircle(8, 4.0);
  std::mt19937_64 rng = MakeRng(2, 0, "ring");
  for (CrowdAgent& a : agents) {
    a.disc.position += Vec2(UniformReal(rng, -0.3, 0.3), UniformReal(rng, -0.3, 0.3));
    a.goal = -a.disc.position;
  }
  const OrcaCrowdOptions options;
  double gap = MinPairGap(agents);
  for (int step = 0; step < 600; ++step) {
    StepOrcaCrowd(&agents, {}, nullptr, options, 0.05);
    gap = std::min(gap, MinPairGap(agents));
  }
  EXPECT_GE(gap, -0.01);  // discrete steps: at most a sliver of overlap
  for (const CrowdAgent& a : agents) EXPECT_LT((a.disc.position - a.goal).norm(), 0.2);
}

TEST(OrcaCrowd, AgentAvoidsANonReactiveExternalDisc) {
  // One agent walks toward a disc that will not move; it must go around, not through.
  std::vector<CrowdAgent> agents(1);
  agents[0].disc.position = Vec2(-3.0, 0.0);
  agents[0].goal = Vec2(3.0, 0.0);
  const std::vector<Obstacle> external = {{-1, Vec2::Zero(), Vec2::Zero(), 0.5, false}};
  const OrcaCrowdOptions options;
  double gap = std::numeric_limits<double>::infinity();
  for (int step = 0; step < 200; ++step) {
    StepOrcaCrowd(&agents, external, nullptr, options, 0.1);
    gap = std::min(gap, agents[0].disc.position.norm() - 0.8);
  }
  EXPECT_GE(gap, -1e-6);
  EXPECT_LT((agents[0].disc.position - agents[0].goal).norm(), 0.1);
}

TEST(OrcaCrowd, AgentStopsShortOfAWallBetweenItAndItsGoal) {
  // A wall across x in [0.95, 1.05] m; the goal lies behind it.
  OccupancyGrid grid(80, 80, 0.05, Vec2(-2.0, -2.0));
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 59; ix <= 60; ++ix) grid.set(ix, iy, Cell::kOccupied);
  }
  const std::vector<Obstacle> discs = WallDiscsNear(grid, Vec2::Zero(), 1.5, 32);
  ASSERT_FALSE(discs.empty());
  for (const Obstacle& d : discs) {
    EXPECT_FALSE(d.reactive);
    EXPECT_TRUE(grid.IsBlockedWorld(d.position));
    EXPECT_LE(d.position.norm(), 1.5);
  }
  std::vector<CrowdAgent> agents(1);
  agents[0].goal = Vec2(1.8, 0.0);
  const OrcaCrowdOptions options;
  double max_x = 0.0;
  for (int step = 0; step < 100; ++step) {
    StepOrcaCrowd(&agents, {}, &grid, options, 0.05);
    max_x = std::max(max_x, agents[0].disc.position.x());
  }
  // Surface of the wall at x = 0.95; agent radius 0.3 (+ the discs' half diagonal).
  EXPECT_LE(max_x, 0.95 - 0.3 + 1e-3);
  EXPECT_GT(max_x, 0.3);  // it did walk toward the goal
}

TEST(OrcaCrowd, SameInputsGiveIdenticalTrajectories) {
  std::vector<CrowdAgent> a = SwapCircle(6, 4.0), b = SwapCircle(6, 4.0);
  const OrcaCrowdOptions options;
  for (int step = 0; step < 100; ++step) {
    StepOrcaCrowd(&a, {}, nullptr, options, 0.1);
    StepOrcaCrowd(&b, {}, nullptr, options, 0.1);
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].disc.position.x(), b[i].disc.position.x());
    EXPECT_EQ(a[i].disc.position.y(), b[i].disc.position.y());
  }
}

TEST(OrcaOptions, InvalidFieldIsNamed) {
  OrcaOptions o;
  o.responsibility = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("responsibility"), std::string::npos) << error;
  o = OrcaOptions();
  o.time_horizon = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("time_horizon"), std::string::npos) << error;
  OrcaPlannerOptions p;
  p.wall_sectors = 0;
  EXPECT_THROW(OrcaPlanner{p}, InputError);
}

TEST(OrcaPlanner, DifferentialCommandsRespectLimits) {
  OrcaPlanner planner;
  LocalObservation obs;
  obs.robot.position = Vec2::Zero();
  obs.robot.yaw = 0.0;
  obs.subgoal = Vec2(-2.0, 1.0);  // behind: turn in place first
  VelocityCommand cmd = planner.Act(obs);
  EXPECT_DOUBLE_EQ(cmd.omega, obs.params.omega_max);  // turn left toward it at full rate
  EXPECT_DOUBLE_EQ(cmd.v, 0.0);                       // without driving away from it
  // With an obstacle approaching head-on the command stays within the limits.
  obs.subgoal = Vec2(4.0, 0.0);
  obs.robot.velocity = Vec2(1.0, 0.0);
  obs.obstacles.push_back({0, Vec2(1.5, 0.0), Vec2(-1.0, 0.0), 0.3});
  cmd = planner.Act(obs);
  EXPECT_LE(std::abs(cmd.omega), obs.params.omega_max + 1e-12);
  EXPECT_GE(cmd.v, 0.0);
  EXPECT_LE(cmd.v, obs.params.v_max + 1e-12);
  EXPECT_NE(cmd.omega, 0.0);  // it must turn away from the head-on obstacle
}

TEST(OrcaPlanner, ObstaclesReactiveOptionDecidesTheShareNotTheObservation) {
  // A head-on obstacle, observed as the simulator reports it (reactive false): the planner's
  // option alone decides whether the robot takes half (reactive) or all of the avoidance.
  LocalObservation obs;
  obs.params.holonomic = true;
  obs.robot.velocity = Vec2(1.0, 0.0);
  obs.subgoal = Vec2(4.0, 0.0);
  obs.obstacles.push_back({3, Vec2(2.0, 0.05), Vec2(-1.0, 0.0), 0.3});
  ASSERT_FALSE(obs.obstacles[0].reactive);
  for (const bool reactive : {true, false}) {
    OrcaPlannerOptions options;
    options.obstacles_reactive = reactive;
    OrcaPlanner planner(options);
    const VelocityCommand cmd = planner.Act(obs);
    Obstacle self;
    self.position = obs.robot.position;
    self.velocity = obs.robot.velocity;
    self.radius = obs.params.radius + options.radius_margin;
    Obstacle other = obs.obstacles[0];
    other.reactive = reactive;
    const Vec2 to_goal = obs.subgoal - obs.robot.position;
    const Vec2 preferred = RotateClockwise(to_goal / to_goal.norm() * obs.params.v_max,
                                           options.symmetry_breaking_angle);
    const OrcaVelocityResult expected =
        ComputeOrcaVelocity(self, preferred, obs.params.v_max, {other}, {}, options.orca);
    EXPECT_LT((cmd.velocity - expected.lp.velocity).norm(), 1e-12) << "reactive " << reactive;
    EXPECT_EQ(planner.last_result().num_agent_constraints, 1);
  }
  // Taking all of the avoidance turns away further than taking half.
  OrcaPlannerOptions half, full;
  full.obstacles_reactive = false;
  OrcaPlanner half_planner(half), full_planner(full);
  const Vec2 v_half = half_planner.Act(obs).velocity, v_full = full_planner.Act(obs).velocity;
  EXPECT_GT(std::abs(v_full.y()), std::abs(v_half.y()));
}

}  // namespace
}  // namespace stwp
