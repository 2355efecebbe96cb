#include "stwp/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rooms.hpp"
#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/sim/scenario.hpp"
#include "stwp/sim/trace.hpp"

// Counts heap allocations so a test can check that the step loop does not allocate.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
// The replaced new allocates with malloc, so every delete frees (GCC cannot see the pairing).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace stwp {
namespace {

constexpr double kRes = 0.05;

/// A free rectangular room [0, w] x [0, h] with a one-cell wall all around.
OccupancyGrid MakeRoom(double w, double h) { return testing::WalledRoom(w, h, kRes); }

std::shared_ptr<const StaticMap> RoomMap(double w, double h) {
  return StaticMap::Build(MakeRoom(w, h), 0.3);
}

Scenario MakeScenario(const Vec2& start, const Vec2& goal, double yaw = 0.0) {
  Scenario s;
  s.name = "test";
  s.start = start;
  s.start_yaw = yaw;
  s.goal = goal;
  return s;
}

/// An obstacle that never moves: it waits for a watcher the robot never reaches.
void AddStationaryObstacle(Scenario* s, const Vec2& p, double radius = 0.3) {
  if (s->watchers.empty()) {
    Watcher w;
    w.name = "never";
    w.pos = Vec2(0.5, 0.5);
    w.range = 0.1;
    s->watchers.push_back(w);
  }
  DynamicObstacle o;
  o.name = "still" + std::to_string(s->dynamic_obstacles.size());
  o.radius = radius;
  o.speed = 0.5;
  o.path = {p, p + Vec2(1.0, 0.0)};
  o.triggers = {"never"};
  s->dynamic_obstacles.push_back(o);
}

/// Turns towards the subgoal and drives at v_max (holonomic: straight at it).
class StraightPlanner : public LocalPlanner {
 public:
  std::string name() const override { return "straight"; }
  VelocityCommand Act(const LocalObservation& obs) override {
    VelocityCommand c;
    const Vec2 d = obs.subgoal - obs.robot.position;
    const double dist = d.norm();
    if (obs.params.holonomic) {
      c.velocity = dist > 1e-9 ? Vec2(d / dist * std::min(obs.params.v_max, dist)) : Vec2(0, 0);
      return c;
    }
    const double err = WrapAngle(std::atan2(d.y(), d.x()) - obs.robot.yaw);
    c.omega = 2.0 * err;
    c.v = std::abs(err) < 0.5 ? obs.params.v_max : 0.0;
    return c;
  }
};

/// Returns whatever the test's function says.
class ScriptedPlanner : public LocalPlanner {
 public:
  explicit ScriptedPlanner(std::function<VelocityCommand(const LocalObservation&)> f)
      : f_(std::move(f)) {}
  std::string name() const override { return "scripted"; }
  VelocityCommand Act(const LocalObservation& obs) override { return f_(obs); }

 private:
  std::function<VelocityCommand(const LocalObservation&)> f_;
};

/// Holonomic velocity command towards x = target on the line the robot is on.
VelocityCommand TowardsX(const Simulator& sim, double target, double speed = 0.5) {
  VelocityCommand c;
  const double e = target - sim.robot().position.x();
  c.velocity = Vec2(std::clamp(1.5 * e, -speed, speed), 0.0);
  return c;
}

/// Drives the holonomic robot to x = target (within 1 cm, nearly stopped); returns the
/// extreme |x - centre| reached on the way (min when approaching, max when retreating).
double DriveToX(Simulator* sim, double target, double centre) {
  double extreme = std::abs(sim->robot().position.x() - centre);
  const bool approaching = std::abs(target - centre) < extreme;
  for (int i = 0; i < 4000 && !sim->done(); ++i) {
    sim->StepPhysics(TowardsX(*sim, target));
    const double d = std::abs(sim->robot().position.x() - centre);
    extreme = approaching ? std::min(extreme, d) : std::max(extreme, d);
    if (std::abs(sim->robot().position.x() - target) < 0.01 &&
        sim->robot().velocity.norm() < 0.02) {
      break;
    }
  }
  return extreme;
}

// ---------------------------------------------------------------------------------------------

TEST(SimOptions, DefaultsAreValidAndBadFieldsAreNamed) {
  std::string error;
  EXPECT_TRUE(SimOptions().IsValid(&error)) << error;
  SimOptions o;
  o.physics_dt = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("physics_dt"), std::string::npos) << error;
  o = SimOptions();
  o.physics_dt = 0.1;
  EXPECT_FALSE(o.IsValid(&error));
  o = SimOptions();
  o.local_period = 0.125;  // not a multiple of 0.05
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("local_period"), std::string::npos) << error;
  o = SimOptions();
  o.waypoint_period = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("waypoint_period"), std::string::npos) << error;
  o = SimOptions();
  o.rearm_distance = 0.3;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("rearm_distance"), std::string::npos) << error;
  o = SimOptions();
  o.time_limit = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("time_limit"), std::string::npos) << error;
  o = SimOptions();
  o.trace_every = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(Simulator{o}, InputError);
}

