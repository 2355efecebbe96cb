// stwp_ros_waypoints: the thin roscpp shell around WaypointNodeCore (node_core.hpp). The
// callbacks only store the latest message (or queue marker arrays) under a mutex; a planning
// thread converts them, steps the core at ~rate and publishes. Topics and parameters:
// docs/ros.md.
#include <ros/ros.h>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "node_core.hpp"
#include "stwp/core/types.hpp"

namespace stwp::ros_bridge {
namespace {

struct Topics {
  std::string map = "map";
  std::string odom = "odometry/ground_truth";
  std::string goal = "goal";
  std::string obstacles = "obstacles";
  std::string obstacle_pattern = "obs_dynamic";
  std::string subgoal = "subgoal";
  std::string global_plan = "globalPlan";
  std::string mid_plan = "mid_plan";
  std::string landmarks = "landmarks";
  std::string predictions = "obstacle_predictions";
  std::string diagnostics = "diagnostics";
};

struct QueuedMarkers {
  std::string source;
  visualization_msgs::MarkerArray::ConstPtr message;
  double received = 0.0;
};

/// A parameter's value as the option table takes it; a point is a pair [x, y].
experiments::OptionValue ToOptionValue(XmlRpc::XmlRpcValue& x, const std::string& key) {
  const auto text = [&key](XmlRpc::XmlRpcValue& v) -> std::string {
    switch (v.getType()) {
      case XmlRpc::XmlRpcValue::TypeBoolean:
        return static_cast<bool>(v) ? "true" : "false";
      case XmlRpc::XmlRpcValue::TypeInt:
        return std::to_string(static_cast<int>(v));
      case XmlRpc::XmlRpcValue::TypeDouble: {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
        return buf;
      }
      case XmlRpc::XmlRpcValue::TypeString:
        return static_cast<std::string>(v);
      default:
        throw InputError("~", key, v.toXml(), "not a bool, number, string or list of them");
    }
  };
  experiments::OptionValue out;
  if (x.getType() != XmlRpc::XmlRpcValue::TypeArray) {
    out.text = text(x);
    return out;
  }
  out.is_list = true;
  for (int i = 0; i < x.size(); ++i) {
    if (x[i].getType() == XmlRpc::XmlRpcValue::TypeArray && x[i].size() == 2) {
      out.items.push_back(text(x[i][0]) + ":" + text(x[i][1]));
    } else {
      out.items.push_back(text(x[i]));
    }
  }
  return out;
}

/// Every private parameter that is not one of the node's own (`own`: topics, rate,
/// shorthands), as a module option by name (~st_wp/ceres/max_iterations ->
/// st_wp.ceres.max_iterations), in name order. SetPlannerOptions rejects unknown names.
std::vector<NamedValue> ModuleOptionParams(ros::NodeHandle& pnh, const std::set<std::string>& own) {
  std::vector<std::string> keys;
  ros::param::getParamNames(keys);
  std::sort(keys.begin(), keys.end());
  const std::string ns = pnh.getNamespace() + "/";
  std::vector<NamedValue> out;
  for (const std::string& key : keys) {
    if (key.rfind(ns, 0) != 0) continue;
    const std::string rel = key.substr(ns.size());
    if (own.count(rel) > 0) continue;
    XmlRpc::XmlRpcValue value;
    if (!pnh.getParam(rel, value)) continue;
    std::string dotted = rel;
    std::replace(dotted.begin(), dotted.end(), '/', '.');
    out.push_back({dotted, ToOptionValue(value, key)});
  }
  return out;
}

class RosWaypointNode {
 public:
  RosWaypointNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh) {
    WaypointNodeOptions o;
    // The node's own parameters, each read and remembered: any other private parameter is a
    // module option by name.
    std::set<std::string> own;
    const auto param = [&pnh, &own](const std::string& name, auto& value) {
      own.insert(name);
      pnh.param(name, value, value);
    };
    param("generator", o.generator);
    param("backend", o.planner.backend);
    param("ceres_solver", o.planner.ceres_solver);
    param("use_frontend", o.planner.use_frontend);
    param("landmarks_final_goal_only", o.planner.landmarks_final_goal_only);
    param("subgoal_lead", o.planner.subgoal_lead);
    param("obstacle_layer", o.planner.obstacle_layer);
    param("rate", o.rate_hz);
    param("robot_radius", o.robot_radius);
    param("sensing_range", o.sensing_range);
    param("occupied_threshold", o.thresholds.occupied_threshold);
    param("free_threshold", o.thresholds.free_threshold);
    param("obstacle_stale_s", o.tracker.stale_after_s);
    param("obstacle_radius", o.tracker.default_radius);
    param("frame_id", frame_id_);
    param("prediction_horizon", prediction_horizon_);
    param("prediction_step", prediction_step_);
    param("discovery_period", discovery_period_);
    param("map_topic", topics_.map);
    param("odom_topic", topics_.odom);
    param("goal_topic", topics_.goal);
    param("obstacles_topic", topics_.obstacles);
    param("obstacle_topic_pattern", topics_.obstacle_pattern);
    param("subgoal_topic", topics_.subgoal);
    param("global_plan_topic", topics_.global_plan);
    param("mid_plan_topic", topics_.mid_plan);
    param("landmarks_topic", topics_.landmarks);
    param("predictions_topic", topics_.predictions);
    param("diagnostics_topic", topics_.diagnostics);
    const std::vector<NamedValue> named = ModuleOptionParams(pnh, own);
    SetPlannerOptions(named, "~ (private parameters of " + pnh.getNamespace() + ")", &o.planner);
    if (!named.empty()) {
      std::string list;
      for (const NamedValue& nv : named)
        list += (list.empty() ? "" : ", ") + nv.name + "=" + DescribeValue(nv.value);
      ROS_INFO_STREAM("stwp_ros_waypoints: module options by name: " << list);
    }
    core_ = std::make_unique<WaypointNodeCore>(o);  // throws InputError for bad params
    tracker_ = std::make_unique<ObstacleTracker>(o.tracker);

    subgoal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>(topics_.subgoal, 10);
    global_pub_ = nh_.advertise<nav_msgs::Path>(topics_.global_plan, 10, /*latch=*/true);
    mid_pub_ = nh_.advertise<nav_msgs::Path>(topics_.mid_plan, 10);
    landmarks_pub_ = nh_.advertise<visualization_msgs::MarkerArray>(topics_.landmarks, 10, true);
    predictions_pub_ = nh_.advertise<visualization_msgs::MarkerArray>(topics_.predictions, 10);
    diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>(topics_.diagnostics, 10);

    subs_.push_back(nh_.subscribe(topics_.map, 1, &RosWaypointNode::OnMap, this));
    subs_.push_back(nh_.subscribe(topics_.odom, 1, &RosWaypointNode::OnOdom, this,
                                  ros::TransportHints().tcpNoDelay()));
    subs_.push_back(nh_.subscribe(topics_.goal, 1, &RosWaypointNode::OnGoal, this));
    SubscribeMarkers(nh_.resolveName(topics_.obstacles));
    ROS_INFO_STREAM("stwp_ros_waypoints: generator " << o.generator << " at " << o.rate_hz
                                                     << " Hz, subgoals on "
                                                     << nh_.resolveName(topics_.subgoal));
  }

