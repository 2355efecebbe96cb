#include "stwp/sim/scenario.hpp"

#include <gtest/gtest.h>

#include "shared_data.hpp"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stwp/core/map_io.hpp"

namespace stwp {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string ArenaDir() { return std::string(STWP_SHARED_DATA_DIR) + "/arena/scenarios"; }
std::string ArenaFile(const char* name) { return ArenaDir() + "/" + name; }

#define SKIP_WITHOUT_SHARED_DATA()                            \
  do {                                                        \
    if (!std::filesystem::exists(ArenaDir())) {               \
      STWP_REQUIRE_SHARED_DATA(ArenaDir()); \
    }                                                         \
  } while (0)

std::filesystem::path TempDir() {
  auto dir =
      std::filesystem::temp_directory_path() / ("stwp_scenario_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// ---------------------------------------------------------------------------------------------
// The real arena-rosnav files
// ---------------------------------------------------------------------------------------------

struct ArenaCounts {
  const char* file;
  std::size_t dynamic, circles, watchers;
  double speed;
  const char* scene;
  Vec2 start, goal;
};

class ArenaFileTest : public ::testing::TestWithParam<ArenaCounts> {};

TEST_P(ArenaFileTest, LoadsWithTheFilesCounts) {
  SKIP_WITHOUT_SHARED_DATA();
  const ArenaCounts& c = GetParam();
  const std::string path = ArenaFile(c.file);
  const std::vector<Scenario> all = LoadScenarios(path);
  ASSERT_EQ(all.size(), 1u);
  const Scenario& s = all[0];
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.name, c.scene);
  EXPECT_EQ(s.repeats, 15);
  EXPECT_EQ(s.dynamic_obstacles.size(), c.dynamic);
  EXPECT_EQ(s.static_circles.size(), c.circles);
  EXPECT_TRUE(s.static_polygons.empty());
  EXPECT_EQ(s.watchers.size(), c.watchers);
  EXPECT_EQ(s.start, c.start);
  EXPECT_EQ(s.goal, c.goal);
  // File order is kept (dynamic_obs_10 comes after dynamic_obs_9, not after dynamic_obs_1).
  for (std::size_t i = 0; i < s.dynamic_obstacles.size(); ++i) {
    const DynamicObstacle& d = s.dynamic_obstacles[i];
    EXPECT_EQ(d.name, "dynamic_obs_" + std::to_string(i));
    EXPECT_EQ(d.radius, 0.3);
    EXPECT_EQ(d.speed, c.speed);
    EXPECT_EQ(d.mode, MotionMode::kYoyo);
    EXPECT_EQ(d.path.size(), 2u);
    EXPECT_EQ(d.triggers.size(), 1u);
  }
  for (std::size_t j = 0; j < s.watchers.size(); ++j) {
    EXPECT_EQ(s.watchers[j].name, "watcher_" + std::to_string(j));
    EXPECT_GT(s.watchers[j].range, 0.0);
  }
  EXPECT_EQ(LoadScenario(path).dynamic_obstacles.size(), c.dynamic);
  EXPECT_THROW(LoadScenario(path, 1), InputError);
  EXPECT_THROW(LoadScenario(path, -1), InputError);
}

// Counts read off the files themselves. obstacle_map1_obs20.json holds 21 dynamic obstacles
// (dynamic_obs_0 .. dynamic_obs_20) despite its name.
INSTANTIATE_TEST_SUITE_P(
    SharedData, ArenaFileTest,
    ::testing::Values(ArenaCounts{"obstacle_map1_obs05.json", 5, 24, 5, 0.3, "obstacle_map_1",
                                  Vec2(0, 0), Vec2(22, 9)},
                      ArenaCounts{"obstacle_map1_obs10.json", 10, 24, 9, 0.5, "obstacle_map_0",
                                  Vec2(-3, 12), Vec2(23, 1)},
                      ArenaCounts{"obstacle_map1_obs20.json", 21, 0, 9, 0.3, "obstacle_map_0",
                                  Vec2(-3, 12), Vec2(23, 1)}),
    [](const ::testing::TestParamInfo<ArenaCounts>& p) {
      return std::string(p.param.file).substr(14, 5);  // "obstacle_map1_obs05.json" -> "obs05"
    });

TEST(ArenaScenarioTest, RelativeWaypointsAreOffsetsFromStart) {
  SKIP_WITHOUT_SHARED_DATA();
  const Scenario s = LoadScenario(ArenaFile("obstacle_map1_obs05.json"));
  // dynamic_obs_0: start_pos [4, -3, 0], waypoints [[-3, 3, 0]], relative.
  const DynamicObstacle& d = s.dynamic_obstacles[0];
  EXPECT_EQ(d.path[0], Vec2(4, -3));
  EXPECT_EQ(d.path[1], Vec2(1, 0));
  EXPECT_EQ(d.triggers, std::vector<std::string>{"watcher_0"});
  // static_obs_1: circle x 9.22, y -1.2, radius 1.3; watcher_3: pos [12, 4], range 4.5.
  EXPECT_EQ(s.static_circles[1].name, "static_obs_1");
  EXPECT_EQ(s.static_circles[1].center, Vec2(9.22, -1.2));
  EXPECT_EQ(s.static_circles[1].radius, 1.3);
  EXPECT_EQ(s.watchers[3].pos, Vec2(12, 4));
  EXPECT_EQ(s.watchers[3].range, 4.5);
}

// Every obstacle of the 21-obstacle file: waits until its watcher latches, then moves at
// linear_velocity, reaches its waypoint, reverses, and is back at its start one period later.
TEST(ArenaScenarioTest, TriggeredYoyoMotionOnRealFile) {
  SKIP_WITHOUT_SHARED_DATA();
  const Scenario s = LoadScenario(ArenaFile("obstacle_map1_obs20.json"));
  ScenarioClock clock(s);
  ASSERT_EQ(clock.num_obstacles(), 21);
  // Robot far from everything: nothing latches, every obstacle waits at its start.
  clock.Update(0.0, Vec2(-100, -100));
  for (int i = 0; i < clock.num_obstacles(); ++i) {
    EXPECT_EQ(clock.ActivationTime(i), kInf);
    for (double t : {0.0, 5.0, 100.0}) {
      EXPECT_EQ(clock.Position(i, t), s.dynamic_obstacles[i].path[0]);
      EXPECT_EQ(clock.Velocity(i, t), Vec2::Zero());
    }
  }
  // Visit each watcher in turn (one second apart), then leave.
  for (int j = 0; j < clock.num_watchers(); ++j) {
    clock.Update(1.0 + j, clock.watcher(j).pos);
    EXPECT_TRUE(clock.IsTriggered(clock.watcher(j).name));
  }
  clock.Update(20.0, Vec2(-100, -100));
  for (int i = 0; i < clock.num_obstacles(); ++i) {
    const DynamicObstacle& d = s.dynamic_obstacles[i];
    const double t0 = clock.ActivationTime(i);
    // A watcher may also latch early because the robot stood inside it while visiting
    // another one: the activation time is its latch time, never later than our visit.
    EXPECT_EQ(t0, clock.LatchTime(d.triggers[0]));
    EXPECT_LE(t0, 1.0 + std::stoi(d.triggers[0].substr(8)));
    const double L = (d.path[1] - d.path[0]).norm();
    const double T = L / d.speed;
    EXPECT_EQ(clock.Position(i, t0 - 0.5), d.path[0]);
    EXPECT_LT((clock.Position(i, t0 + T) - d.path[1]).norm(), 1e-9);
    EXPECT_LT((clock.Position(i, t0 + 2 * T) - d.path[0]).norm(), 1e-9);
    EXPECT_LT((clock.Position(i, t0 + 5 * T) - d.path[1]).norm(), 1e-9);
    const Vec2 dir = (d.path[1] - d.path[0]) / L;
    for (double f : {0.1, 0.5, 0.9}) {
      EXPECT_LT((clock.Velocity(i, t0 + f * T) - d.speed * dir).norm(), 1e-12);
      EXPECT_LT((clock.Velocity(i, t0 + (1 + f) * T) + d.speed * dir).norm(), 1e-12);
      const double h = 1e-4, t = t0 + f * T;
      const Vec2 fd = (clock.Position(i, t + h) - clock.Position(i, t - h)) / (2 * h);
      EXPECT_NEAR(fd.norm(), d.speed, 1e-9);
    }
  }
}

TEST(ArenaScenarioTest, StartAndGoalAreValidOnMap1WithStaticObstacles) {
  SKIP_WITHOUT_SHARED_DATA();
  const std::string yaml = std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/map.yaml";
  if (!std::filesystem::exists(yaml)) STWP_REQUIRE_SHARED_DATA(yaml);
  const OccupancyGrid map = LoadRosMap(yaml);
  for (const char* f :
       {"obstacle_map1_obs05.json", "obstacle_map1_obs10.json", "obstacle_map1_obs20.json"}) {
    const Scenario s = LoadScenario(ArenaFile(f));
    OccupancyGrid with_static = map;
    ApplyStaticObstacles(s, &with_static);
    EXPECT_NO_THROW(ValidateScenario(s, with_static)) << f;
    EXPECT_GE(with_static.CountBlocked(), map.CountBlocked());
    for (const StaticCircle& c : s.static_circles) {
      if (map.InBoundsWorld(c.center)) {
        EXPECT_TRUE(with_static.IsBlockedWorld(c.center)) << c.name;
      }
    }
  }
}

TEST(ArenaScenarioTest, ArenaFileRoundTripsThroughStwpFormat) {
  SKIP_WITHOUT_SHARED_DATA();
  const Scenario s = LoadScenario(ArenaFile("obstacle_map1_obs10.json"));
  const std::string path = (TempDir() / "obs10.stwp.json").string();
  SaveScenario(s, path);
  const Scenario back = LoadScenario(path);
  EXPECT_EQ(back.source, path);
  EXPECT_EQ(SerializeScenario(back), SerializeScenario(s));
  ASSERT_EQ(back.dynamic_obstacles.size(), s.dynamic_obstacles.size());
  for (std::size_t i = 0; i < s.dynamic_obstacles.size(); ++i) {
    EXPECT_EQ(back.dynamic_obstacles[i].path, s.dynamic_obstacles[i].path);
  }
}

// ---------------------------------------------------------------------------------------------
// Motion of one obstacle
// ---------------------------------------------------------------------------------------------

DynamicObstacle MakeObstacle(MotionMode mode) {
  DynamicObstacle d;
  d.name = "o";
  d.speed = 0.5;
  d.mode = mode;
  d.path = {Vec2(0, 0), Vec2(3, 0), Vec2(3, 4)};  // legs 3 and 4: L = 7; closing leg 5
  return d;
}

TEST(DynamicObstacleTest, YoyoGoesForwardThenBackAndRepeats) {
  const DynamicObstacle d = MakeObstacle(MotionMode::kYoyo);
  const double T = 7.0 / 0.5;  // one way
  EXPECT_DOUBLE_EQ(d.CycleLength(), 14.0);
  EXPECT_EQ(d.PositionAt(-1.0), Vec2(0, 0));
  EXPECT_EQ(d.VelocityAt(-1.0), Vec2::Zero());
  EXPECT_EQ(d.VelocityAt(0.0), Vec2(0.5, 0));
  EXPECT_LT((d.PositionAt(2.0) - Vec2(1, 0)).norm(), 1e-12);
  EXPECT_LT((d.PositionAt(8.0) - Vec2(3, 1)).norm(), 1e-12);  // 4 m: 3 along x, 1 along y
  EXPECT_LT((d.PositionAt(T) - Vec2(3, 4)).norm(), 1e-12);
  EXPECT_LT((d.PositionAt(2 * T) - Vec2(0, 0)).norm(), 1e-12);
  for (double x : {0.3, 2.0, 5.5, 9.0, 13.7}) {
    // Mirror symmetry about the far end, and periodicity.
    EXPECT_LT((d.PositionAt(T + x) - d.PositionAt(T - x)).norm(), 1e-9) << x;
    EXPECT_LT((d.VelocityAt(T + x) + d.VelocityAt(T - x)).norm(), 1e-9) << x;
    EXPECT_LT((d.PositionAt(3 * 2 * T + x) - d.PositionAt(x)).norm(), 1e-9) << x;
  }
  // Reverses at both ends: velocity just before the far end is +y, just after is -y.
  EXPECT_LT((d.VelocityAt(T - 0.1) - Vec2(0, 0.5)).norm(), 1e-12);
  EXPECT_LT((d.VelocityAt(T + 0.1) - Vec2(0, -0.5)).norm(), 1e-12);
  EXPECT_LT((d.VelocityAt(2 * T - 0.1) - Vec2(-0.5, 0)).norm(), 1e-12);
  EXPECT_LT((d.VelocityAt(2 * T + 0.1) - Vec2(0.5, 0)).norm(), 1e-12);
}

TEST(DynamicObstacleTest, LoopReturnsStraightToStart) {
  const DynamicObstacle d = MakeObstacle(MotionMode::kLoop);
  EXPECT_DOUBLE_EQ(d.CycleLength(), 12.0);
  const double T = 12.0 / 0.5;
  EXPECT_LT((d.PositionAt(14.0) - Vec2(3, 4)).norm(), 1e-12);
  // Halfway along the closing leg (3,4) -> (0,0).
  EXPECT_LT((d.PositionAt(14.0 + 5.0) - Vec2(1.5, 2)).norm(), 1e-12);
  EXPECT_LT((d.VelocityAt(19.0) - 0.5 * Vec2(-0.6, -0.8)).norm(), 1e-12);
  EXPECT_LT((d.PositionAt(T) - Vec2(0, 0)).norm(), 1e-12);
  EXPECT_LT((d.PositionAt(T + 2.0) - Vec2(1, 0)).norm(), 1e-12);
}

TEST(DynamicObstacleTest, OnceStopsAtTheEnd) {
  const DynamicObstacle d = MakeObstacle(MotionMode::kOnce);
  EXPECT_DOUBLE_EQ(d.CycleLength(), 7.0);
  EXPECT_LT((d.PositionAt(13.9) - d.PositionAt(14.0)).norm(), 0.051);
  EXPECT_EQ(d.PositionAt(14.0), Vec2(3, 4));
  EXPECT_EQ(d.PositionAt(1000.0), Vec2(3, 4));
  EXPECT_EQ(d.VelocityAt(14.0), Vec2::Zero());
  EXPECT_EQ(d.VelocityAt(1000.0), Vec2::Zero());
  EXPECT_LT((d.VelocityAt(13.9) - Vec2(0, 0.5)).norm(), 1e-12);
}

// In every mode the obstacle moves continuously at exactly `speed` (where it moves), and the
// velocity is the derivative of the position.
TEST(DynamicObstacleTest, ContinuousMotionAtConstantSpeed) {
  for (MotionMode mode : {MotionMode::kYoyo, MotionMode::kLoop, MotionMode::kOnce}) {
    DynamicObstacle d = MakeObstacle(mode);
    d.path.push_back(Vec2(3, 4));  // a zero-length leg must not disturb anything
    d.path.push_back(Vec2(-1, 6));
    const double dt = 0.01;
    Vec2 prev = d.PositionAt(0.0);
    for (double t = dt; t < 80.0; t += dt) {
      const Vec2 p = d.PositionAt(t);
      EXPECT_LE((p - prev).norm(), d.speed * dt + 1e-9) << ToString(mode) << " t=" << t;
      prev = p;
      const double v = d.VelocityAt(t).norm();
      EXPECT_TRUE(std::abs(v - d.speed) < 1e-12 || (mode == MotionMode::kOnce && v == 0.0));
    }
    for (double t : {1.234, 17.77, 31.01, 44.4}) {
      const double h = 1e-6;
      const Vec2 fd = (d.PositionAt(t + h) - d.PositionAt(t - h)) / (2 * h);
      EXPECT_LT((fd - d.VelocityAt(t)).norm(), 1e-6) << ToString(mode) << " t=" << t;
    }
  }
}

TEST(DynamicObstacleTest, DegenerateAndBadInputs) {
  DynamicObstacle d = MakeObstacle(MotionMode::kYoyo);
  d.path = {Vec2(2, 2), Vec2(2, 2)};
  for (MotionMode mode : {MotionMode::kYoyo, MotionMode::kLoop, MotionMode::kOnce}) {
    d.mode = mode;
    EXPECT_EQ(d.PositionAt(10.0), Vec2(2, 2));
    EXPECT_EQ(d.VelocityAt(10.0), Vec2::Zero());
  }
  EXPECT_THROW(d.PositionAt(std::nan("")), std::invalid_argument);
  d.path.clear();
  EXPECT_THROW(d.PositionAt(1.0), std::invalid_argument);
}

TEST(MotionModeTest, StringsRoundTrip) {
  for (MotionMode m : {MotionMode::kYoyo, MotionMode::kLoop, MotionMode::kOnce}) {
    EXPECT_EQ(MotionModeFromString(ToString(m)), m);
  }
  EXPECT_FALSE(MotionModeFromString("Yoyo").has_value());
  EXPECT_FALSE(MotionModeFromString("").has_value());
}

// ---------------------------------------------------------------------------------------------
// ScenarioClock
// ---------------------------------------------------------------------------------------------

Scenario MakeScenario() {
  Scenario s;
  s.name = "synthetic";
  s.start = Vec2(1, 1);
  s.goal = Vec2(9, 9);
  s.watchers = {{"w_near", Vec2(2, 2), 1.0}, {"w_far", Vec2(8, 8), 1.5}};
  DynamicObstacle free_runner = MakeObstacle(MotionMode::kYoyo);
  free_runner.name = "free";
  DynamicObstacle gated = MakeObstacle(MotionMode::kLoop);
  gated.name = "gated";
  gated.triggers = {"w_far", "w_near"};
  DynamicObstacle far_only = MakeObstacle(MotionMode::kOnce);
  far_only.name = "far_only";
  far_only.triggers = {"w_far"};
  s.dynamic_obstacles = {free_runner, gated, far_only};
  s.static_circles = {{"pillar", Vec2(5, 5), 0.5}};
  s.static_polygons = {{"box", {Vec2(6, 1), Vec2(7, 1), Vec2(7, 2), Vec2(6, 2)}}};
  return s;
}

TEST(ScenarioClockTest, UntriggeredMovesFromZeroTriggeredWaitsForFirstWatcher) {
  const Scenario s = MakeScenario();
  ScenarioClock clock(s);
  EXPECT_EQ(clock.ActivationTime(0), 0.0);
  EXPECT_EQ(clock.ActivationTime(1), kInf);
  for (double t : {0.0, 3.0, 9.5}) {
    EXPECT_EQ(clock.Position(0, t), s.dynamic_obstacles[0].PositionAt(t));
    EXPECT_EQ(clock.Position(1, t), s.dynamic_obstacles[1].path[0]);
  }
  clock.Update(0.0, Vec2(0, 0));      // 2.83 m from w_near: outside its 1 m range
  clock.Update(2.0, Vec2(2.5, 2.5));  // 0.71 m: latches w_near at t = 2
  EXPECT_TRUE(clock.IsTriggered("w_near"));
  EXPECT_FALSE(clock.IsTriggered("w_far"));
  EXPECT_EQ(clock.ActivationTime(1), 2.0);  // first of its watchers
  EXPECT_EQ(clock.ActivationTime(2), kInf);
  EXPECT_EQ(clock.Position(1, 1.9), s.dynamic_obstacles[1].path[0]);
  EXPECT_EQ(clock.Position(1, 5.0), s.dynamic_obstacles[1].PositionAt(3.0));
  EXPECT_EQ(clock.Velocity(1, 5.0), s.dynamic_obstacles[1].VelocityAt(3.0));
  EXPECT_EQ(clock.Velocity(2, 5.0), Vec2::Zero());
  // Leaving the range does not unlatch; entering again does not move the latch time.
  clock.Update(3.0, Vec2(20, 20));
  clock.Update(4.0, Vec2(2, 2));
  EXPECT_TRUE(clock.IsTriggered("w_near"));
  EXPECT_EQ(clock.LatchTime("w_near"), 2.0);
  // The second watcher of "gated" latching later does not restart it.
  clock.Update(6.0, Vec2(8, 9.5));  // exactly on the 1.5 m boundary: inside
  EXPECT_EQ(clock.LatchTime("w_far"), 6.0);
  EXPECT_EQ(clock.ActivationTime(1), 2.0);
  EXPECT_EQ(clock.ActivationTime(2), 6.0);
  EXPECT_EQ(clock.Position(2, 7.0), s.dynamic_obstacles[2].PositionAt(1.0));
}

TEST(ScenarioClockTest, RejectsMisuse) {
  Scenario s = MakeScenario();
  ScenarioClock clock(s);
  clock.Update(1.0, Vec2(0, 0));
  EXPECT_THROW(clock.Update(0.5, Vec2(0, 0)), std::invalid_argument);
  EXPECT_THROW(clock.Update(std::nan(""), Vec2(0, 0)), std::invalid_argument);
  EXPECT_THROW(clock.Update(2.0, Vec2(kInf, 0)), std::invalid_argument);
  EXPECT_THROW(clock.IsTriggered("nobody"), std::out_of_range);
  EXPECT_THROW(clock.ActivationTime(3), std::out_of_range);
  s.dynamic_obstacles[1].triggers.push_back("ghost");
  EXPECT_THROW(ScenarioClock bad(s), InputError);
}

// ---------------------------------------------------------------------------------------------
// stwp format and round trips
// ---------------------------------------------------------------------------------------------

void ExpectSameScenario(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.map, b.map);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.start_yaw, b.start_yaw);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.repeats, b.repeats);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.time_limit, b.time_limit);
  EXPECT_EQ(a.goal_tolerance, b.goal_tolerance);
  EXPECT_EQ(a.robot.radius, b.robot.radius);
  EXPECT_EQ(a.robot.v_max, b.robot.v_max);
  EXPECT_EQ(a.robot.a_max, b.robot.a_max);
  EXPECT_EQ(a.robot.omega_max, b.robot.omega_max);
  EXPECT_EQ(a.robot.alpha_max, b.robot.alpha_max);
  EXPECT_EQ(a.robot.sensing_range, b.robot.sensing_range);
  EXPECT_EQ(a.robot.holonomic, b.robot.holonomic);
  ASSERT_EQ(a.dynamic_obstacles.size(), b.dynamic_obstacles.size());
  for (std::size_t i = 0; i < a.dynamic_obstacles.size(); ++i) {
    const DynamicObstacle &x = a.dynamic_obstacles[i], &y = b.dynamic_obstacles[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.radius, y.radius);
    EXPECT_EQ(x.speed, y.speed);
    EXPECT_EQ(x.path, y.path);
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(x.triggers, y.triggers);
  }
  ASSERT_EQ(a.watchers.size(), b.watchers.size());
  for (std::size_t j = 0; j < a.watchers.size(); ++j) {
    EXPECT_EQ(a.watchers[j].name, b.watchers[j].name);
    EXPECT_EQ(a.watchers[j].pos, b.watchers[j].pos);
    EXPECT_EQ(a.watchers[j].range, b.watchers[j].range);
  }
  ASSERT_EQ(a.static_circles.size(), b.static_circles.size());
  for (std::size_t k = 0; k < a.static_circles.size(); ++k) {
    EXPECT_EQ(a.static_circles[k].name, b.static_circles[k].name);
    EXPECT_EQ(a.static_circles[k].center, b.static_circles[k].center);
    EXPECT_EQ(a.static_circles[k].radius, b.static_circles[k].radius);
  }
  ASSERT_EQ(a.static_polygons.size(), b.static_polygons.size());
  for (std::size_t k = 0; k < a.static_polygons.size(); ++k) {
    EXPECT_EQ(a.static_polygons[k].name, b.static_polygons[k].name);
    EXPECT_EQ(a.static_polygons[k].vertices, b.static_polygons[k].vertices);
  }
}

