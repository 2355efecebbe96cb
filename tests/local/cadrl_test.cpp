#include "stwp/local/cadrl.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/local/crossing.hpp"
#include "stwp/local/goal_seeking.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<const ValueNetwork> RandomCadrlNetwork(std::uint64_t seed) {
  auto net =
      std::make_shared<ValueNetwork>(ValueNetwork::DefaultShape(kCadrlFeatures), kCadrlFeatureSet);
  net->InitializeRandom(seed);
  return net;
}

/// A network that outputs 0: the value is the free-space value alone.
std::shared_ptr<const ValueNetwork> ZeroNetwork() {
  return std::make_shared<const ValueNetwork>(ValueNetwork::DefaultShape(kCadrlFeatures),
                                              kCadrlFeatureSet);
}

/// 0.3 m from an intermediate subgoal (inside the 0.5 m goal tolerance), moving towards it.
LocalObservation NearSubgoal() {
  LocalObservation obs;
  obs.robot.velocity = Vec2(0.5, 0.0);
  obs.subgoal = Vec2(0.3, 0.0);
  obs.subgoal_is_goal = false;
  return obs;
}

/// Q of a look-ahead that arrives at its first step: the goal reward discounted by one step.
double ArrivalQ(const LocalObservation& obs) {
  return CadrlDiscount(CadrlOptions().propagation_step, obs.params.v_max, CadrlRewardOptions());
}

Vec2 Rotate(const Vec2& v, double a) {
  return Vec2(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y());
}

TEST(CadrlJointState, InvariantUnderRigidMotionsOfTheWorld) {
  std::mt19937_64 rng = MakeRng(1, 0, "joint");
  for (int trial = 0; trial < 50; ++trial) {
    CadrlSelf self;
    self.position = Vec2(UniformReal(rng, -5, 5), UniformReal(rng, -5, 5));
    self.velocity = Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    self.yaw = UniformReal(rng, -kPi, kPi);
    self.goal = Vec2(UniformReal(rng, -5, 5), UniformReal(rng, -5, 5));
    Obstacle other;
    other.position = Vec2(UniformReal(rng, -5, 5), UniformReal(rng, -5, 5));
    other.velocity = Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    other.radius = UniformReal(rng, 0.2, 0.5);
    double f0[kCadrlFeatures], f1[kCadrlFeatures];
    CadrlJointState(self, other, f0);
    const double a = UniformReal(rng, -kPi, kPi);
    const Vec2 shift(UniformReal(rng, -10, 10), UniformReal(rng, -10, 10));
    CadrlSelf s2 = self;
    s2.position = Rotate(self.position, a) + shift;
    s2.velocity = Rotate(self.velocity, a);
    s2.yaw = self.yaw + a;
    s2.goal = Rotate(self.goal, a) + shift;
    Obstacle o2 = other;
    o2.position = Rotate(other.position, a) + shift;
    o2.velocity = Rotate(other.velocity, a);
    CadrlJointState(s2, o2, f1);
    for (int i = 0; i < kCadrlFeatures; ++i) EXPECT_NEAR(f0[i], f1[i], 1e-9) << "feature " << i;
    EXPECT_NEAR(f0[0], std::min((self.goal - self.position).norm(), kCadrlMaxGoalDistanceFeature),
                1e-12);
    EXPECT_NEAR(f0[13], (other.position - self.position).norm(), 1e-12);
  }
  // An agent on the line to the goal lies on the frame's +x axis.
  CadrlSelf self;
  self.goal = Vec2(0.0, 5.0);
  Obstacle ahead;
  ahead.position = Vec2(0.0, 2.0);
  double f[kCadrlFeatures];
  CadrlJointState(self, ahead, f);
  EXPECT_NEAR(f[7], 2.0, 1e-12);
  EXPECT_NEAR(f[8], 0.0, 1e-12);
}

