// The ROS-free half of stwp_ros_waypoints (experiments/ros_waypoints/node_core.hpp): message
// conversion, the marker obstacle tracker and WaypointNodeCore, without any ROS installed.
#include "node_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "stwp/sim/office_map.hpp"

namespace stwp::ros_bridge {
namespace {

GridMessage Strip(const std::vector<std::int8_t>& values) {
  GridMessage m;
  m.width = static_cast<int>(values.size());
  m.height = 1;
  m.resolution = 0.5;
  m.origin = Vec2(-1.0, 2.0);
  m.data = values;
  return m;
}

std::string ErrorField(const GridMessage& m) {
  try {
    ToOccupancyGrid(m, {}, "map.topic");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "map.topic");
    return e.field();
  }
  return "<no error>";
}

TEST(RosGridConversion, MapSaverThresholds) {
  const OccupancyGrid g = ToOccupancyGrid(Strip({0, 25, 26, 64, 65, 100, -1}));
  ASSERT_EQ(g.width(), 7);
  const std::vector<Cell> expected = {Cell::kFree,     Cell::kFree,     Cell::kUnknown,
                                      Cell::kUnknown,  Cell::kOccupied, Cell::kOccupied,
                                      Cell::kUnknown};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(g.at(i, 0), expected[i]) << "cell " << i;
  EXPECT_DOUBLE_EQ(g.resolution(), 0.5);
  EXPECT_EQ(g.origin(), Vec2(-1.0, 2.0));
  // Custom thresholds move the boundaries.
  GridThresholds strict;
  strict.occupied_threshold = 26;
  strict.free_threshold = 0;
  const OccupancyGrid s = ToOccupancyGrid(Strip({0, 25, 26}), strict);
  EXPECT_EQ(s.at(0, 0), Cell::kFree);
  EXPECT_EQ(s.at(1, 0), Cell::kUnknown);
  EXPECT_EQ(s.at(2, 0), Cell::kOccupied);
}

TEST(RosGridConversion, RowZeroIsTheBottomRow) {
  GridMessage m;
  m.width = 2;
  m.height = 2;
  m.resolution = 1.0;
  m.data = {100, 0, 0, 0};  // only cell (0, 0), at the origin corner, is occupied
  const OccupancyGrid g = ToOccupancyGrid(m);
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(0.5, 0.5)));
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(0.5, 1.5)));
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(1.5, 0.5)));
}

TEST(RosGridConversion, OfficeMapRoundTrips) {
  const OccupancyGrid office = MakeOfficeMap();
  const GridMessage m = ToGridMessage(office);
  EXPECT_EQ(m.data.size(), office.cells().size());
  const OccupancyGrid back = ToOccupancyGrid(m);
  EXPECT_EQ(back.cells(), office.cells());
  EXPECT_EQ(back.width(), office.width());
  EXPECT_EQ(back.origin(), office.origin());
}

TEST(RosGridConversion, BadMessagesNameTheField) {
  GridMessage m = Strip({0, 0, 0});
  m.data.pop_back();
  EXPECT_EQ(ErrorField(m), "data");
  m = Strip({0, 101, 0});
  EXPECT_EQ(ErrorField(m), "data[1]");
  m = Strip({0, -2});
  EXPECT_EQ(ErrorField(m), "data[1]");
  m = Strip({0});
  m.resolution = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorField(m), "info.resolution");
  m = Strip({0});
  m.origin_yaw = 0.3;
  EXPECT_EQ(ErrorField(m), "info.origin.orientation");
  m = Strip({0});
  m.origin.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorField(m), "info.origin.position");
  m = Strip({});
  EXPECT_EQ(ErrorField(m), "info.width");
}

TEST(RosGridConversion, FloatResolutionReadsBackAsWritten) {
  for (const double r : {0.05, 0.1, 0.025, 0.3333333}) {
    EXPECT_NE(static_cast<double>(static_cast<float>(r)), r);
    EXPECT_EQ(ResolutionFromFloat(static_cast<float>(r)), r);
  }
  EXPECT_EQ(ResolutionFromFloat(0.5f), 0.5);
}