TEST(StwpFormatTest, RoundTripIsExact) {
  Scenario s = MakeScenario();
  s.map = "maps/office.yaml";
  s.seed = std::numeric_limits<std::uint64_t>::max();
  s.repeats = 7;
  s.start_yaw = 1.0 / 3.0;
  s.time_limit = 0.1 + 0.2;  // not 0.3
  s.goal_tolerance = std::nextafter(0.5, 1.0);
  s.robot.v_max = 1.2345678901234567;
  s.robot.holonomic = true;
  s.robot.sensing_range = 1e-7;
  s.dynamic_obstacles[0].path[1] = Vec2(std::sqrt(2.0), -1e-300);
  s.watchers[0].range = 3.0e10;
  const std::string path = (TempDir() / "rich.json").string();
  SaveScenario(s, path);
  const Scenario back = LoadScenario(path);
  EXPECT_EQ(back.source, path);
  ExpectSameScenario(s, back);
  // Saving what was loaded gives the same bytes.
  EXPECT_EQ(SerializeScenario(back), SerializeScenario(s));
  const std::vector<Scenario> parsed = ParseScenarios(SerializeScenario(s), "mem");
  ASSERT_EQ(parsed.size(), 1u);
  ExpectSameScenario(s, parsed[0]);
}

TEST(StwpFormatTest, MinimalFileTakesDefaults) {
  const std::string text = R"({
    "format": "stwp-scenario-1", "scene_name": "tiny",
    "robot": {"start_pos": [0, 0], "goal_pos": [1, 2, 0.5]},
    "dynamic_obstacles": {}})";
  const Scenario s = ParseScenarios(text, "tiny.json").at(0);
  const Scenario defaults;
  EXPECT_EQ(s.goal, Vec2(1, 2));
  EXPECT_EQ(s.repeats, 1);
  EXPECT_EQ(s.seed, 0u);
  EXPECT_EQ(s.time_limit, defaults.time_limit);
  EXPECT_EQ(s.goal_tolerance, defaults.goal_tolerance);
  EXPECT_EQ(s.robot.v_max, RobotParams().v_max);
  EXPECT_TRUE(s.watchers.empty());
  EXPECT_TRUE(s.static_circles.empty());
}