  void Start() { thread_ = std::thread([this] { PlanLoop(); }); }
  void Join() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  // ---- callbacks: store and return ----
  void OnMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_msg_ = msg;
  }
  void OnOdom(const nav_msgs::Odometry::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    odom_msg_ = msg;
  }
  void OnGoal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    goal_msg_ = msg;
  }
  void OnMarkers(const std::string& source, const visualization_msgs::MarkerArray::ConstPtr& msg) {
    const double now = ros::Time::now().toSec();
    std::lock_guard<std::mutex> lock(mutex_);
    if (markers_.size() > 1000) markers_.erase(markers_.begin());  // planning stalled: bound it
    markers_.push_back({source, msg, now});
  }

  void SubscribeMarkers(const std::string& topic) {
    if (topic.empty() || !marker_topics_.insert(topic).second) return;
    boost::function<void(const visualization_msgs::MarkerArray::ConstPtr&)> cb =
        [this, topic](const visualization_msgs::MarkerArray::ConstPtr& m) { OnMarkers(topic, m); };
    subs_.push_back(nh_.subscribe<visualization_msgs::MarkerArray>(topic, 10, cb));
    ROS_INFO_STREAM("stwp_ros_waypoints: obstacles from " << topic);
  }

  /// arena-rosnav publishes one MarkerArray topic per dynamic obstacle, named *obs_dynamic*.
  void DiscoverObstacleTopics() {
    if (topics_.obstacle_pattern.empty()) return;
    ros::master::V_TopicInfo infos;
    if (!ros::master::getTopics(infos)) return;
    for (const ros::master::TopicInfo& info : infos) {
      if (info.datatype == "visualization_msgs/MarkerArray" &&
          info.name.find(topics_.obstacle_pattern) != std::string::npos) {
        SubscribeMarkers(info.name);
      }
    }
  }

  // ---- planning thread ----
  void PlanLoop() {
    const auto period = std::chrono::duration<double>(1.0 / core_->options().rate_hz);
    auto next = std::chrono::steady_clock::now();
    auto next_discovery = next;
    while (!stop_ && ros::ok()) {
      if (std::chrono::steady_clock::now() >= next_discovery) {
        DiscoverObstacleTopics();
        next_discovery += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(discovery_period_));
      }
      try {
        StepOnce();
      } catch (const std::exception& e) {
        ROS_ERROR_STREAM_THROTTLE(1.0, "stwp_ros_waypoints: " << e.what());
        PublishDiagnostics(nullptr, std::string("error: ") + e.what());
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // a step took longer than the period: do not catch up
      std::this_thread::sleep_until(next);
    }
  }

  void StepOnce() {
    nav_msgs::OccupancyGrid::ConstPtr map;
    nav_msgs::Odometry::ConstPtr odom;
    geometry_msgs::PoseStamped::ConstPtr goal;
    std::vector<QueuedMarkers> markers;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (map_msg_ != last_map_) map = last_map_ = map_msg_;
      if (goal_msg_ != last_goal_) goal = last_goal_ = goal_msg_;
      odom = odom_msg_;
      markers.swap(markers_);
    }
    if (map) {
      GridMessage g;
      g.width = static_cast<int>(map->info.width);
      g.height = static_cast<int>(map->info.height);
      g.resolution = ResolutionFromFloat(map->info.resolution);
      g.origin = Vec2(map->info.origin.position.x, map->info.origin.position.y);
      const auto& q = map->info.origin.orientation;
      g.origin_yaw = (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0)
                         ? 0.0
                         : YawFromQuaternion(q.x, q.y, q.z, q.w, topics_.map);
      g.data.assign(map->data.begin(), map->data.end());
      core_->SetMap(g, nh_.resolveName(topics_.map));
    }
    if (goal) {
      core_->SetGoal(Vec2(goal->pose.position.x, goal->pose.position.y));
    }
    double stamp = ros::Time::now().toSec();
    if (odom) {
      const auto& p = odom->pose.pose;
      RobotState s;
      s.position = Vec2(p.position.x, p.position.y);
      s.yaw = YawFromQuaternion(p.orientation.x, p.orientation.y, p.orientation.z,
                                p.orientation.w, nh_.resolveName(topics_.odom));
      // nav_msgs/Odometry's twist is in child_frame_id (the robot): rotate it to the world.
      const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
      const double vx = odom->twist.twist.linear.x, vy = odom->twist.twist.linear.y;
      s.velocity = Vec2(c * vx - sn * vy, sn * vx + c * vy);
      s.omega = odom->twist.twist.angular.z;
      stamp = odom->header.stamp.isZero() ? stamp : odom->header.stamp.toSec();
      core_->SetOdometry(s, stamp);
    }
    for (const QueuedMarkers& q : markers) {
      std::vector<MarkerObservation> obs;
      for (const visualization_msgs::Marker& m : q.message->markers) {
        MarkerObservation o;
        o.ns = m.ns;
        o.id = m.id;
        o.type = m.type;
        o.action = m.action;
        o.position = Vec2(m.pose.position.x, m.pose.position.y);
        o.scale_x = m.scale.x;
        o.scale_y = m.scale.y;
        o.stamp = m.header.stamp.isZero() ? q.received : m.header.stamp.toSec();
        obs.push_back(o);
      }
      tracker_->Update(q.source, obs);
    }
    core_->SetObstacles(tracker_->Current(stamp));

    const NodeStep step = core_->Step();
    if (step.status == NodeStatus::kPlanned) Publish(step);
    PublishDiagnostics(&step, step.message);
  }

  geometry_msgs::PoseStamped Pose(const Vec2& p, double yaw, const ros::Time& t) const {
    geometry_msgs::PoseStamped s;
    s.header.frame_id = frame_id_;
    s.header.stamp = t;
    s.pose.position.x = p.x();
    s.pose.position.y = p.y();
    s.pose.orientation.z = std::sin(0.5 * yaw);
    s.pose.orientation.w = std::cos(0.5 * yaw);
    return s;
  }

  nav_msgs::Path ToPath(const std::vector<Vec2>& points, const ros::Time& t) const {
    nav_msgs::Path path;
    path.header.frame_id = frame_id_;
    path.header.stamp = t;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec2 d = i + 1 < points.size() ? Vec2(points[i + 1] - points[i])
                     : i > 0               ? Vec2(points[i] - points[i - 1])
                                           : Vec2(Vec2::UnitX());
      path.poses.push_back(Pose(points[i], std::atan2(d.y(), d.x()), t));
    }
    return path;
  }

  visualization_msgs::Marker BaseMarker(const std::string& ns, int id, int type,
                                        const ros::Time& t) const {
    visualization_msgs::Marker m;
    m.header.frame_id = frame_id_;
    m.header.stamp = t;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.color.a = 1.0;
    return m;
  }

  void Publish(const NodeStep& step) {
    // Stamped with the odometry the step planned from: subscribers can pair them.
    const ros::Time t(step.odometry_stamp);
    subgoal_pub_.publish(Pose(step.report.subgoal, 0.0, t));
    if (step.reset || step.report.global_replanned) {
      global_pub_.publish(ToPath(step.global_path, t));
      visualization_msgs::MarkerArray lm;
      visualization_msgs::Marker clear;
      clear.action = visualization_msgs::Marker::DELETEALL;
      lm.markers.push_back(clear);
      for (std::size_t i = 0; i < step.landmarks.size(); ++i) {
        visualization_msgs::Marker m =
            BaseMarker("landmarks", static_cast<int>(i), visualization_msgs::Marker::SPHERE, t);
        m.pose.position.x = step.landmarks[i].x();
        m.pose.position.y = step.landmarks[i].y();
        m.scale.x = m.scale.y = m.scale.z = 0.3;
        m.color.b = 1.0;
        lm.markers.push_back(m);
      }
      landmarks_pub_.publish(lm);
    }
    mid_pub_.publish(ToPath(step.report.planned_path, t));
    visualization_msgs::MarkerArray pred;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    pred.markers.push_back(clear);
    const auto lines = PredictObstacles(step.obstacles, prediction_horizon_, prediction_step_);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      visualization_msgs::Marker line = BaseMarker(
          "predictions", step.obstacles[i].id, visualization_msgs::Marker::LINE_STRIP, t);
      line.scale.x = 0.05;
      line.color.r = 1.0;
      for (const Vec2& p : lines[i]) {
        geometry_msgs::Point q;
        q.x = p.x();
        q.y = p.y();
        line.points.push_back(q);
      }
      pred.markers.push_back(line);
      visualization_msgs::Marker disc = BaseMarker("obstacles", step.obstacles[i].id,
                                                   visualization_msgs::Marker::CYLINDER, t);
      disc.pose.position.x = step.obstacles[i].position.x();
      disc.pose.position.y = step.obstacles[i].position.y();
      disc.scale.x = disc.scale.y = 2.0 * step.obstacles[i].radius;
      disc.scale.z = 0.1;
      disc.color.r = 1.0;
      disc.color.a = 0.5;
      pred.markers.push_back(disc);
    }
    predictions_pub_.publish(pred);
  }

  static diagnostic_msgs::KeyValue Kv(const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    return kv;
  }

  void PublishDiagnostics(const NodeStep* step, const std::string& message) {
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = ros::Time::now();
    diagnostic_msgs::DiagnosticStatus s;
    s.name = "stwp_ros_waypoints: " + core_->options().generator;
    s.hardware_id = "stwp";
    const PlanningStats& st = core_->stats();
    if (!step) {
      s.level = diagnostic_msgs::DiagnosticStatus::ERROR;
    } else if (step->status == NodeStatus::kPlanned) {
      s.level = step->report.ok() && step->report.wall_clock_caps == 0
                    ? diagnostic_msgs::DiagnosticStatus::OK
                    : diagnostic_msgs::DiagnosticStatus::WARN;
    } else {
      s.level = step->status == NodeStatus::kInvalidGoal ? diagnostic_msgs::DiagnosticStatus::ERROR
                                                         : diagnostic_msgs::DiagnosticStatus::WARN;
    }
    s.message = message;
    s.values.push_back(Kv("status", step ? ToString(step->status) : "error"));
    s.values.push_back(Kv("calls", std::to_string(st.calls)));
    s.values.push_back(Kv("resets", std::to_string(st.resets)));
    s.values.push_back(Kv("planning_time_last_ms", FormatNumber(1e3 * st.last_s)));
    s.values.push_back(Kv("planning_time_mean_ms", FormatNumber(1e3 * st.mean_s)));
    s.values.push_back(Kv("planning_time_max_ms", FormatNumber(1e3 * st.max_s)));
    s.values.push_back(Kv("wall_clock_caps", std::to_string(st.wall_clock_caps)));
    s.values.push_back(Kv("failed", std::to_string(st.failed)));
    if (step && step->status == NodeStatus::kPlanned) {
      s.values.push_back(Kv("global_time_ms", FormatNumber(1e3 * step->report.global_time_s)));
      s.values.push_back(Kv("frontend_time_ms", FormatNumber(1e3 * step->report.frontend_time_s)));
      s.values.push_back(Kv("backend_time_ms", FormatNumber(1e3 * step->report.backend_time_s)));
      s.values.push_back(Kv("obstacles", std::to_string(step->obstacles.size())));
      s.values.push_back(Kv("subgoal_is_goal", step->report.subgoal_is_goal ? "true" : "false"));
    }
    array.status.push_back(s);
    diagnostics_pub_.publish(array);
  }

  ros::NodeHandle nh_;
  Topics topics_;
  std::string frame_id_ = "map";
  double prediction_horizon_ = 3.0, prediction_step_ = 0.5, discovery_period_ = 2.0;
  std::unique_ptr<WaypointNodeCore> core_;
  std::unique_ptr<ObstacleTracker> tracker_;  // planning thread only
  ros::Publisher subgoal_pub_, global_pub_, mid_pub_, landmarks_pub_, predictions_pub_,
      diagnostics_pub_;
  std::vector<ros::Subscriber> subs_;
  std::set<std::string> marker_topics_;

  std::mutex mutex_;  // guards the latest messages below
  nav_msgs::OccupancyGrid::ConstPtr map_msg_, last_map_;
  nav_msgs::Odometry::ConstPtr odom_msg_;
  geometry_msgs::PoseStamped::ConstPtr goal_msg_, last_goal_;
  std::vector<QueuedMarkers> markers_;

  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace
}  // namespace stwp::ros_bridge

int main(int argc, char** argv) {
  // Line-buffered, so a log file or pipe (roslaunch output="screen" into a file) has each line
  // when it is written; the first lines would otherwise also miss /rosout, which connects later.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ros::init(argc, argv, "stwp_ros_waypoints");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    stwp::ros_bridge::RosWaypointNode node(nh, pnh);
    node.Start();
    ros::spin();  // callbacks on this thread; planning on the node's own thread
    node.Join();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("stwp_ros_waypoints: " << e.what());
    return 2;
  }
  return 0;
}