TEST(CadrlPropagation, MatchesTheSimulatorsDifferentialDrive) {
  // Open map; the robot starts moving; the look-ahead model must land where the simulator does.
  OccupancyGrid grid(100, 100, 0.1, Vec2(-5.0, -5.0));
  const auto map = StaticMap::Build(grid, 0.3);
  Scenario scenario;
  scenario.start = Vec2(-2.0, 0.0);
  scenario.goal = Vec2(4.0, 0.0);
  Simulator sim;
  sim.Reset(scenario, map, 1);
  const RobotParams params = sim.robot_params();
  VelocityCommand warm;
  warm.v = 0.7;
  warm.omega = 0.4;
  for (int i = 0; i < 6; ++i) sim.StepPhysics(warm);
  const LocalObservation obs = sim.Observe();
  const UnicycleState start = UnicycleFromObservation(obs);
  for (const CadrlAction action :
       {CadrlAction{1.0, -1.0}, CadrlAction{0.0, 0.8}, CadrlAction{0.5, 0.0}}) {
    Simulator copy;
    copy.Reset(scenario, map, 1);
    for (int i = 0; i < 6; ++i) copy.StepPhysics(warm);
    VelocityCommand cmd;
    cmd.v = action.v;
    cmd.omega = action.omega;
    for (int i = 0; i < 5; ++i) copy.StepPhysics(cmd);
    const UnicycleState end = PropagateUnicycle(start, action, params, 0.25, 0.05, nullptr);
    EXPECT_NEAR((end.position - copy.robot().position).norm(), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(end.yaw - copy.robot().yaw), 0.0, 1e-9);
    EXPECT_NEAR(end.omega, copy.robot().omega, 1e-12);
  }
}

TEST(CadrlActions, StayWithinTheRobotLimits) {
  const CadrlPolicy policy(RandomCadrlNetwork(1), CadrlOptions());
  RobotParams params;
  for (double v : {0.0, 0.1, 0.5, 0.95, 1.0}) {
    UnicycleState s;
    s.v = v;
    const std::vector<CadrlAction> actions = policy.Actions(s, params);
    EXPECT_GE(actions.size(), 3u * 7u);
    for (const CadrlAction& a : actions) {
      EXPECT_GE(a.v, 0.0);
      EXPECT_LE(a.v, params.v_max);
      EXPECT_LE(std::abs(a.omega), params.omega_max);
    }
  }
}

TEST(CadrlReward, FollowsTheSpec) {
  const CadrlRewardOptions o;
  EXPECT_DOUBLE_EQ(CadrlReward(-0.01, false, o), -0.25);
  EXPECT_DOUBLE_EQ(CadrlReward(-0.01, true, o), -0.25);  // a collision outweighs the goal
  EXPECT_DOUBLE_EQ(CadrlReward(0.1, false, o), -0.1 - 0.05);
  EXPECT_DOUBLE_EQ(CadrlReward(0.5, true, o), 1.0);
  EXPECT_DOUBLE_EQ(CadrlReward(0.5, false, o), 0.0);
  EXPECT_NEAR(CadrlDiscount(2.0, 1.0, o), 0.81, 1e-12);
}

TEST(CadrlPolicy, NeverPicksAnActionThatRunsIntoAWall) {
  // A wall 0.9 m ahead of a robot driving at it at full speed; the network knows no walls.
  OccupancyGrid grid(80, 80, 0.05, Vec2(-2.0, -2.0));
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 58; ix < 62; ++ix) grid.set(ix, iy, Cell::kOccupied);  // x in [0.9, 1.1)
  }
  const auto map = StaticMap::Build(grid, 0.3);
  const CadrlPolicy policy(RandomCadrlNetwork(2), CadrlOptions());
  LocalObservation obs;
  obs.robot.position = Vec2(0.0, 0.0);
  obs.robot.velocity = Vec2(1.0, 0.0);
  obs.subgoal = Vec2(1.8, 0.0);  // behind the wall
  obs.map = map.get();
  const CadrlDecision d = policy.Decide(obs);
  EXPECT_GT(d.num_wall_rejected, 0);
  // The chosen look-ahead and its braking distance keep the clearance.
  std::vector<Vec2> samples;
  const UnicycleState end =
      PropagateUnicycle(UnicycleFromObservation(obs), d.action, obs.params, 0.25, 0.05, &samples);
  for (const Vec2& p : samples) EXPECT_GE(map->esdf.Distance(p) - 0.3, 0.05 - 1e-9);
  const double brake = end.v * end.v / (2.0 * obs.params.a_max);
  const Vec2 stop = end.position + brake * Vec2(std::cos(end.yaw), std::sin(end.yaw));
  EXPECT_GE(map->esdf.Distance(stop) - 0.3, 0.05 - 1e-9);
  // Pressed against the wall every action is rejected: the escape keeps the most clearance.
  obs.robot.position = Vec2(0.58, 0.0);
  const CadrlDecision escape = policy.Decide(obs);
  EXPECT_TRUE(escape.wall_escape);
}