TEST(StwpFormatTest, SaveRejectsUnsavableScenarios) {
  const std::string path = (TempDir() / "bad.json").string();
  Scenario s = MakeScenario();
  s.dynamic_obstacles[1].name = "free";  // duplicate
  EXPECT_THROW(SaveScenario(s, path), InputError);
  s = MakeScenario();
  s.dynamic_obstacles[0].name.clear();
  try {
    SaveScenario(s, path);
    FAIL() << "empty name saved";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "dynamic_obstacles[0].name");
  }
  s = MakeScenario();
  s.static_polygons[0].name = "pillar";  // shares the static_obstacles namespace
  EXPECT_THROW(SaveScenario(s, path), InputError);
  s = MakeScenario();
  EXPECT_THROW(SaveScenario(s, (TempDir() / "no_such_dir" / "x.json").string()), InputError);
}

TEST(StwpFormatTest, ResolveMapPath) {
  Scenario s;
  s.source = "/data/scen/a.json";
  s.map = "../maps/m.yaml";
  EXPECT_EQ(ResolveMapPath(s), "/data/maps/m.yaml");
  s.map = "/abs/m.yaml";
  EXPECT_EQ(ResolveMapPath(s), "/abs/m.yaml");
  s.map = "builtin:office";
  EXPECT_EQ(ResolveMapPath(s), "builtin:office");
  s.map = "";
  EXPECT_EQ(ResolveMapPath(s), "");
}

