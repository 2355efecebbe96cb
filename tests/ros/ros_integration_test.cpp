// stwp_ros_waypoints end to end (run by integration.sh, with roscore and the node already
// started on a loopback master): this process publishes the office map, a goal, and the robot
// odometry and obstacle markers of a simulated office episode (RunEpisode with a trace),
// frame by frame at 10 Hz, and checks the node's subgoals: they arrive at the node's rate
// (10 Hz), lie in free space of the inflated map, and equal what WaypointNodeCore computes
// for the same inputs in the same order (up to the replanning jitter stated below).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "node_core.hpp"
#include "planners.hpp"
#include "stwp/core/office_map.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/simulator.hpp"

namespace stwp::ros_bridge {
namespace {

constexpr double kStampBase = 1000.0;  // [s] ROS stamp of trace time 0
constexpr double kFramePeriod = 0.1;   // [s] one trace frame per 0.1 s (physics 0.05 x 2)
constexpr double kRate = 10.0;         // [Hz] the node's rate (integration.sh: _rate:=10)

struct Received {
  double stamp = 0.0;  // odometry stamp the node planned from
  Vec2 subgoal = Vec2::Zero();
  double wall = 0.0;  // receive time [s], steady clock
};

double SteadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The simulated episode replayed to the node: office map, OfficeStart -> OfficeGoal, three
/// moving obstacles across the route, ST-WP with the straight-to-subgoal local planner.
EpisodeTrace SimulatedEpisode(const OccupancyGrid& office, Scenario* scenario) {
  CrowdOptions crowd;
  crowd.num_obstacles = 3;
  crowd.trigger_range = 0.0;  // every obstacle moves from t = 0
  crowd.seed = 7;
  *scenario = MakeCrowdScenario(office, OfficeStart(), OfficeGoal(), crowd);
  const auto map = StaticMap::Build(office, scenario->robot.radius);
  experiments::PlannerSettings settings;
  const auto generator = experiments::MakeGenerator("st-wp", settings);
  const auto local = experiments::MakeLocalPlanner("straight", settings);
  SimOptions sim;
  sim.time_limit = 12.0;
  sim.record_trace = true;
  sim.trace_every = 2;
  const EpisodeResult r = RunEpisode(*scenario, map, generator.get(), local.get(), sim,
                                     DeriveSeed(1, 0, "ros-integration"));
  return r.trace;
}

/// Robot state of frame k as odometry carries it: velocity by finite difference.
RobotState FrameState(const EpisodeTrace& t, int k) {
  RobotState s;
  s.position = t.robot_xy[k];
  s.yaw = t.robot_yaw[k];
  const int a = std::max(0, k - 1), b = std::min(t.num_frames() - 1, std::max(k, 1));
  if (b > a) s.velocity = (t.robot_xy[b] - t.robot_xy[a]) / (t.time[b] - t.time[a]);
  return s;
}

std::vector<MarkerObservation> FrameMarkers(const EpisodeTrace& t, int k) {
  std::vector<MarkerObservation> out;
  for (int j = 0; j < t.num_obstacles(); ++j) {
    MarkerObservation m;
    m.ns = "obstacles";
    m.id = j;
    m.type = 3;
    m.position = t.ObstacleAt(k, j);
    m.scale_x = m.scale_y = 2.0 * t.obstacle_radius[j];
    m.stamp = kStampBase + t.time[k];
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

TEST(RosWaypoints, SubgoalsArriveAtTheRateInFreeSpaceAndMatchTheLibrary) {
  const OccupancyGrid office = MakeOfficeMap();
  Scenario scenario;
  const EpisodeTrace trace = SimulatedEpisode(office, &scenario);
  ASSERT_GE(trace.num_frames(), 80) << "the simulated episode is too short to replay";
  ASSERT_EQ(trace.num_obstacles(), 3);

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

  const int frames = std::min(trace.num_frames(), 100);
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < frames; ++k) {
    const ros::Time stamp(kStampBase + trace.time[k]);
    visualization_msgs::MarkerArray markers;
    for (const MarkerObservation& o : FrameMarkers(trace, k)) {
      visualization_msgs::Marker m;
      m.header.frame_id = "map";
      m.header.stamp = stamp;
      m.ns = o.ns;
      m.id = o.id;
      m.type = visualization_msgs::Marker::CYLINDER;
      m.pose.position.x = o.position.x();
      m.pose.position.y = o.position.y();
      m.pose.orientation.w = 1.0;
      m.scale.x = m.scale.y = o.scale_x;
      m.scale.z = 1.0;
      markers.markers.push_back(m);
    }
    obs_pub.publish(markers);
    const RobotState s = FrameState(trace, k);
    nav_msgs::Odometry odom;
    odom.header.frame_id = "map";
    odom.header.stamp = stamp;
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = s.position.x();
    odom.pose.pose.position.y = s.position.y();
    odom.pose.pose.orientation.z = std::sin(0.5 * s.yaw);
    odom.pose.pose.orientation.w = std::cos(0.5 * s.yaw);
    const double c = std::cos(s.yaw), sn = std::sin(s.yaw);  // world -> robot frame
    odom.twist.twist.linear.x = c * s.velocity.x() + sn * s.velocity.y();
    odom.twist.twist.linear.y = -sn * s.velocity.x() + c * s.velocity.y();
    odom_pub.publish(odom);
    next += std::chrono::milliseconds(100);
    std::this_thread::sleep_until(next);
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

  // Free space, and the library on the same inputs. Each received subgoal is one Step() of the
  // node, planned from the odometry its stamp names; the reproduction replays those steps in
  // order, each with that frame's robot state and the markers of all frames up to it.
  WaypointNodeOptions options;
  options.generator = "st-wp";
  options.rate_hz = kRate;
  WaypointNodeCore core(options);
  core.SetMap(grid);
  core.SetGoal(trace.goal);
  ObstacleTracker tracker(options.tracker);
  int fed = -1;
  std::vector<double> error;
  for (const Received& r : got) {
    const int k = static_cast<int>(std::lround((r.stamp - kStampBase) / kFramePeriod));
    ASSERT_GE(k, 0);
    ASSERT_LT(k, frames);
    ASSERT_NEAR(kStampBase + trace.time[k], r.stamp, 1e-6) << "subgoal stamp is no frame's";
    EXPECT_FALSE(core.map()->inflated.IsBlockedWorld(r.subgoal))
        << "subgoal (" << r.subgoal.transpose() << ") at frame " << k << " is not free";
    for (; fed < k; ++fed) tracker.Update("/obstacles", FrameMarkers(trace, fed + 1));
    const RobotState s = FrameState(trace, k);
    core.SetOdometry(s, r.stamp);
    core.SetObstacles(tracker.Current(r.stamp));
    const NodeStep step = core.Step();
    ASSERT_EQ(step.status, NodeStatus::kPlanned) << step.message;
    error.push_back((step.report.subgoal - r.subgoal).norm());
    if (error.back() > 0.05) {
      std::printf("  frame %d: node (%.3f, %.3f) library (%.3f, %.3f), wall-clock caps %d\n", k,
                  r.subgoal.x(), r.subgoal.y(), step.report.subgoal.x(), step.report.subgoal.y(),
                  step.report.wall_clock_caps);
    }
  }
  std::vector<double> sorted = error;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double p90 = sorted[sorted.size() * 9 / 10];
  const long exact = std::count_if(error.begin(), error.end(), [](double e) { return e < 1e-6; });
  std::printf("node vs library: %ld of %zu subgoals identical, median %.4f m, p90 %.4f m, max %.4f m\n",
              exact, error.size(), median, p90, sorted.back());
  // Replanning jitter: the node may plan from odometry k with the markers of frame k + 1
  // already in (another topic), and a step's plan seeds the next, so a difference, once there,
  // lingers until the next replan. Most steps must still agree exactly, and all closely.
  EXPECT_GE(static_cast<double>(exact), 0.8 * static_cast<double>(error.size()));
  EXPECT_LE(p90, 0.05);
  EXPECT_LE(sorted.back(), 1.5);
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