TEST(RosGridConversion, YawFromQuaternion) {
  for (const double yaw : {0.0, 1.0, -2.5, 3.0}) {
    EXPECT_NEAR(YawFromQuaternion(0, 0, std::sin(yaw / 2), std::cos(yaw / 2), "q"), yaw, 1e-12);
    // Not normalised: same heading.
    EXPECT_NEAR(YawFromQuaternion(0, 0, 3 * std::sin(yaw / 2), 3 * std::cos(yaw / 2), "q"), yaw,
                1e-12);
  }
  EXPECT_THROW(YawFromQuaternion(0, 0, 0, 0, "odom"), InputError);
  EXPECT_THROW(YawFromQuaternion(0, 0, std::nan(""), 1, "odom"), InputError);
}

MarkerObservation Marker(const std::string& ns, int id, Vec2 p, double stamp, int type = 3) {
  MarkerObservation m;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.position = p;
  m.stamp = stamp;
  m.scale_x = 0.8;
  m.scale_y = 0.6;
  return m;
}

TEST(RosObstacleTracker, VelocityFromSuccessivePosesAndStableIds) {
  ObstacleTracker tracker;
  tracker.Update("/obstacles", {Marker("peds", 7, Vec2(1, 1), 10.0), Marker("peds", 3, Vec2(0, 0), 10.0)});
  std::vector<Obstacle> now = tracker.Current(10.0);
  ASSERT_EQ(now.size(), 2u);
  // Ids in order of first appearance, velocities zero until a second pose.
  EXPECT_EQ(now[0].id, 0);
  EXPECT_EQ(now[0].position, Vec2(1, 1));
  EXPECT_EQ(now[0].velocity, Vec2::Zero());
  EXPECT_DOUBLE_EQ(now[0].radius, 0.4);  // half the larger scale
  tracker.Update("/obstacles", {Marker("peds", 3, Vec2(0.05, -0.1), 10.1),
                                Marker("peds", 7, Vec2(1.2, 1.0), 10.2)});
  now = tracker.Current(10.2);
  ASSERT_EQ(now.size(), 2u);
  EXPECT_NEAR(now[0].velocity.x(), 1.0, 1e-9);  // id 0 = ("peds", 7): 0.2 m in 0.2 s
  EXPECT_NEAR(now[0].velocity.y(), 0.0, 1e-9);
  EXPECT_EQ(now[1].id, 1);
  EXPECT_NEAR(now[1].velocity.x(), 0.5, 1e-9);
  EXPECT_NEAR(now[1].velocity.y(), -1.0, 1e-9);
  // The same ns and id from another topic is another obstacle.
  tracker.Update("/other", {Marker("peds", 7, Vec2(5, 5), 10.2)});
  EXPECT_EQ(tracker.Current(10.2).size(), 3u);
  // An older pose does not move the obstacle back.
  tracker.Update("/obstacles", {Marker("peds", 7, Vec2(9, 9), 10.0)});
  EXPECT_EQ(tracker.Current(10.2)[0].position, Vec2(1.2, 1.0));
}

TEST(RosObstacleTracker, DeleteStaleAndIgnoredMarkers) {
  ObstacleTracker tracker;
  tracker.Update("/o", {Marker("a", 1, Vec2(0, 0), 1.0), Marker("a", 2, Vec2(1, 0), 1.0),
                        Marker("a", 3, Vec2(2, 0), 1.0, /*CUBE*/ 1)});
  EXPECT_EQ(tracker.ignored_markers(), 1);
  EXPECT_EQ(tracker.Current(1.0).size(), 2u);
  MarkerObservation del = Marker("a", 1, Vec2(0, 0), 1.1);
  del.action = 2;
  tracker.Update("/o", {del});
  ASSERT_EQ(tracker.Current(1.1).size(), 1u);
  EXPECT_EQ(tracker.Current(1.1)[0].position, Vec2(1, 0));
  // Not seen for longer than stale_after_s (1 s): gone.
  EXPECT_TRUE(tracker.Current(2.5).empty());
  MarkerObservation nan = Marker("a", 4, Vec2(std::nan(""), 0), 1.0);
  tracker.Update("/o", {nan});
  EXPECT_EQ(tracker.ignored_markers(), 2);
  MarkerObservation all;
  all.action = 3;
  tracker.Update("/o", {Marker("b", 1, Vec2(0, 0), 3.0), all});
  EXPECT_TRUE(tracker.Current(3.0).empty());
}