// ---------------------------------------------------------------------------------------------
// Bad input: every malformed field is an InputError naming file, field (JSON path) and value.
// ---------------------------------------------------------------------------------------------

Json ArenaBase() {
  return Json::parse(R"({"scenarios": [{
    "scene_name": "t", "repeats": 2,
    "dynamic_obstacles": {
      "dynamic_obs_0": {"obstacle_radius": 0.3, "linear_velocity": 0.5,
                        "start_pos": [1, 1, 0], "waypoints": [[2, 0, 0], [0, 2, 0]],
                        "is_waypoint_relative": true, "mode": "yoyo",
                        "triggers": ["watcher_0"]}},
    "static_obstacles": {
      "static_obs_0": {"shape": "circle", "x": 5, "y": 5, "radius": 1},
      "poly": {"shape": "polygon", "vertices": [[0, 5], [1, 5], [0, 6]]}},
    "robot": {"start_pos": [0, 0, 0], "goal_pos": [8, 8, 0]},
    "watchers": {"watcher_0": {"pos": [1, 1], "range": 2}}}]})");
}

Json StwpBase() {
  Json j = ArenaBase()["scenarios"][0];
  Json out;
  out["format"] = "stwp-scenario-1";
  for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = it.value();
  out["seed"] = 5;
  out["time_limit"] = 60;
  out["goal_tolerance"] = 0.5;
  out["map"] = "m.yaml";
  out["robot"]["v_max"] = 1.0;
  return out;
}