TEST(Simulator, DifferentialDriveStaysWithinLimitsUnderRandomCommands) {
  auto map = RoomMap(40, 40);
  Scenario s = MakeScenario(Vec2(20, 20), Vec2(38, 38));
  SimOptions opt;
  opt.physics_dt = 0.02;
  opt.time_limit = 60.0;
  Simulator sim(opt);
  sim.Reset(s, map, 1);
  const RobotParams& p = sim.robot_params();
  std::mt19937_64 rng(7);
  const double dt = opt.physics_dt;
  double v_prev = 0.0, w_prev = 0.0;
  int steps = 0;
  VelocityCommand cmd;
  while (!sim.done() && steps < 2500) {
    if (steps % 5 == 0) {  // a new command every 0.1 s, often far outside the limits
      cmd.v = UniformReal(rng, -3.0, 3.0);
      cmd.omega = UniformReal(rng, -5.0, 5.0);
    }
    const RobotState before = sim.robot();
    sim.StepPhysics(cmd);
    if (sim.done()) break;
    const RobotState& r = sim.robot();
    const double v = r.velocity.norm();
    // Forward speed is the velocity along the heading (no reverse by default).
    const double v_signed = r.velocity.dot(Vec2(std::cos(r.yaw), std::sin(r.yaw)));
    EXPECT_GE(v_signed, -1e-12);
    EXPECT_LE(v, p.v_max + 1e-12);
    EXPECT_LE(std::abs(r.omega), p.omega_max + 1e-12);
    EXPECT_LE(std::abs(v - v_prev), p.a_max * dt + 1e-9);
    EXPECT_LE(std::abs(r.omega - w_prev), p.alpha_max * dt + 1e-9);
    // Exact unicycle: constant (v, omega) over the step, checked against a fine Euler
    // integration of the same arc.
    Vec2 q = before.position;
    double th = before.yaw;
    const int sub = 2000;
    for (int i = 0; i < sub; ++i) {
      const double thm = th + 0.5 * r.omega * dt / sub;
      q += v * dt / sub * Vec2(std::cos(thm), std::sin(thm));
      th += r.omega * dt / sub;
    }
    EXPECT_LT((q - r.position).norm(), 1e-9);
    EXPECT_NEAR(WrapAngle(r.yaw - before.yaw - r.omega * dt), 0.0, 1e-12);
    v_prev = v;
    w_prev = r.omega;
    ++steps;
  }
  EXPECT_GT(steps, 1000);
}

TEST(Simulator, HolonomicStaysWithinLimitsUnderRandomCommands) {
  auto map = RoomMap(40, 40);
  Scenario s = MakeScenario(Vec2(20, 20), Vec2(38, 38));
  SimOptions opt;
  opt.holonomic = true;
  Simulator sim(opt);
  sim.Reset(s, map, 1);
  ASSERT_TRUE(sim.robot_params().holonomic);
  const double v_max = sim.robot_params().v_max, a_max = sim.robot_params().a_max;
  std::mt19937_64 rng(11);
  Vec2 v_prev = Vec2::Zero();
  VelocityCommand cmd;
  for (int i = 0; i < 1500 && !sim.done(); ++i) {
    if (i % 2 == 0) cmd.velocity = Vec2(UniformReal(rng, -4, 4), UniformReal(rng, -4, 4));
    const Vec2 before = sim.robot().position;
    sim.StepPhysics(cmd);
    const Vec2 v = sim.robot().velocity;
    EXPECT_LE(v.norm(), v_max + 1e-12);
    EXPECT_LE((v - v_prev).norm(), a_max * opt.physics_dt + 1e-9);
    EXPECT_LT((sim.robot().position - before - v * opt.physics_dt).norm(), 1e-12);
    v_prev = v;
  }
}

