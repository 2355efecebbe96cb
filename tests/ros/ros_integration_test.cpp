// stwp_ros_waypoints end to end (run by integration.sh, with roscore and the node already
// started on a loopback master, and stwp-run's trace of an office episode in STWP_RUN_TRACE):
// this process publishes the office map, the goal, and the episode's robot odometry and
// obstacle markers, one generator call's worth at 10 Hz, and checks the node's subgoals: they
// arrive at the node's rate (10 Hz), lie in free space of the inflated map, equal stwp-run's
// subgoals of the same calls (up to the jitter stated below), and equal what WaypointNodeCore
// computes for the node's own steps.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "node_core.hpp"
#include "stwp/sim/office_map.hpp"
#include "stwp/sim/trace.hpp"

namespace stwp::ros_bridge {
namespace {

constexpr double kStampBase = 1000.0;  // [s] ROS stamp of trace time 0
constexpr double kRate = 10.0;         // [Hz] the node's rate (integration.sh: _rate:=10)
constexpr double kCallPeriod = 0.1;    // [s] stwp-run's waypoint period (SimOptions default)

struct Received {
  double stamp = 0.0;  // odometry stamp the node planned from
  Vec2 subgoal = Vec2::Zero();
  double wall = 0.0;  // receive time [s], steady clock
};

double SteadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Robot state of frame k as the simulator had it (the trace's velocity and yaw rate).
RobotState FrameState(const EpisodeTrace& t, int k) {
  RobotState s;
  s.position = t.robot_xy[k];
  s.yaw = t.robot_yaw[k];
  s.velocity = t.robot_velocity[k];
  s.omega = t.robot_omega[k];
  return s;
}

/// The obstacle markers of frame k; `before_start` gives the frame before t = 0, extrapolated
/// back from frames 0 and 1, so that the node's finite-difference velocity at t = 0 is the
/// obstacles' motion there (zero for the ones still waiting).
std::vector<MarkerObservation> FrameMarkers(const EpisodeTrace& t, int k, bool before_start = false) {
  std::vector<MarkerObservation> out;
  const double dt = t.time[1] - t.time[0];
  for (int j = 0; j < t.num_obstacles(); ++j) {
    MarkerObservation m;
    m.ns = "obstacles";
    m.id = j;
    m.type = 3;
    m.position = before_start ? Vec2(2.0 * t.ObstacleAt(0, j) - t.ObstacleAt(1, j)) : t.ObstacleAt(k, j);
    m.scale_x = m.scale_y = 2.0 * t.obstacle_radius[j];
    m.stamp = kStampBase + (before_start ? -dt : t.time[k]);
    out.push_back(m);
  }
  return out;
}

template <typename Pub>
bool WaitForSubscriber(const Pub& pub, double timeout_s) {
  const double end = SteadyNow() + timeout_s;
  while (pub.getNumSubscribers() == 0) {
    if (SteadyNow() > end || !ros::ok()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

visualization_msgs::MarkerArray ToMessage(const std::vector<MarkerObservation>& markers) {
  visualization_msgs::MarkerArray out;
  for (const MarkerObservation& o : markers) {
    visualization_msgs::Marker m;
    m.header.frame_id = "map";
    m.header.stamp = ros::Time(o.stamp);
    m.ns = o.ns;
    m.id = o.id;
    m.type = visualization_msgs::Marker::CYLINDER;
    m.pose.position.x = o.position.x();
    m.pose.position.y = o.position.y();
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = o.scale_x;
    m.scale.z = 1.0;
    out.markers.push_back(m);
  }
  return out;
}

nav_msgs::Odometry ToOdometry(const RobotState& s, double stamp) {
  nav_msgs::Odometry odom;
  odom.header.frame_id = "map";
  odom.header.stamp = ros::Time(stamp);
  odom.child_frame_id = "base_link";
  odom.pose.pose.position.x = s.position.x();
  odom.pose.pose.position.y = s.position.y();
  odom.pose.pose.orientation.z = std::sin(0.5 * s.yaw);
  odom.pose.pose.orientation.w = std::cos(0.5 * s.yaw);
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);  // world -> robot frame
  odom.twist.twist.linear.x = c * s.velocity.x() + sn * s.velocity.y();
  odom.twist.twist.linear.y = -sn * s.velocity.x() + c * s.velocity.y();
  odom.twist.twist.angular.z = s.omega;
  return odom;
}

struct Errors {
  long identical = 0;
  std::size_t count = 0;
  double p90 = 0.0, max = 0.0;
};

Errors Summarize(std::vector<double> error) {
  Errors e;
  e.count = error.size();
  if (error.empty()) return e;
  e.identical = std::count_if(error.begin(), error.end(), [](double x) { return x < 1e-6; });
  std::sort(error.begin(), error.end());
  e.p90 = error[error.size() * 9 / 10];
  e.max = error.back();
  return e;
}

TEST(RosWaypoints, SubgoalsArriveAtTheRateInFreeSpaceAndMatchStwpRun) {
  const char* trace_path = std::getenv("STWP_RUN_TRACE");
  ASSERT_NE(trace_path, nullptr) << "STWP_RUN_TRACE (stwp-run's trace.json) is not set: run "
                                    "through tests/ros/integration.sh";
  const EpisodeTrace trace = LoadTrace(trace_path);
  const OccupancyGrid office = MakeOfficeMap();
  ASSERT_GE(trace.generator_calls.size(), 80u) << "the episode is too short to replay";
  ASSERT_EQ(trace.robot_velocity.size(), trace.time.size());
  ASSERT_GE(trace.num_obstacles(), 1);
  // stwp-run's frames: every physics step; generator call c at t = 0.1 c is frame `per_call` c.
  const double dt = trace.time[1] - trace.time[0];
  const int per_call = static_cast<int>(std::lround(kCallPeriod / dt));
  ASSERT_GE(per_call, 1);

  ros::NodeHandle nh;
  ros::Publisher map_pub = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("goal", 1, true);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("odometry/ground_truth", 10);
  ros::Publisher obs_pub = nh.advertise<visualization_msgs::MarkerArray>("obstacles", 10);
  std::mutex mutex;
  std::vector<Received> received;
  ros::Subscriber sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "subgoal", 100, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back({m->header.stamp.toSec(), Vec2(m->pose.position.x, m->pose.position.y),
                            SteadyNow()});
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(WaitForSubscriber(map_pub, 30.0)) << "stwp_ros_waypoints did not subscribe to map";
  ASSERT_TRUE(WaitForSubscriber(odom_pub, 10.0));
  ASSERT_TRUE(WaitForSubscriber(obs_pub, 10.0));
  ASSERT_TRUE(WaitForSubscriber(goal_pub, 10.0));

  const GridMessage grid = ToGridMessage(office);
  nav_msgs::OccupancyGrid map_msg;
  map_msg.header.frame_id = "map";
  map_msg.info.width = grid.width;
  map_msg.info.height = grid.height;
  map_msg.info.resolution = static_cast<float>(grid.resolution);
  map_msg.info.origin.position.x = grid.origin.x();
  map_msg.info.origin.position.y = grid.origin.y();
  map_msg.info.origin.orientation.w = 1.0;
  map_msg.data = grid.data;
  map_pub.publish(map_msg);
  geometry_msgs::PoseStamped goal;
  goal.header.frame_id = "map";
  goal.pose.position.x = trace.goal.x();
  goal.pose.position.y = trace.goal.y();
  goal.pose.orientation.w = 1.0;
  goal_pub.publish(goal);

  // What was published, in order, for the library replay below: per call c, the marker arrays
  // sent with it.
  const int calls = std::min<int>(100, static_cast<int>(trace.generator_calls.size()));
  std::vector<std::vector<std::vector<MarkerObservation>>> sent(calls);
  // Call 0: the frame before the start, frame 0, and its odometry; then wait for the node's
  // first subgoal (its episode starts there, from the start pose).
  sent[0] = {FrameMarkers(trace, 0, true), FrameMarkers(trace, 0)};
  for (const auto& m : sent[0]) obs_pub.publish(ToMessage(m));
  odom_pub.publish(ToOdometry(FrameState(trace, 0), kStampBase));
  double first_wall = 0.0;
  for (const double end = SteadyNow() + 20.0; SteadyNow() < end && first_wall == 0.0;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::lock_guard<std::mutex> lock(mutex);
    if (!received.empty()) first_wall = received.front().wall;
  }
  ASSERT_GT(first_wall, 0.0) << "no subgoal for the first frame";
  // Calls 1, 2, ...: the frames since the previous call and the call's odometry, half a node
  // period after each of the node's steps, so that every step plans from one new call's inputs.
  for (int c = 1; c < calls; ++c) {
    const double at = first_wall + (c - 0.5) / kRate;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, at - SteadyNow())));
    for (int f = (c - 1) * per_call + 1; f <= c * per_call; ++f) {
      sent[c].push_back(FrameMarkers(trace, f));
      obs_pub.publish(ToMessage(sent[c].back()));
    }
    const int k = c * per_call;
    odom_pub.publish(ToOdometry(FrameState(trace, k), kStampBase + trace.time[k]));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  spinner.stop();
  std::vector<Received> got;
  {
    std::lock_guard<std::mutex> lock(mutex);
    got = received;
  }

  // Rate: subgoals while frames were replayed, one per planning step.
  ASSERT_GE(got.size(), 50u) << "too few subgoals received";
  const double span = got.back().wall - got.front().wall;
  const double rate = (static_cast<double>(got.size()) - 1.0) / span;
  std::printf("received %zu subgoals over %.2f s: %.2f Hz (node rate %.0f Hz)\n", got.size(), span,
              rate, kRate);
  EXPECT_NEAR(rate, kRate, 0.2 * kRate);

  // Each received subgoal is one Step() of the node, planned from the odometry its stamp
  // names (call c). It must lie in free space, and equal (1) stwp-run's subgoal of call c,
  // the first time the node planned from that call, and (2) WaypointNodeCore replaying the
  // node's steps in order with the same inputs.
  WaypointNodeOptions options;
  options.generator = "st-wp";
  options.rate_hz = kRate;
  WaypointNodeCore core(options);
  core.SetMap(grid);
  core.SetGoal(trace.goal);
  ObstacleTracker tracker(options.tracker);
  int fed = -1;
  int last_call = -1;
  std::vector<double> vs_run, vs_core;
  std::string repeated_calls;
  for (const Received& r : got) {
    const int c = static_cast<int>(std::lround((r.stamp - kStampBase) / kCallPeriod));
    ASSERT_GE(c, 0);
    ASSERT_LT(c, calls);
    const int k = c * per_call;
    ASSERT_NEAR(kStampBase + trace.time[k], r.stamp, 1e-6) << "subgoal stamp is no call's";
    EXPECT_FALSE(core.map()->inflated.IsBlockedWorld(r.subgoal))
        << "subgoal (" << r.subgoal.transpose() << ") at call " << c << " is not free";
    for (; fed < c; ++fed)
      for (const auto& m : sent[fed + 1]) tracker.Update("/obstacles", m);
    core.SetOdometry(FrameState(trace, k), r.stamp);
    core.SetObstacles(tracker.Current(r.stamp));
    const NodeStep step = core.Step();
    ASSERT_EQ(step.status, NodeStatus::kPlanned) << step.message;
    vs_core.push_back((step.report.subgoal - r.subgoal).norm());
    if (c == last_call) repeated_calls += " " + std::to_string(c);
    if (c != last_call) {
      const Vec2& expected = trace.generator_calls[c].subgoal;
      vs_run.push_back((expected - r.subgoal).norm());
      if (vs_run.back() > 0.05) {
        std::printf("  call %d (t = %.1f s): node (%.3f, %.3f), stwp-run (%.3f, %.3f)\n", c,
                    trace.generator_calls[c].time, r.subgoal.x(), r.subgoal.y(), expected.x(),
                    expected.y());
      }
    }
    last_call = c;
  }
  const Errors run = Summarize(vs_run), lib = Summarize(vs_core);
  const std::size_t repeated = got.size() - vs_run.size();
  std::printf("node vs stwp-run: %ld of %zu calls identical, p90 %.4f m, max %.4f m "
              "(%zu steps planned again from an odometry already planned from: calls%s)\n",
              run.identical, run.count, run.p90, run.max, repeated, repeated_calls.c_str());
  std::printf("node vs WaypointNodeCore on the node's steps: %ld of %zu identical, p90 %.4f m, "
              "max %.4f m\n",
              lib.identical, lib.count, lib.p90, lib.max);
  // The node is the library: on its own steps, all identical but for the rare step that saw a
  // marker array of the next call before its odometry.
  EXPECT_GE(static_cast<double>(lib.identical), 0.9 * static_cast<double>(lib.count));
  EXPECT_LE(lib.p90, 0.05);
  // And the same episode as stwp-run's: the node estimates obstacle velocities from marker
  // poses where the simulator has the true ones (they differ where an obstacle starts, stops
  // or turns between two frames), and a step's plan seeds the next, so a difference, once
  // there, lingers until the next replan.
  EXPECT_GE(static_cast<double>(run.identical), 0.8 * static_cast<double>(run.count));
  EXPECT_LE(run.p90, 0.05);
  EXPECT_LE(run.max, 1.5);
}

}  // namespace
}  // namespace stwp::ros_bridge

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "stwp_ros_integration_test", ros::init_options::NoSigintHandler);
  if (!ros::master::check()) {
    std::fprintf(stderr, "no ROS master at %s (run through tests/ros/integration.sh)\n",
                 ros::master::getURI().c_str());
    return 1;
  }
  const int status = RUN_ALL_TESTS();
  ros::shutdown();
  return status;
}