struct BadCase {
  const char* pointer;  // JSON pointer of the field to change
  const char* value;    // new value as JSON text; nullptr = remove the field
  const char* field;    // expected InputError::field()
  const char* reason;   // expected substring of what()
};

std::string Modified(Json doc, const BadCase& c) {
  const Json::json_pointer ptr(c.pointer);
  if (c.value == nullptr) {
    doc[ptr.parent_pointer()].erase(ptr.back());
  } else {
    doc[ptr] = Json::parse(c.value);
  }
  return doc.dump();
}

void ExpectBad(const Json& doc, const BadCase& c, const ScenarioLoadOptions& options = {}) {
  const std::string text = Modified(doc, c);
  try {
    ParseScenarios(text, "bad.json", options);
    ADD_FAILURE() << c.pointer << " = " << (c.value ? c.value : "<removed>") << " accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.reason), std::string::npos) << e.what();
    if (c.value != nullptr && std::string(c.value).size() < 40) {
      EXPECT_NE(std::string(e.what()).find(Json::parse(c.value).dump()), std::string::npos)
          << "value not named: " << e.what();
    }
  }
}

TEST(ScenarioInputTest, BaseDocumentsAreValid) {
  const Scenario a = ParseScenarios(ArenaBase().dump(), "a.json").at(0);
  EXPECT_EQ(a.dynamic_obstacles[0].path, (std::vector<Vec2>{Vec2(1, 1), Vec2(3, 1), Vec2(1, 3)}));
  EXPECT_EQ(a.static_polygons.size(), 1u);
  const Scenario b = ParseScenarios(StwpBase().dump(), "b.json").at(0);
  EXPECT_EQ(b.seed, 5u);
  EXPECT_EQ(b.map, "m.yaml");
}