TEST(Simulator, ObstacleCollisionCountsOnceAndReArmsOnlyPastReArmDistance) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 5.0), Vec2(11.0, 9.0));
  const Vec2 centre(6.0, 5.0);
  AddStationaryObstacle(&s, centre, 0.3);
  SimOptions opt;
  opt.holonomic = true;
  Simulator sim(opt);
  sim.Reset(s, map, 3);
  // Centre-to-surface distance d = |x - 6| - 0.3: d < 0.35 <=> |x - 6| < 0.65,
  // d > 0.5 <=> |x - 6| > 0.8.
  EXPECT_LT(DriveToX(&sim, 6.0, centre.x()), 0.05);  // straight through the disc centre
  EXPECT_EQ(sim.result().collisions, 1);
  const double back1 = DriveToX(&sim, 5.25, centre.x());  // retreat to |x - 6| = 0.75
  EXPECT_GT(back1, 0.65);
  EXPECT_LT(back1, 0.8);
  EXPECT_LT(DriveToX(&sim, 6.0, centre.x()), 0.65);
  EXPECT_EQ(sim.result().collisions, 1) << "re-armed before the re-arm distance";
  const double back2 = DriveToX(&sim, 5.0, centre.x());  // |x - 6| = 1.0 > 0.8
  EXPECT_GT(back2, 0.8);
  EXPECT_LT(DriveToX(&sim, 5.5, centre.x()), 0.65);
  EXPECT_EQ(sim.result().collisions, 2);
  ASSERT_EQ(sim.result().collision_events.size(), 2u);
  for (const CollisionEvent& e : sim.result().collision_events) {
    EXPECT_EQ(e.source, CollisionSource::kObstacle);
    EXPECT_EQ(e.index, 0);
    EXPECT_LT(e.distance, opt.collision_distance);
  }
  EXPECT_EQ(sim.result().wall_collisions, 0);
  EXPECT_LT(sim.result().min_obstacle_clearance, -0.25);
}

TEST(Simulator, WallCollisionUsesCentreToSurfaceDistance) {
  // Wall surface at x = 11.95 (the border cell [11.95, 12]).
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(9.0, 5.0), Vec2(1.0, 1.0));
  SimOptions opt;
  opt.holonomic = true;
  Simulator sim(opt);
  sim.Reset(s, map, 3);
  const double wall = 11.95;
  // Stop at centre-to-surface 0.4 (> 0.35): no event.
  DriveToX(&sim, wall - 0.4, wall);
  EXPECT_NEAR(sim.WallDistance(), 0.4, 0.03);
  EXPECT_EQ(sim.result().collisions, 0);
  DriveToX(&sim, wall - 0.3, wall);
  EXPECT_EQ(sim.result().collisions, 1);
  EXPECT_EQ(sim.result().wall_collisions, 1);
  DriveToX(&sim, wall - 0.45, wall);  // not past 0.5: stays disarmed
  DriveToX(&sim, wall - 0.3, wall);
  EXPECT_EQ(sim.result().collisions, 1);
  DriveToX(&sim, wall - 0.7, wall);
  DriveToX(&sim, wall - 0.3, wall);
  EXPECT_EQ(sim.result().collisions, 2);
  EXPECT_EQ(sim.result().collision_events.back().source, CollisionSource::kWall);
}

TEST(Simulator, SourcesReArmIndependently) {
  // Two discs 1.0 m apart on the robot's line: passing both without ever being 0.5 m away
  // from the second after leaving the first still counts two events (one per source).
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 5.0), Vec2(11.0, 9.0));
  AddStationaryObstacle(&s, Vec2(5.0, 5.0));
  AddStationaryObstacle(&s, Vec2(6.0, 5.0));
  SimOptions opt;
  opt.holonomic = true;
  Simulator sim(opt);
  sim.Reset(s, map, 3);
  DriveToX(&sim, 6.0, 6.0);
  EXPECT_EQ(sim.result().collisions, 2);
  EXPECT_EQ(sim.result().obstacle_collisions, 2);
}