TEST(RosObstacleTracker, PredictionsAreConstantVelocity) {
  Obstacle o;
  o.position = Vec2(1, 2);
  o.velocity = Vec2(0.5, 0);
  const auto lines = PredictObstacles({o}, 2.0, 0.5);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 5u);
  EXPECT_EQ(lines[0].back(), Vec2(2, 2));
}

TEST(WaypointNodeCore, RejectsBadOptions) {
  WaypointNodeOptions o;
  o.generator = "rrt";
  EXPECT_THROW(WaypointNodeCore{o}, InputError);
  o = {};
  o.rate_hz = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("rate_hz"), std::string::npos) << error;
  o = {};
  o.thresholds.free_threshold = 80;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("free_threshold"), std::string::npos) << error;
}

experiments::OptionValue Text(const std::string& t) {
  experiments::OptionValue v;
  v.text = t;
  return v;
}

std::string SetError(const std::vector<NamedValue>& values, experiments::PlannerSettings* s) {
  try {
    SetPlannerOptions(values, "~", s);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "~");
    return e.what();
  }
  return "";
}

TEST(WaypointNodeCore, EveryModuleOptionByName) {
  const std::vector<std::string> names = PlannerOptionNames();
  EXPECT_GT(names.size(), 250u) << "every module of every generator";
  for (const char* n : {"backend", "st_wp.ceres.max_iterations", "st_wp.frontend.graph.horizon",
                        "sub_wp.spacing", "sh_wp.planning_budget_s", "cadrl.lookahead_time"})
    EXPECT_TRUE(std::binary_search(names.begin(), names.end(), std::string(n))) << n;

  experiments::PlannerSettings s;
  experiments::OptionValue points;
  points.is_list = true;
  points.items = {"1:0", "-1:2"};
  SetPlannerOptions({{"st_wp.ceres.max_iterations", Text("17")},
                     {"sub_wp.spacing", Text("2.5")},
                     {"backend", Text("ipopt")},
                     {"st_wp.frontend.graph.frame_points", points}},
                    "~", &s);
  EXPECT_EQ(s.st_wp.ceres.max_iterations, 17);
  EXPECT_EQ(s.sub_wp.spacing, 2.5);
  EXPECT_EQ(s.backend, "ipopt");
  ASSERT_EQ(s.st_wp.frontend.graph.frame_points.size(), 2u);
  EXPECT_EQ(s.st_wp.frontend.graph.frame_points[1], Vec2(-1.0, 2.0));
  // The node's generator is built from them.
  WaypointNodeOptions o;
  o.planner = s;
  o.generator = "sub-wp";
  EXPECT_NO_THROW(WaypointNodeCore{o});

  // Typos, malformed and rejected values are named; the settings stay as they were.
  const experiments::PlannerSettings before = s;
  const std::string typo = SetError({{"st_wp.ceres.max_iteration", Text("3")}}, &s);
  EXPECT_NE(typo.find("st_wp.ceres.max_iteration"), std::string::npos) << typo;
  EXPECT_NE(typo.find("nearest known: st_wp.ceres.max_iterations"), std::string::npos) << typo;
  EXPECT_NE(SetError({{"sub_wp.spacing", Text("wide")}}, &s).find("not a number"),
            std::string::npos);
  const std::string rejected = SetError({{"sub_wp.spacing", Text("-1")}}, &s);
  EXPECT_NE(rejected.find("sub_wp.spacing"), std::string::npos) << rejected;
  EXPECT_NE(rejected.find("rejected"), std::string::npos) << rejected;
  EXPECT_EQ(s.sub_wp.spacing, before.sub_wp.spacing);
  EXPECT_EQ(s.st_wp.ceres.max_iterations, before.st_wp.ceres.max_iterations);
}

RobotState At(const Vec2& p) {
  RobotState s;
  s.position = p;
  return s;
}