TEST(ScenarioInputTest, ArenaFieldErrors) {
  const std::string o = "/scenarios/0/dynamic_obstacles/dynamic_obs_0";
  const std::string of = "scenarios[0].dynamic_obstacles.dynamic_obs_0";
  struct Row {
    std::string pointer;
    const char* value;
    std::string field;
    const char* reason;
  };
  const std::vector<Row> rows = {
      // missing
      {o + "/obstacle_radius", nullptr, of + ".obstacle_radius", "missing"},
      {o + "/linear_velocity", nullptr, of + ".linear_velocity", "missing"},
      {o + "/start_pos", nullptr, of + ".start_pos", "missing"},
      {o + "/waypoints", nullptr, of + ".waypoints", "missing"},
      {o + "/mode", nullptr, of + ".mode", "missing"},
      {o + "/is_waypoint_relative", nullptr, of + ".is_waypoint_relative", "missing"},
      {"/scenarios/0/scene_name", nullptr, "scenarios[0].scene_name", "missing"},
      {"/scenarios/0/robot", nullptr, "scenarios[0].robot", "missing"},
      {"/scenarios/0/robot/goal_pos", nullptr, "scenarios[0].robot.goal_pos", "missing"},
      {"/scenarios/0/dynamic_obstacles", nullptr, "scenarios[0].dynamic_obstacles", "missing"},
      {"/scenarios/0/watchers/watcher_0/range", nullptr, "scenarios[0].watchers.watcher_0.range",
       "missing"},
      {"/scenarios/0/static_obstacles/static_obs_0/radius", nullptr,
       "scenarios[0].static_obstacles.static_obs_0.radius", "missing"},
      {"/scenarios/0/static_obstacles/poly/vertices", nullptr,
       "scenarios[0].static_obstacles.poly.vertices", "missing"},
      {"/scenarios/0/static_obstacles/poly/shape", nullptr,
       "scenarios[0].static_obstacles.poly.shape", "missing"},
      // mistyped
      {o + "/obstacle_radius", "\"nan\"", of + ".obstacle_radius", "must be a number"},
      {o + "/linear_velocity", "\"0.3\"", of + ".linear_velocity", "must be a number"},
      {o + "/linear_velocity", "null", of + ".linear_velocity", "must be a number"},
      {o + "/linear_velocity", "true", of + ".linear_velocity", "must be a number"},
      {o + "/start_pos", "\"1,1\"", of + ".start_pos", "must be a JSON array"},
      {o + "/start_pos", "[1]", of + ".start_pos", "2 or 3 numbers"},
      {o + "/start_pos", "[1, 2, 3, 4]", of + ".start_pos", "2 or 3 numbers"},
      {o + "/start_pos/1", "\"inf\"", of + ".start_pos[1]", "must be a number"},
      {o + "/waypoints/1/0", "\"a\"", of + ".waypoints[1][0]", "must be a number"},
      {o + "/waypoints/0", "{}", of + ".waypoints[0]", "must be a JSON array"},
      {o + "/is_waypoint_relative", "\"true\"", of + ".is_waypoint_relative", "true or false"},
      {o + "/mode", "3", of + ".mode", "must be a string"},
      {o + "/triggers", "\"watcher_0\"", of + ".triggers", "must be a JSON array"},
      {o + "/triggers/0", "0", of + ".triggers[0]", "must be a string"},
      {"/scenarios/0/repeats", "1.5", "scenarios[0].repeats", "must be an integer"},
      {"/scenarios/0/repeats", "\"15\"", "scenarios[0].repeats", "must be an integer"},
      // repeats <= 0 disables a scenario (arena-rosnav's rule): none left is an error
      {"/scenarios/0/repeats", "0", "scenarios[0].repeats", "every scenario of the file is disabled"},
      {"/scenarios/0/repeats", "-3", "scenarios[0].repeats", "every scenario of the file is disabled"},
      {"/scenarios/0/dynamic_obstacles", "[]", "scenarios[0].dynamic_obstacles",
       "must be a JSON object"},
      {"/scenarios/0/robot", "null", "scenarios[0].robot", "must be a JSON object"},
      {"/scenarios/0/robot/start_pos/2", "\"0\"", "scenarios[0].robot.start_pos[2]",
       "must be a number"},
      {"/scenarios/0/watchers/watcher_0/range", "true", "scenarios[0].watchers.watcher_0.range",
       "must be a number"},
      {"/scenarios/0/watchers/watcher_0/pos", "[1, 2, 3]", "scenarios[0].watchers.watcher_0.pos",
       "2 numbers"},
      {"/scenarios/0/static_obstacles/static_obs_0/x", "\"5\"",
       "scenarios[0].static_obstacles.static_obs_0.x", "must be a number"},
      {"/scenarios/0/scene_name", "7", "scenarios[0].scene_name", "must be a string"},
      {"/scenarios/0", "[]", "scenarios[0]", "must be a JSON object"},
      {"/scenarios", "{}", "scenarios", "must be a JSON array"},
      {"/scenarios", "[]", "scenarios", "no scenario"},
      // out of range
      {o + "/obstacle_radius", "0", of + ".obstacle_radius", "> 0"},
      {o + "/obstacle_radius", "-0.3", of + ".obstacle_radius", "> 0"},
      {o + "/linear_velocity", "0", of + ".linear_velocity", "> 0"},
      {o + "/linear_velocity", "-1", of + ".linear_velocity", "> 0"},
      {"/scenarios/0/watchers/watcher_0/range", "0", "scenarios[0].watchers.watcher_0.range",
       "> 0"},
      {"/scenarios/0/watchers/watcher_0/range", "-2", "scenarios[0].watchers.watcher_0.range",
       "> 0"},
      {"/scenarios/0/static_obstacles/static_obs_0/radius", "0",
       "scenarios[0].static_obstacles.static_obs_0.radius", "> 0"},
      {o + "/triggers/0", "\"watcher_9\"", of + ".triggers[0]", "names no watcher"},
      {o + "/waypoints", "[]", of + ".waypoints", "at least one waypoint"},
      {o + "/mode", "\"pingpong\"", of + ".mode", "unknown mode"},
      {"/scenarios/0/static_obstacles/static_obs_0/shape", "\"square\"",
       "scenarios[0].static_obstacles.static_obs_0.shape", "unknown shape"},
      {"/scenarios/0/static_obstacles/poly/vertices", "[[0, 0], [1, 1]]",
       "scenarios[0].static_obstacles.poly.vertices", "at least 3 vertices"},
      {"/scenarios/0/static_obstacles/poly/vertices", "[[0, 0], [1, 1], [2, 2]]",
       "scenarios[0].static_obstacles.poly.vertices", "zero area"},
      {"/scenarios/0/static_obstacles/poly/vertices/1", "[1]",
       "scenarios[0].static_obstacles.poly.vertices[1]", "2 numbers"},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.pointer);
    ExpectBad(ArenaBase(), BadCase{r.pointer.c_str(), r.value, r.field.c_str(), r.reason});
  }
}