TEST(Simulator, WatcherTriggerLatchesAndObstacleKeepsMoving) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(1.0, 5.0), Vec2(11.0, 9.0));
  Watcher w;
  w.name = "door";
  w.pos = Vec2(4.0, 5.0);
  w.range = 1.0;
  s.watchers.push_back(w);
  DynamicObstacle o;
  o.name = "walker";
  o.speed = 0.5;
  o.path = {Vec2(8.0, 2.0), Vec2(8.0, 8.0)};
  o.mode = MotionMode::kYoyo;
  o.triggers = {"door"};
  s.dynamic_obstacles.push_back(o);
  SimOptions opt;
  opt.holonomic = true;
  Simulator sim(opt);
  sim.Reset(s, map, 5);
  // Walk up to x = 2.5 (1.5 m from the watcher): the obstacle must not move.
  DriveToX(&sim, 2.5, 0.0);
  EXPECT_EQ(sim.AllObstacles()[0].position, Vec2(8.0, 2.0));
  EXPECT_EQ(sim.AllObstacles()[0].velocity, Vec2(0.0, 0.0));
  // Enter the range, then leave it again.
  DriveToX(&sim, 3.5, 0.0);
  const double t_in = sim.time();
  DriveToX(&sim, 1.5, 0.0);
  ASSERT_GT(sim.time(), t_in);
  const Vec2 p1 = sim.AllObstacles()[0].position;
  EXPECT_GT(p1.y(), 2.0) << "moving since the trigger";
  for (int i = 0; i < 20; ++i) sim.StepPhysics(VelocityCommand());
  EXPECT_NE(sim.AllObstacles()[0].position, p1) << "keeps moving after the robot left";
  EXPECT_NEAR(sim.AllObstacles()[0].velocity.norm(), 0.5, 1e-9);
}

TEST(Simulator, YoyoObstacleReversesAtItsEnds) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(1.0, 8.0), Vec2(11.0, 9.0));
  DynamicObstacle o;
  o.name = "yoyo";
  o.speed = 1.0;
  o.path = {Vec2(2.0, 2.0), Vec2(6.0, 2.0)};
  o.mode = MotionMode::kYoyo;
  s.dynamic_obstacles.push_back(o);
  SimOptions opt;
  opt.time_limit = 30.0;
  Simulator sim(opt);
  sim.Reset(s, map, 5);
  double min_x = 1e9, max_x = -1e9;
  int reversals = 0;
  double last_vx = 0.0;
  while (!sim.done()) {
    sim.StepPhysics(VelocityCommand());
    const Obstacle& ob = sim.AllObstacles()[0];
    EXPECT_NEAR(ob.position.y(), 2.0, 1e-12);
    min_x = std::min(min_x, ob.position.x());
    max_x = std::max(max_x, ob.position.x());
    if (last_vx != 0.0 && ob.velocity.x() != 0.0 && (ob.velocity.x() > 0) != (last_vx > 0)) {
      ++reversals;
      // A reversal happens at one of the two ends.
      const double end_dist =
          std::min(std::abs(ob.position.x() - 2.0), std::abs(ob.position.x() - 6.0));
      EXPECT_LT(end_dist, 1.0 * opt.physics_dt + 1e-9);
    }
    if (ob.velocity.x() != 0.0) last_vx = ob.velocity.x();
  }
  EXPECT_GE(min_x, 2.0 - 1e-9);
  EXPECT_LE(max_x, 6.0 + 1e-9);
  EXPECT_LT(min_x, 2.0 + opt.physics_dt);
  EXPECT_GT(max_x, 6.0 - opt.physics_dt);
  // 4 m legs at 1 m/s over 30 s: reversals at t = 4, 8, ..., 28.
  EXPECT_EQ(reversals, 7);
}

TEST(RunEpisode, StraightRunSucceeds) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 2.0), Vec2(9.0, 7.0), 1.0);
  StraightPlanner planner;
  SimOptions opt;
  const EpisodeResult r = RunEpisode(s, map, nullptr, &planner, opt, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kSuccess) << r.message;
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.reached_goal);
  ASSERT_TRUE(r.time_to_goal.has_value());
  EXPECT_LE(*r.time_to_goal, 180.0);
  EXPECT_DOUBLE_EQ(*r.time_to_goal, r.time);
  EXPECT_LE(r.final_distance_to_goal, s.goal_tolerance);
  const double straight = (s.goal - s.start).norm();
  EXPECT_GE(r.path_length, straight - s.goal_tolerance - 1e-9);
  EXPECT_LT(r.path_length, straight + 1.0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.subgoal_count, 0);  // no generator: the subgoal is the goal throughout
  EXPECT_EQ(r.local_calls, (r.physics_steps + 1) / 2);
  EXPECT_GT(r.min_wall_clearance, 0.0);
  EXPECT_EQ(r.local_planner, "straight");
  EXPECT_EQ(r.generator, "none");
}

TEST(RunEpisode, StandingStillTimesOut) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 2.0), Vec2(9.0, 7.0));
  ScriptedPlanner still([](const LocalObservation&) { return VelocityCommand(); });
  SimOptions opt;
  opt.time_limit = 5.0;
  const EpisodeResult r = RunEpisode(s, map, nullptr, &still, opt, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kTimeout);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_FALSE(r.time_to_goal.has_value());
  EXPECT_NEAR(r.time, 5.0, 1e-9);
  EXPECT_EQ(r.physics_steps, 100);
  EXPECT_DOUBLE_EQ(r.path_length, 0.0);
}