TEST(WaypointNodeCore, WaitsForEveryInputThenPlans) {
  WaypointNodeOptions o;
  o.generator = "goal-only";
  WaypointNodeCore core(o);
  EXPECT_EQ(core.Step().status, NodeStatus::kWaitingForMap);
  core.SetMap(ToGridMessage(MakeOfficeMap()));
  EXPECT_EQ(core.Step().status, NodeStatus::kWaitingForOdometry);
  core.SetOdometry(At(OfficeStart()), 100.0);
  EXPECT_EQ(core.Step().status, NodeStatus::kWaitingForGoal);
  core.SetGoal(OfficeGoal());
  const NodeStep first = core.Step();
  ASSERT_EQ(first.status, NodeStatus::kPlanned) << first.message;
  EXPECT_TRUE(first.reset);
  EXPECT_EQ(first.report.subgoal, OfficeGoal());
  EXPECT_DOUBLE_EQ(first.query_time, 0.0);
  core.SetOdometry(At(OfficeStart() + Vec2(0.1, 0)), 100.5);
  core.SetGoal(OfficeGoal());  // the same goal again: the episode goes on
  const NodeStep second = core.Step();
  EXPECT_FALSE(second.reset);
  EXPECT_DOUBLE_EQ(second.query_time, 0.5);
  EXPECT_EQ(core.stats().calls, 2);
  EXPECT_EQ(core.stats().resets, 1);
}

TEST(WaypointNodeCore, GoalInAWallIsReportedNotPlanned) {
  WaypointNodeOptions o;
  o.generator = "sh-wp";
  WaypointNodeCore core(o);
  core.SetMap(MakeOfficeMap());
  core.SetOdometry(At(OfficeStart()), 0.0);
  core.SetGoal(Vec2(-5.0, -5.0));  // outside the map
  const NodeStep s = core.Step();
  EXPECT_EQ(s.status, NodeStatus::kInvalidGoal);
  EXPECT_NE(s.message.find("goal"), std::string::npos);
  EXPECT_EQ(core.Step().status, NodeStatus::kInvalidGoal);
  core.SetGoal(OfficeGoal());
  EXPECT_EQ(core.Step().status, NodeStatus::kPlanned);
}

// The core gives the generator exactly what the simulator would: the same calls on the same
// map produce the same subgoals as the generator driven directly, and obstacles beyond the
// sensing range are not passed on.
TEST(WaypointNodeCore, MatchesTheGeneratorDrivenDirectly) {
  for (const std::string name : {"sh-wp", "st-wp"}) {
    WaypointNodeOptions o;
    o.generator = name;
    WaypointNodeCore core(o);
    core.SetMap(ToGridMessage(MakeOfficeMap()));
    const auto direct = experiments::MakeGenerator(name, o.planner, o.Robot());
    const auto map = StaticMap::Build(MakeOfficeMap(), o.robot_radius);
    core.SetGoal(OfficeGoal());
    Obstacle near, far;
    near.id = 0;
    near.position = OfficeStart() + Vec2(1.5, 0.5);
    near.velocity = Vec2(-0.3, 0);
    far.id = 1;
    far.position = OfficeStart() + Vec2(8, 0);
    for (int k = 0; k < 6; ++k) {
      const RobotState robot = At(OfficeStart() + Vec2(0.1 * k, 0.05 * k));
      core.SetOdometry(robot, 50.0 + 0.1 * k);
      core.SetObstacles({near, far});
      const NodeStep s = core.Step();
      ASSERT_EQ(s.status, NodeStatus::kPlanned) << name << ": " << s.message;
      ASSERT_EQ(s.obstacles.size(), 1u);
      EXPECT_EQ(s.obstacles[0].id, 0);
      if (k == 0) direct->Reset(map, robot.position, OfficeGoal());
      WaypointQuery q;
      q.time = 0.1 * k;
      q.robot = robot;
      q.obstacles = {near};
      const WaypointReport r = direct->Update(q);
      EXPECT_NEAR((r.subgoal - s.report.subgoal).norm(), 0.0, 1e-9) << name << " step " << k;
      EXPECT_FALSE(core.map()->inflated.IsBlockedWorld(s.report.subgoal)) << name;
      EXPECT_FALSE(s.global_path.empty()) << name;
    }
    if (name == "st-wp") {
      EXPECT_EQ(core.Step().landmarks.empty(), false);
    }
  }
}

}  // namespace
}  // namespace stwp::ros_bridge