// A relative waypoint whose sum with start_pos overflows is the waypoint's error, not a later
// structure check's.
TEST(ScenarioInputTest, ArenaRelativeWaypointOverflowNamesTheWaypoint) {
  Json base = ArenaBase();
  base["scenarios"][0]["dynamic_obstacles"]["dynamic_obs_0"]["start_pos"] =
      Json::parse("[1.7e308, 1, 0]");
  const std::string of = "scenarios[0].dynamic_obstacles.dynamic_obs_0";
  ExpectBad(base, BadCase{"/scenarios/0/dynamic_obstacles/dynamic_obs_0/waypoints/0",
                          "[1.7e308, 0, 0]", (of + ".waypoints[0]").c_str(), "not a finite point"});
}

// Unknown keys of an arena file, including stwp-only ones: one warning each by default, an
// error in strict mode. The rest of the scenario loads unchanged.
TEST(ScenarioInputTest, ArenaUnknownFieldsWarnByDefaultAndFailWhenStrict) {
  struct Row {
    std::string pointer;
    const char* value;
    std::string field;
  };
  const std::vector<Row> rows = {
      {"/scenarios/0/dynamic_obstacles/dynamic_obs_0/colour", "\"red\"",
       "scenarios[0].dynamic_obstacles.dynamic_obs_0.colour"},
      {"/scenarios/0/seed", "3", "scenarios[0].seed"},
      {"/scenarios/0/robot/v_max", "1.0", "scenarios[0].robot.v_max"},
      {"/scenarios/0/watchers/watcher_0/z", "1", "scenarios[0].watchers.watcher_0.z"},
      {"/scenarios/0/static_obstacles/static_obs_0/vertices", "[]",
       "scenarios[0].static_obstacles.static_obs_0.vertices"},
      {"/version", "1", "version"},
  };
  const Scenario plain = ParseScenarios(ArenaBase().dump(), "bad.json").at(0);
  for (const Row& r : rows) {
    SCOPED_TRACE(r.pointer);
    const BadCase c{r.pointer.c_str(), r.value, r.field.c_str(), "unknown field"};
    ScenarioLoadOptions strict;
    strict.strict = true;
    ExpectBad(ArenaBase(), c, strict);
    const ScenarioFile f = ParseScenarioFile(Modified(ArenaBase(), c), "bad.json");
    ASSERT_EQ(f.warnings.size(), 1u);
    EXPECT_EQ(f.warnings[0].file, "bad.json");
    EXPECT_EQ(f.warnings[0].field, r.field);
    EXPECT_EQ(f.warnings[0].value, Json::parse(r.value).dump());
    EXPECT_NE(f.warnings[0].message.find("unknown field"), std::string::npos);
    ASSERT_EQ(f.scenarios.size(), 1u);
    EXPECT_EQ(f.scenarios[0].dynamic_obstacles[0].path, plain.dynamic_obstacles[0].path);
    EXPECT_EQ(f.scenarios[0].watchers.size(), plain.watchers.size());
    EXPECT_EQ(f.scenarios[0].start, plain.start);
  }
}

TEST(ScenarioInputTest, ArenaRepeatsZeroIsAnErrorInStrictMode) {
  ScenarioLoadOptions strict;
  strict.strict = true;
  ExpectBad(ArenaBase(), BadCase{"/scenarios/0/repeats", "0", "scenarios[0].repeats",
                                 "disables the scenario"},
            strict);
}

TEST(ScenarioInputTest, StwpFieldErrors) {
  const BadCase rows[] = {
      {"/format", "\"stwp-scenario-9\"", "format", "unknown format"},
      {"/format", "1", "format", "must be a string"},
      {"/seed", "-1", "seed", ">= 0"},
      {"/seed", "1.5", "seed", "non-negative integer"},
      {"/seed", "\"5\"", "seed", "non-negative integer"},
      {"/time_limit", "0", "time_limit", "> 0"},
      {"/time_limit", "\"nan\"", "time_limit", "must be a number"},
      {"/goal_tolerance", "-1", "goal_tolerance", "> 0"},
      {"/map", "3", "map", "must be a string"},
      {"/robot/v_max", "0", "robot.v_max", "> 0"},
      {"/robot/radius", "-0.3", "robot.radius", "> 0"},
      {"/robot/holonomic", "\"yes\"", "robot.holonomic", "true or false"},
      {"/robot/wheelbase", "0.5", "robot.wheelbase", "unknown field"},
      {"/scenarios", "[]", "scenarios", "unknown field"},
      {"/dynamic_obstacles/dynamic_obs_0/obstacle_radius", "0",
       "dynamic_obstacles.dynamic_obs_0.obstacle_radius", "> 0"},
      {"/dynamic_obstacles/dynamic_obs_0/triggers/0", "\"ghost\"",
       "dynamic_obstacles.dynamic_obs_0.triggers[0]", "names no watcher"},
  };
  for (const BadCase& c : rows) {
    SCOPED_TRACE(c.pointer);
    ExpectBad(StwpBase(), c);
  }
}

InputError ParseError(const std::string& text) {
  try {
    ParseScenarios(text, "raw.json");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 200);
  return InputError("", "", "", "");
}

TEST(ScenarioInputTest, MalformedJsonText) {
  const std::string good = ArenaBase().dump();
  EXPECT_EQ(ParseError(good.substr(0, good.size() / 2)).field(), "<json>");  // truncated
  EXPECT_EQ(ParseError("").field(), "<json>");
  EXPECT_EQ(ParseError("not json").field(), "<json>");
  // JSON has no NaN / Infinity literals, and overflowing numbers are not infinity.
  std::string nan_text = good;
  nan_text.replace(nan_text.find("0.3"), 3, "NaN");
  EXPECT_EQ(ParseError(nan_text).field(), "<json>");
  std::string inf_text = good;
  inf_text.replace(inf_text.find("0.3"), 3, "1e999");
  EXPECT_EQ(ParseError(inf_text).field(), "<json>");
  std::string neg_inf = good;
  neg_inf.replace(neg_inf.find("0.3"), 3, "-Infinity");
  EXPECT_EQ(ParseError(neg_inf).field(), "<json>");
  EXPECT_EQ(ParseError("[1, 2]").field(), "<root>");
  EXPECT_EQ(ParseError("{\"foo\": 1}").field(), "<root>");
}