TEST(RunEpisode, ScenarioTimeLimitIsUsedWithoutOverride) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 2.0), Vec2(9.0, 7.0));
  s.time_limit = 2.0;
  ScriptedPlanner still([](const LocalObservation&) { return VelocityCommand(); });
  const EpisodeResult r = RunEpisode(s, map, nullptr, &still, SimOptions(), 1);
  EXPECT_EQ(r.status, EpisodeStatus::kTimeout);
  EXPECT_NEAR(r.time, 2.0, 1e-9);
}

TEST(RunEpisode, TwoCollisionsOnTheWayFailDespiteReachingTheGoal) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(1.5, 5.0), Vec2(10.0, 5.0));
  AddStationaryObstacle(&s, Vec2(4.0, 5.0));
  AddStationaryObstacle(&s, Vec2(7.0, 5.0));
  SimOptions opt;
  opt.holonomic = true;
  StraightPlanner planner;
  EpisodeResult r = RunEpisode(s, map, nullptr, &planner, opt, 1);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_EQ(r.collisions, 2);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status, EpisodeStatus::kTooManyCollisions);

  // One obstacle only: one collision is still a success (fewer than 2).
  s.dynamic_obstacles.pop_back();
  r = RunEpisode(s, map, nullptr, &planner, opt, 1);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_TRUE(r.success);

  // Stop on the first collision (training use).
  opt.stop_after_collisions = 1;
  r = RunEpisode(s, map, nullptr, &planner, opt, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kStoppedOnCollision);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_FALSE(r.success);
}

TEST(RunEpisode, BadInputsAreTypedStatuses) {
  auto map = RoomMap(12, 10);
  StraightPlanner planner;
  // Start inside the wall.
  Scenario s = MakeScenario(Vec2(0.01, 5.0), Vec2(9.0, 7.0));
  EpisodeResult r = RunEpisode(s, map, nullptr, &planner, SimOptions(), 1);
  EXPECT_EQ(r.status, EpisodeStatus::kInvalidStart);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.message.empty());
  // Null map.
  s = MakeScenario(Vec2(2.0, 5.0), Vec2(9.0, 7.0));
  r = RunEpisode(s, nullptr, nullptr, &planner, SimOptions(), 1);
  EXPECT_EQ(r.status, EpisodeStatus::kInvalidScenario);
  // Non-finite command.
  ScriptedPlanner nan_planner([](const LocalObservation&) {
    VelocityCommand c;
    c.v = std::nan("");
    return c;
  });
  r = RunEpisode(s, map, nullptr, &nan_planner, SimOptions(), 1);
  EXPECT_EQ(r.status, EpisodeStatus::kInvalidCommand);
  // A throwing planner.
  ScriptedPlanner thrower([](const LocalObservation& o) -> VelocityCommand {
    if (o.time > 1.0) throw std::runtime_error("boom");
    return VelocityCommand();
  });
  r = RunEpisode(s, map, nullptr, &thrower, SimOptions(), 1);
  EXPECT_EQ(r.status, EpisodeStatus::kPlannerError);
  EXPECT_NE(r.message.find("boom"), std::string::npos);
  // Invalid options and a null planner are API misuse.
  SimOptions bad;
  bad.physics_dt = -1;
  EXPECT_THROW(RunEpisode(s, map, nullptr, &planner, bad, 1), InputError);
  EXPECT_THROW(RunEpisode(s, map, nullptr, nullptr, SimOptions(), 1), std::invalid_argument);
}

/// A generator that hands out fixed subgoals in turn, advancing when the robot is close.
class ListGenerator : public WaypointGenerator {
 public:
  explicit ListGenerator(std::vector<Vec2> points) : points_(std::move(points)) {}
  std::string name() const override { return "list"; }
  void Reset(std::shared_ptr<const StaticMap>, const Vec2&, const Vec2& goal) override {
    goal_ = goal;
    next_ = 0;
    ++resets;
  }
  WaypointReport Update(const WaypointQuery& q) override {
    ++updates;
    last_time = q.time;
    while (next_ < points_.size() && (q.robot.position - points_[next_]).norm() < 0.5) ++next_;
    WaypointReport r;
    r.subgoal = next_ < points_.size() ? points_[next_] : goal_;
    r.subgoal_is_goal = next_ >= points_.size();
    r.planned_path = {q.robot.position, r.subgoal};
    r.global_time_s = 0.001;
    return r;
  }
  std::vector<Vec2> GlobalPath() const override { return points_; }
  int resets = 0, updates = 0;
  double last_time = 0.0;