TEST(CadrlPolicy, DrivesThroughAnIntermediateSubgoal) {
  // 0.3 m from a subgoal (inside the 0.5 m goal tolerance), moving towards it. As the final
  // goal that is arrival and every action scores the same; as an intermediate subgoal it is a
  // point to pass: the robot keeps going at full speed, straight on.
  const auto zero = ZeroNetwork();
  const CadrlPolicy policy(zero, CadrlOptions());
  LocalObservation obs = NearSubgoal();
  const CadrlDecision through = policy.Decide(obs);
  EXPECT_DOUBLE_EQ(through.action.v, obs.params.v_max);
  EXPECT_DOUBLE_EQ(through.action.omega, 0.0);
  obs.subgoal_is_goal = true;
  const CadrlDecision arrive = policy.Decide(obs);
  EXPECT_NEAR(arrive.q_value, ArrivalQ(obs), 1e-12);
}

TEST(CadrlPolicy, StopsAtAHoldSubgoalInsteadOfPassingIt) {
  // The same state as above with the subgoal marked as a hold (the generator's timed plan
  // waits there): it is treated as an arrival, as the final goal is, not passed through.
  const auto zero = ZeroNetwork();
  const CadrlPolicy policy(zero, CadrlOptions());
  LocalObservation obs = NearSubgoal();
  obs.subgoal_hold = true;
  const CadrlDecision hold = policy.Decide(obs);
  EXPECT_NEAR(hold.q_value, ArrivalQ(obs), 1e-12);
  // Driven by the planner in the simulator, a robot sent to a hold subgoal 2 m ahead stops
  // within the goal tolerance and stays; a pass-through subgoal it crosses at full speed.
  Scenario scene;
  scene.start = Vec2(0.0, 0.0);
  scene.goal = Vec2(20.0, 0.0);
  scene.time_limit = 12.0;
  const auto open = StaticMap::Build(OccupancyGrid(500, 100, 0.05, Vec2(-2.0, -2.5)), 0.3);
  for (const bool with_hold : {true, false}) {
    CadrlPlanner planner(zero, CadrlOptions());
    Simulator sim;
    sim.Reset(scene, open, 1);
    sim.SetSubgoal(Vec2(2.0, 0.0), false, with_hold);
    double crossing_speed = -1.0;  // speed where the robot first reaches x = 2 (-1: never)
    while (!sim.done()) {
      const VelocityCommand cmd = planner.Act(sim.Observe());
      sim.StepPhysics(cmd);
      if (crossing_speed < 0.0 && sim.robot().position.x() >= 2.0)
        crossing_speed = sim.robot().velocity.norm();
    }
    if (with_hold) {
      EXPECT_NEAR(sim.robot().position.x(), 2.0, 0.5) << "stopped at the hold subgoal";
      EXPECT_LT(sim.robot().velocity.norm(), 0.05);
      EXPECT_LT(crossing_speed, 0.5);
    } else {
      EXPECT_GT(crossing_speed, 0.9) << "passed the subgoal at speed";
    }
  }
}