TEST(ScenarioInputTest, DuplicateKeysAreRejected) {
  std::string text = ArenaBase().dump();
  const std::string obs = "\"dynamic_obs_0\":";
  const std::size_t at = text.find(obs);
  const std::size_t end = text.find("},\"static_obstacles\"");
  ASSERT_NE(end, std::string::npos);
  const std::string entry = text.substr(at, end - at);  // "dynamic_obs_0":{...}
  text.insert(end, "," + entry);
  const InputError e = ParseError(text);
  EXPECT_EQ(e.field(), "scenarios[0].dynamic_obstacles.dynamic_obs_0");
  EXPECT_NE(std::string(e.what()).find("duplicate"), std::string::npos);
  // Inside an array element, the index is named.
  const InputError e2 = ParseError(
      R"({"scenarios": [{"scene_name": "a"}, {"scene_name": "b", "repeats": 1, "repeats": 2}]})");
  EXPECT_EQ(e2.field(), "scenarios[1].repeats");
}

TEST(ScenarioInputTest, EmptyNamesAreRejected) {
  Json doc = ArenaBase();
  doc["scenarios"][0]["watchers"][""] = Json{{"pos", {0, 0}}, {"range", 1}};
  EXPECT_EQ(ParseError(doc.dump()).field(), "scenarios[0].watchers.");
}

TEST(ScenarioInputTest, FileErrors) {
  try {
    LoadScenario("/nonexistent/dir/s.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/dir/s.json");
    EXPECT_EQ(e.field(), "<file>");
  }
  EXPECT_THROW(LoadScenario(TempDir().string()), InputError);  // a directory
  const std::string path = (TempDir() / "truncated.json").string();
  {
    std::ofstream out(path);
    out << R"({"scenarios": [{"scene_name": "x", "robot": {"start_pos": [0,)";
  }
  try {
    LoadScenario(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "<json>");
  }
}

// ---------------------------------------------------------------------------------------------
// Validation against a map, and rasterising static obstacles
// ---------------------------------------------------------------------------------------------

OccupancyGrid TenByTen() {
  OccupancyGrid g(100, 100, 0.1, Vec2(0, 0));
  for (int iy = 0; iy < 100; ++iy) g.set(95, iy, Cell::kOccupied);  // wall at x = 9.5
  g.set(10, 50, Cell::kUnknown);                                    // unknown cell at (1.05, 5.05)
  return g;
}

std::string ValidationField(const Scenario& s, const OccupancyGrid& map) {
  try {
    ValidateScenario(s, map);
  } catch (const InputError& e) {
    return e.field();
  }
  return "";
}

TEST(ValidateScenarioTest, StartAndGoalMustBeInsideAndFree) {
  const OccupancyGrid map = TenByTen();
  Scenario s = MakeScenario();
  s.source = "v.json";
  EXPECT_EQ(ValidationField(s, map), "");
  s.start = Vec2(-0.5, 3);
  EXPECT_EQ(ValidationField(s, map), "robot.start_pos");
  s.start = Vec2(1, 10.01);
  EXPECT_EQ(ValidationField(s, map), "robot.start_pos");
  s.start = Vec2(1.05, 5.05);  // unknown counts as blocked
  EXPECT_EQ(ValidationField(s, map), "robot.start_pos");
  s.start = Vec2(5.2, 5.1);  // inside the scenario's static circle "pillar"
  EXPECT_EQ(ValidationField(s, map), "robot.start_pos");
  s.start = Vec2(1, 1);
  s.goal = Vec2(9.55, 3);  // the wall column
  EXPECT_EQ(ValidationField(s, map), "robot.goal_pos");
  s.goal = Vec2(6.5, 1.5);  // inside polygon "box"
  EXPECT_EQ(ValidationField(s, map), "robot.goal_pos");
  s.goal = Vec2(50, 50);
  try {
    ValidateScenario(s, map);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "v.json");
    EXPECT_NE(std::string(e.what()).find("[50, 50]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside"), std::string::npos) << e.what();
  }
  s.goal = Vec2(9, 9);
  EXPECT_EQ(ValidationField(s, OccupancyGrid()), "map");
}

TEST(ValidateScenarioTest, StructuralErrorsOfProgrammaticScenarios) {
  const OccupancyGrid map = TenByTen();
  struct Mutation {
    std::function<void(Scenario*)> apply;
    const char* field;
  };
  const std::vector<Mutation> cases = {
      {[](Scenario* s) { s->dynamic_obstacles[1].radius = 0.0; },
       "dynamic_obstacles.gated.obstacle_radius"},
      {[](Scenario* s) { s->dynamic_obstacles[1].speed = std::nan(""); },
       "dynamic_obstacles.gated.linear_velocity"},
      {[](Scenario* s) { s->dynamic_obstacles[0].path.resize(1); },
       "dynamic_obstacles.free.waypoints"},
      {[](Scenario* s) { s->dynamic_obstacles[0].path[1].x() = kInf; },
       "dynamic_obstacles.free.path[1]"},
      {[](Scenario* s) { s->dynamic_obstacles[2].triggers = {"nobody"}; },
       "dynamic_obstacles.far_only.triggers[0]"},
      {[](Scenario* s) { s->watchers[1].range = -1.0; }, "watchers.w_far.range"},
      {[](Scenario* s) { s->watchers[1].name = "w_near"; }, "watchers.w_near"},
      {[](Scenario* s) { s->static_circles[0].radius = 0.0; }, "static_obstacles.pillar.radius"},
      {[](Scenario* s) { s->static_polygons[0].vertices.resize(2); },
       "static_obstacles.box.vertices"},
      {[](Scenario* s) { s->start.x() = std::nan(""); }, "robot.start_pos"},
      {[](Scenario* s) { s->time_limit = 0.0; }, "time_limit"},
      {[](Scenario* s) { s->goal_tolerance = -1.0; }, "goal_tolerance"},
      {[](Scenario* s) { s->repeats = 0; }, "repeats"},
      {[](Scenario* s) { s->robot.a_max = 0.0; }, "robot"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Scenario s = MakeScenario();
    cases[i].apply(&s);
    EXPECT_EQ(ValidationField(s, map), cases[i].field) << "case " << i;
    EXPECT_THROW(ValidateScenarioStructure(s), InputError) << "case " << i;
  }
}

TEST(ApplyStaticObstaclesTest, MarksCirclesAndPolygons) {
  OccupancyGrid g(100, 100, 0.1, Vec2(0, 0));
  const Scenario s = MakeScenario();
  ApplyStaticObstacles(s, &g);
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(5, 5)));
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(5.3, 5.3)));     // 0.42 m from the centre
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(5.45, 5.45)));  // 0.64 m
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(6.5, 1.5)));
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(7.5, 1.5)));
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(1, 1)));
  EXPECT_THROW(ApplyStaticObstacles(s, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace stwp