 private:
  std::vector<Vec2> points_;
  Vec2 goal_ = Vec2::Zero();
  std::size_t next_ = 0;
};

TEST(RunEpisode, GeneratorRunsAtItsRateAndSubgoalChangesAreCounted) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 2.0), Vec2(10.0, 8.0));
  ListGenerator gen({Vec2(5.0, 2.0), Vec2(5.0, 7.0)});
  StraightPlanner planner;
  SimOptions opt;
  opt.waypoint_period = 0.2;
  opt.sensing_range = 2.5;
  opt.record_trace = true;
  const EpisodeResult r = RunEpisode(s, map, &gen, &planner, opt, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kSuccess) << r.message;
  EXPECT_EQ(gen.resets, 1);
  EXPECT_EQ(r.generator_calls, gen.updates);
  // Called at steps 0, 4, 8, ... of the episode's physics steps.
  EXPECT_EQ(gen.updates, (r.physics_steps + 3) / 4);
  EXPECT_EQ(r.subgoal_count, 3);  // two listed points and the goal
  ASSERT_EQ(r.trace.subgoals.size(), 3u);
  EXPECT_TRUE(r.trace.subgoals.back().is_goal);
  EXPECT_EQ(r.trace.global_path.size(), 2u);
  EXPECT_FALSE(r.trace.plans.empty());
  EXPECT_EQ(r.timings.global.count, gen.updates);
  EXPECT_DOUBLE_EQ(r.timings.global.max, 0.001);
  EXPECT_EQ(r.generator, "list");

  // The trace records every planner call and the robot's velocity.
  const EpisodeTrace& tr = r.trace;
  EXPECT_DOUBLE_EQ(tr.sensing_range, 2.5);
  ASSERT_EQ(tr.generator_calls.size(), static_cast<std::size_t>(r.generator_calls));
  ASSERT_EQ(tr.local_calls.size(), static_cast<std::size_t>(r.local_calls));
  for (std::size_t i = 0; i < tr.generator_calls.size(); ++i) {
    EXPECT_NEAR(tr.generator_calls[i].time, 0.2 * static_cast<double>(i), 1e-9);
    EXPECT_DOUBLE_EQ(tr.generator_calls[i].global_time_s, 0.001);
  }
  // Every subgoal change is a call whose subgoal it is.
  for (const SubgoalChange& c : tr.subgoals) {
    const auto call = std::find_if(tr.generator_calls.begin(), tr.generator_calls.end(),
                                   [&](const GeneratorCall& g) { return g.time == c.time; });
    ASSERT_NE(call, tr.generator_calls.end());
    EXPECT_EQ(call->subgoal, c.subgoal);
    EXPECT_EQ(call->subgoal_is_goal, c.is_goal);
  }
  ASSERT_EQ(tr.robot_velocity.size(), tr.time.size());
  ASSERT_EQ(tr.robot_omega.size(), tr.time.size());
  double fastest = 0.0;
  for (int f = 0; f < tr.num_frames(); ++f) {
    EXPECT_NEAR(tr.robot_velocity[f].norm(), tr.robot_speed[f], 1e-12);
    fastest = std::max(fastest, tr.robot_speed[f]);
  }
  EXPECT_GT(fastest, 0.1);
  // The JSON keeps the calls (without their wall-clock times) and the velocities.
  const EpisodeTrace back = TraceFromJson(TraceToJson(tr), "mem");
  ASSERT_EQ(back.generator_calls.size(), tr.generator_calls.size());
  EXPECT_EQ(back.generator_calls.back().subgoal, tr.generator_calls.back().subgoal);
  EXPECT_DOUBLE_EQ(back.generator_calls.back().global_time_s, 0.0);
  EXPECT_EQ(back.robot_velocity, tr.robot_velocity);
  EXPECT_EQ(back.robot_omega, tr.robot_omega);
  EXPECT_DOUBLE_EQ(back.sensing_range, 2.5);
  EXPECT_TRUE(back.local_calls.empty());
}