TEST(CadrlPlanner, StallRecoveryLeavesADoorJamb) {
  // A wall across y = 1 with a 1.2 m door to the left of the robot; the goal is up and to the
  // right, so the straight line to it cuts the wall. The value (straight-line distance and
  // heading) makes the robot drive at the wall until every forward move is vetoed, and then
  // stopping beats every turn: a fixed point. The stall recovery turns it to a visible point
  // of the shortest path through the door.
  OccupancyGrid grid(120, 120, 0.05, Vec2(-3.0, -2.0));
  for (int ix = 0; ix < grid.width(); ++ix) {
    const double x = grid.origin().x() + (ix + 0.5) * grid.resolution();
    // The door.
    if (x > -1.8 && x < -0.6) continue;
    for (int iy = 60; iy < 64; ++iy) grid.set(ix, iy, Cell::kOccupied);  // y in [1.0, 1.2)
  }
  const auto map = StaticMap::Build(grid, 0.3);
  Scenario scenario;
  scenario.start = Vec2(0.0, -0.5);
  scenario.start_yaw = kPi / 2;
  scenario.goal = Vec2(1.5, 2.5);
  scenario.time_limit = 40.0;
  SimOptions sim;
  const std::string path = DefaultCadrlModelPath();
  CadrlOptions off;
  off.stall_time = 0.0;
  CadrlPlanner without(path, off);
  const EpisodeResult stuck = RunEpisode(scenario, map, nullptr, &without, sim, 1);
  EXPECT_EQ(stuck.status, EpisodeStatus::kTimeout) << "the scene no longer stalls CADRL";
  CadrlPlanner with(path);
  const EpisodeResult r = RunEpisode(scenario, map, nullptr, &with, sim, 1);
  EXPECT_EQ(r.status, EpisodeStatus::kSuccess) << ToString(r.status);
  EXPECT_EQ(r.collisions, 0);
}

TEST(CadrlPolicy, SameObservationSameDecision) {
  const CadrlPolicy policy(RandomCadrlNetwork(3), CadrlOptions());
  LocalObservation obs;
  obs.subgoal = Vec2(3.0, 1.0);
  obs.obstacles.push_back({0, Vec2(1.5, 0.2), Vec2(-0.5, 0.0), 0.3});
  obs.obstacles.push_back({1, Vec2(0.5, -1.0), Vec2(0.0, 0.8), 0.3});
  const CadrlDecision a = policy.Decide(obs), b = policy.Decide(obs);
  EXPECT_EQ(a.action.v, b.action.v);
  EXPECT_EQ(a.action.omega, b.action.omega);
  EXPECT_EQ(a.q_value, b.q_value);
  EXPECT_EQ(a.num_neighbors_used, 2);
}

TEST(CadrlFreeSpaceValue, PrefersCloserAlignedAndFasterStates) {
  const CadrlRewardOptions reward;
  CadrlSelf s;
  s.goal = Vec2(5.0, 0.0);
  const double base = CadrlFreeSpaceValue(s, 0.5, reward);
  EXPECT_GT(base, 0.0);
  EXPECT_LT(base, 1.0);
  CadrlSelf closer = s;
  closer.position = Vec2(1.0, 0.0);
  EXPECT_GT(CadrlFreeSpaceValue(closer, 0.5, reward), base);
  CadrlSelf turned = s;
  turned.yaw = 2.0;
  EXPECT_LT(CadrlFreeSpaceValue(turned, 0.5, reward), base);
  CadrlSelf moving = s;
  moving.velocity = Vec2(0.8, 0.0);
  EXPECT_GT(CadrlFreeSpaceValue(moving, 0.5, reward), base);
  CadrlSelf arrived = s;
  arrived.position = Vec2(4.7, 0.0);
  EXPECT_DOUBLE_EQ(CadrlFreeSpaceValue(arrived, 0.5, reward), reward.goal_reward);
}