TEST(Simulator, SensingRangeSelectsObstacles) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(5.0, 5.0), Vec2(1.0, 9.0));
  AddStationaryObstacle(&s, Vec2(5.0 + 3.4, 5.0));  // within 3.5 m
  AddStationaryObstacle(&s, Vec2(5.0, 5.0 - 3.6));  // beyond
  Simulator sim;
  sim.Reset(s, map, 1);
  const LocalObservation& obs = sim.Observe();
  ASSERT_EQ(obs.obstacles.size(), 1u);
  EXPECT_EQ(obs.obstacles[0].id, 0);
  EXPECT_EQ(sim.ObserveForGenerator().obstacles.size(), 1u);
  SimOptions wide;
  wide.sensing_range = 4.0;
  Simulator sim2(wide);
  sim2.Reset(s, map, 1);
  EXPECT_EQ(sim2.Observe().obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(sim2.Observe().params.sensing_range, 4.0);
}

TEST(Simulator, WallsOccludeObstaclesWhenEnabled) {
  OccupancyGrid g = MakeRoom(12, 10);
  // A wall segment x in [6, 6.2], y in [3, 7].
  for (int ix = 120; ix < 124; ++ix) {
    for (int iy = 60; iy < 140; ++iy) g.set(ix, iy, Cell::kOccupied);
  }
  auto map = StaticMap::Build(g, 0.3);
  Scenario s = MakeScenario(Vec2(4.5, 5.0), Vec2(1.0, 1.0));
  AddStationaryObstacle(&s, Vec2(7.5, 5.0));  // behind the wall, 3 m away
  AddStationaryObstacle(&s, Vec2(4.5, 8.0));  // in the open, 3 m away
  SimOptions opt;
  Simulator open_sim(opt);
  open_sim.Reset(s, map, 1);
  EXPECT_EQ(open_sim.Observe().obstacles.size(), 2u);
  opt.occlusion = true;
  Simulator sim(opt);
  sim.Reset(s, map, 1);
  const LocalObservation& obs = sim.Observe();
  ASSERT_EQ(obs.obstacles.size(), 1u);
  EXPECT_EQ(obs.obstacles[0].id, 1);
  EXPECT_FALSE(sim.LineOfSight(Vec2(4.5, 5.0), Vec2(7.5, 5.0)));
  EXPECT_TRUE(sim.LineOfSight(Vec2(4.5, 5.0), Vec2(6.5, 9.5)));  // past the wall's end
  EXPECT_TRUE(sim.LineOfSight(Vec2(7.5, 5.0), Vec2(7.5, 2.0)));  // beside it
}

TEST(Simulator, AgentsMoveWithTheirVelocityAndAreSensedAndCollided) {
  auto map = RoomMap(12, 10);
  Scenario s = MakeScenario(Vec2(2.0, 5.0), Vec2(11.0, 9.0));
  SimOptions opt;
  Simulator sim(opt);
  sim.Reset(s, map, 1);
  const int a = sim.AddAgent(Vec2(6.0, 5.0), Vec2(-1.0, 0.0), 0.3);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(sim.Observe().obstacles.size(), 0u);  // 4 m away
  for (int i = 0; i < 20; ++i) sim.StepPhysics(VelocityCommand());
  EXPECT_NEAR(sim.agent(0).position.x(), 5.0, 1e-9);
  ASSERT_EQ(sim.Observe().obstacles.size(), 1u);
  EXPECT_EQ(sim.Observe().obstacles[0].id, 0);  // ids follow the scenario's (none here)
  EXPECT_THROW(sim.AddAgent(Vec2(1, 1), Vec2(0, 0)), std::logic_error);
  for (int i = 0; i < 60; ++i) sim.StepPhysics(VelocityCommand());
  EXPECT_EQ(sim.result().collisions, 1);
  EXPECT_EQ(sim.result().collision_events[0].source, CollisionSource::kAgent);
  sim.SetAgentVelocity(0, Vec2(0.0, 0.0));
  const Vec2 p = sim.agent(0).position;
  sim.Step(VelocityCommand());
  EXPECT_EQ(sim.agent(0).position, p);
  EXPECT_THROW(sim.SetAgent(3, Vec2(0, 0), Vec2(0, 0)), std::out_of_range);
}