TEST(CadrlPlanner, WithAZeroNetworkTheFreeSpaceValueAloneReachesTheGoal) {
  // The network only adds what the free-space value misses; with nothing learned and
  // nobody around, the look-ahead alone must drive to the goal, from any heading.
  const auto zero = ZeroNetwork();
  CadrlPlanner planner(zero, CadrlOptions());
  CrossingWorld world;
  for (double yaw : {kPi / 2, 0.0, -kPi / 2, 3.0}) {
    CrossingScene scene;
    scene.start = Vec2(0.0, -4.0);
    scene.goal = Vec2(0.0, 4.0);
    scene.start_yaw = yaw;
    world.Reset(scene, 1);
    planner.Reset(1);
    while (!world.done()) world.Advance(planner.Act(world.Observe()), 0.1);
    EXPECT_TRUE(world.result().success) << "start yaw " << yaw;
    // 7.5 m at 1 m/s plus turning and accelerating.
    EXPECT_LT(world.result().time, 7.5 + std::abs(WrapAngle(yaw - kPi / 2)) + 2.0);
  }
}

TEST(CadrlPlanner, CommittedModelLoadsAndBeatsStraightToGoal) {
  const std::string path = DefaultCadrlModelPath();
  ASSERT_TRUE(std::ifstream(path).good()) << "committed model missing: " << path;
  CadrlPlanner cadrl(path);
  GoalSeekingPlanner straight;
  CircleCrossingOptions scene;
  const int episodes = 12;
  const CrossingEvalSummary a =
      EvaluateCircleCrossing(&cadrl, scene, CrossingWorldOptions(), episodes, 2024);
  const CrossingEvalSummary b =
      EvaluateCircleCrossing(&straight, scene, CrossingWorldOptions(), episodes, 2024);
  EXPECT_GT(a.success_rate, b.success_rate);
  EXPECT_LT(a.collision_rate, b.collision_rate);
  EXPECT_GE(a.success_rate, 0.5);
}

// Restores STWP_DATA_DIR as it was when the test started.
class DataDirGuard {
 public:
  DataDirGuard() {
    const char* v = std::getenv("STWP_DATA_DIR");
    if (v != nullptr) {
      saved_ = v;
      had_ = true;
    }
  }
  ~DataDirGuard() {
    if (had_) {
      setenv("STWP_DATA_DIR", saved_.c_str(), 1);
    } else {
      unsetenv("STWP_DATA_DIR");
    }
  }

 private:
  std::string saved_;
  bool had_ = false;
};

TEST(DefaultCadrlModelPath, SearchesTheDataDirectoriesInOrderAndNamesThemWhenMissing) {
  namespace fs = std::filesystem;
  const DataDirGuard guard;
  unsetenv("STWP_DATA_DIR");
  // Without the variable: the program's prefix, the source tree, the configured install
  // prefix last; this build tree has no share/stwp beside bin/, so the checkout's weights are
  // found (even where an older stwp is installed under the configured prefix).
  const std::vector<std::string> paths = CadrlModelSearchPaths();
  ASSERT_EQ(paths.size(), 3u);
  const fs::path source = fs::path(STWP_SOURCE_DATA_DIR) / "local" / "models" / "cadrl.bin";
  EXPECT_EQ(fs::path(paths[1]), source);
  if (!fs::exists(paths[0])) {
    EXPECT_EQ(fs::path(DefaultCadrlModelPath()), source);
  }

  // A set STWP_DATA_DIR is the only place looked at.
  const fs::path dir =
      fs::temp_directory_path() / ("stwp_cadrl_data_dir_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "local" / "models");
  setenv("STWP_DATA_DIR", dir.c_str(), 1);
  ASSERT_EQ(CadrlModelSearchPaths().size(), 1u);
  try {
    DefaultCadrlModelPath();
    ADD_FAILURE() << "no error without weights under " << dir;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "local" / "models" / "cadrl.bin").string()),
              std::string::npos)
        << e.what();
  }
  fs::copy_file(source, dir / "local" / "models" / "cadrl.bin");
  EXPECT_EQ(fs::path(DefaultCadrlModelPath()), dir / "local" / "models" / "cadrl.bin");
  const CadrlPlanner planner(DefaultCadrlModelPath());
  EXPECT_EQ(planner.name(), "cadrl");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stwp