TEST(Simulator, StepAndObserveDoNotAllocate) {
  auto map = RoomMap(20, 20);
  Scenario s = MakeScenario(Vec2(10.0, 10.0), Vec2(18.0, 18.0));
  for (int i = 0; i < 20; ++i) {
    DynamicObstacle o;
    o.name = "o" + std::to_string(i);
    o.speed = 0.5;
    o.path = {Vec2(2.0 + 0.8 * i, 2.0), Vec2(2.0 + 0.8 * i, 17.0), Vec2(3.0 + 0.8 * i, 17.0)};
    o.mode = i % 2 ? MotionMode::kYoyo : MotionMode::kLoop;
    s.dynamic_obstacles.push_back(o);
  }
  SimOptions opt;
  opt.occlusion = true;
  Simulator sim(opt);
  sim.Reset(s, map, 1);
  sim.AddAgent(Vec2(5.0, 5.0), Vec2(0.2, 0.1));
  VelocityCommand cmd;
  cmd.v = 0.5;
  cmd.omega = 0.3;
  for (int i = 0; i < 10; ++i) sim.Step(cmd);  // warm-up: first-step bookkeeping
  std::size_t sensed = 0;
  const long before = g_allocations.load();
  for (int i = 0; i < 500; ++i) {
    sensed += sim.Observe().obstacles.size();
    sensed += sim.ObserveForGenerator().obstacles.size();
    sim.Step(cmd);
  }
  const long allocations = g_allocations.load() - before;
  EXPECT_FALSE(sim.done());
  EXPECT_GT(sensed, 0u);
  EXPECT_EQ(allocations, 0) << "allocations in the hot path (" << sim.result().collisions
                            << " collision events)";
}

Scenario CrossingScenario() {
  Scenario s = MakeScenario(Vec2(1.5, 5.0), Vec2(10.5, 5.0));
  s.name = "crossing";
  for (int i = 0; i < 6; ++i) {
    DynamicObstacle o;
    o.name = "o" + std::to_string(i);
    o.speed = 0.3 + 0.1 * i;
    const double x = 3.0 + 1.2 * i;
    o.path = {Vec2(x, 1.5 + 0.3 * i), Vec2(x, 8.5)};
    o.mode = i % 2 ? MotionMode::kLoop : MotionMode::kYoyo;
    s.dynamic_obstacles.push_back(o);
  }
  return s;
}

TEST(RunEpisode, SameInputsGiveByteIdenticalMetrics) {
  auto map = RoomMap(12, 10);
  const Scenario s = CrossingScenario();
  StraightPlanner planner;
  SimOptions opt;
  opt.record_trace = true;
  const EpisodeResult a = RunEpisode(s, map, nullptr, &planner, opt, 42);
  const EpisodeResult b = RunEpisode(s, map, nullptr, &planner, opt, 42);
  EXPECT_NE(a.status, EpisodeStatus::kRunning);
  const std::string ja = EpisodeResultToJson(a, false), jb = EpisodeResultToJson(b, false);
  EXPECT_EQ(ja, jb);
  EXPECT_EQ(TraceToJson(a.trace), TraceToJson(b.trace));
  EXPECT_EQ(ja.find("timings"), std::string::npos);
  EXPECT_NE(EpisodeResultToJson(a, true).find("timings"), std::string::npos);
  // Traces agree with the metrics.
  EXPECT_EQ(a.trace.collisions.size(), static_cast<std::size_t>(a.collisions));
  EXPECT_EQ(a.trace.num_frames(), a.physics_steps + 1);
  EXPECT_EQ(a.trace.num_obstacles(), 6);
}

TEST(Trace, JsonRoundTripAndMalformedInput) {
  auto map = RoomMap(12, 10);
  StraightPlanner planner;
  SimOptions opt;
  opt.record_trace = true;
  opt.trace_every = 3;
  const EpisodeResult r = RunEpisode(CrossingScenario(), map, nullptr, &planner, opt, 1);
  const std::string text = TraceToJson(r.trace);
  const EpisodeTrace back = TraceFromJson(text, "mem");
  EXPECT_EQ(TraceToJson(back), text);
  EXPECT_EQ(back.num_frames(), r.trace.num_frames());
  EXPECT_THROW(TraceFromJson("{not json", "mem"), InputError);
  EXPECT_THROW(TraceFromJson("{\"format\": \"other\"}", "mem"), InputError);
  std::string broken = text;
  const auto pos = broken.find("\"robot_yaw\":[");
  ASSERT_NE(pos, std::string::npos);
  broken.insert(pos + 13, "\"x\",");
  try {
    TraceFromJson(broken, "mem");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot_yaw[0]");
  }
  // Optional per-frame arrays: absent is fine, present must have one entry per frame.
  std::string short_velocity = text;
  const auto v = short_velocity.find("\"robot_omega\":[");
  ASSERT_NE(v, std::string::npos);
  short_velocity.replace(v, 15, "\"robot_omega\":[1.0],\"x_omega\":[");
  try {
    TraceFromJson(short_velocity, "mem");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot_omega");
  }
}

}  // namespace
}  // namespace stwp
