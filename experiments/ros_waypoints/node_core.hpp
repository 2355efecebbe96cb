#pragma once
// The ROS-free half of stwp_ros_waypoints: plain mirrors of the few ROS messages the node
// reads, their conversion to stwp types, an obstacle tracker for marker arrays, and
// WaypointNodeCore, which owns one waypoint generator and turns the latest inputs into a
// subgoal. Nothing here includes a ROS header, so it builds and is tested without ROS; the
// roscpp shell (ros_node.cpp) only copies messages into these structs and back.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "options.hpp"
#include "planners.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp::ros_bridge {

/// nav_msgs/OccupancyGrid without ROS: row-major cells from the bottom-left (origin) cell,
/// each -1 (unknown) or 0..100 (occupancy probability in percent).
struct GridMessage {
  int width = 0;
  int height = 0;
  double resolution = 0.05;       ///< [m/cell]
  Vec2 origin = Vec2::Zero();     ///< world position of cell (0, 0)'s corner
  double origin_yaw = 0.0;        ///< rotation of the grid; only 0 is supported
  std::vector<std::int8_t> data;  ///< width * height values
};

/// How occupancy percentages become cells, as map_server's map_saver reads them: value >=
/// occupied_threshold is occupied, 0 <= value <= free_threshold is free, anything else
/// (-1, or in between) is unknown.
struct GridThresholds {
  int occupied_threshold = 65;  ///< [percent] 1..100
  int free_threshold = 25;      ///< [percent] 0..occupied_threshold-1
  bool IsValid(std::string* error) const;
};

/// The grid as stwp's OccupancyGrid. Throws InputError naming `source`, the field and the
/// value for a bad size, resolution, origin, a rotated origin or a value outside -1..100.
OccupancyGrid ToOccupancyGrid(const GridMessage& message, const GridThresholds& thresholds = {},
                              const std::string& source = "<map>");
/// The reverse, for publishers: free 0, occupied 100, unknown -1.
GridMessage ToGridMessage(const OccupancyGrid& grid);

/// nav_msgs/MapMetaData stores the resolution as float32: 0.05 arrives as 0.0500000007. The
/// value back as the decimal with 7 significant digits it was written as (0.05), so that the
/// node's grid is the publisher's.
double ResolutionFromFloat(float resolution);

/// Yaw of the quaternion (x, y, z, w) about z. Throws InputError for a non-finite or zero one.
double YawFromQuaternion(double x, double y, double z, double w, const std::string& source);

/// One visualization_msgs/Marker as the tracker needs it.
struct MarkerObservation {
  std::string ns;
  int id = 0;
  int type = 3;    ///< visualization_msgs/Marker type: 2 SPHERE, 3 CYLINDER; others ignored
  int action = 0;  ///< 0 ADD/MODIFY, 2 DELETE, 3 DELETEALL
  Vec2 position = Vec2::Zero();
  double scale_x = 0.6, scale_y = 0.6;  ///< diameters [m]
  double stamp = 0.0;                   ///< header.stamp [s]
};

struct ObstacleTrackerOptions {
  /// An obstacle not seen for this long is dropped [s]; > 0.
  double stale_after_s = 1.0;
  /// Successive poses closer in time than this keep the previous velocity [s]; > 0.
  double min_velocity_dt = 1e-3;
  /// Radius used when a marker's scale is not positive (and for sources that carry no
  /// scale) [m]; > 0.
  double default_radius = 0.3;
  bool IsValid(std::string* error) const;
};

/// Dynamic obstacles from marker arrays. Each (source, ns, id) is one obstacle with a stable
/// integer id (in order of first appearance); its radius is half the larger of scale.x and
/// scale.y; its velocity is the finite difference of its last two poses over their stamps
/// (zero until the second pose). Markers of other types than SPHERE and CYLINDER are ignored
/// and counted.
class ObstacleTracker {
 public:
  explicit ObstacleTracker(const ObstacleTrackerOptions& options = {});
  /// One MarkerArray from `source` (a topic name). Markers with a non-finite position or
  /// stamp are ignored and counted.
  void Update(const std::string& source, const std::vector<MarkerObservation>& markers);
  /// The obstacles seen within stale_after_s before `now` [s].
  std::vector<Obstacle> Current(double now) const;
  int ignored_markers() const { return ignored_; }
  void Clear();

 private:
  struct Track {
    int id = 0;
    Vec2 position = Vec2::Zero();
    Vec2 velocity = Vec2::Zero();
    double radius = 0.3;
    double stamp = 0.0;
    bool has_pose = false;
  };
  ObstacleTrackerOptions options_;
  std::map<std::tuple<std::string, std::string, int>, Track> tracks_;
  int next_id_ = 0;
  int ignored_ = 0;
};

/// Constant-velocity predictions of `obstacles`: for each, its positions at 0, step, 2 step,
/// ..., horizon seconds ahead (what the node draws as obstacle predictions).
std::vector<std::vector<Vec2>> PredictObstacles(const std::vector<Obstacle>& obstacles,
                                                double horizon, double step);

struct WaypointNodeOptions {
  std::string generator = "st-wp";  ///< st-wp | sh-wp | sub-wp | goal-only
  experiments::PlannerSettings planner;
  double rate_hz = 10.0;            ///< planning rate [Hz]; > 0 (the simulator's 0.1 s)
  double robot_radius = 0.3;        ///< [m]; > 0, inflation of the static map
  double sensing_range = 3.5;       ///< [m]; > 0, obstacles farther away are not passed on
  /// A goal message within this distance of the current goal keeps the episode [m]; >= 0.
  double same_goal_distance = 1e-3;
  GridThresholds thresholds;
  ObstacleTrackerOptions tracker;
  /// Returns false and names the first bad field and its bound in *error.
  bool IsValid(std::string* error) const;
  /// The robot the generator is built for: RobotParams defaults with radius = robot_radius
  /// and sensing_range = sensing_range (the node's parameters).
  RobotParams Robot() const;
};

/// Every module option of the waypoint generators by name: stwp-experiment's option names
/// under "planners." without that prefix ("st_wp.ceres.max_iterations", "sub_wp.spacing",
/// "backend", ...), sorted. The ROS node reads each as the private parameter of the same path
/// with '/' for '.' (~st_wp/ceres/max_iterations). Retired keys are not among them.
std::vector<std::string> PlannerOptionNames();

/// One option value by name, as a parameter server gives it.
struct NamedValue {
  std::string name;  ///< a PlannerOptionNames() entry
  experiments::OptionValue value;
};

/// A value as given: its text, or "[a,b,...]" for a list.
std::string DescribeValue(const experiments::OptionValue& v);

/// Sets the named options of *settings in order, then validates the settings. Throws
/// InputError (file `source`) naming the option and its value: an unknown name (with the
/// nearest known names), a malformed value, or settings the modules reject; *settings is
/// unchanged then.
void SetPlannerOptions(const std::vector<NamedValue>& values, const std::string& source,
                       experiments::PlannerSettings* settings);

enum class NodeStatus {
  kWaitingForMap,
  kWaitingForOdometry,
  kWaitingForGoal,
  kInvalidGoal,  ///< the goal lies outside the map or in an inflated wall
  kPlanned,
};
/// The names of NodeStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<NodeStatus> kNodeStatusNames[] = {
    {NodeStatus::kWaitingForMap, "waiting_for_map"},
    {NodeStatus::kWaitingForOdometry, "waiting_for_odometry"},
    {NodeStatus::kWaitingForGoal, "waiting_for_goal"},
    {NodeStatus::kInvalidGoal, "invalid_goal"},
    {NodeStatus::kPlanned, "planned"},
};
inline const char* ToString(NodeStatus value) { return NameOf(kNodeStatusNames, value); }

/// Planning-time statistics over the Update() calls since the last Reset.
struct PlanningStats {
  int calls = 0;
  int resets = 0;  ///< generator Resets (new map or goal) since the node started
  double last_s = 0.0, mean_s = 0.0, max_s = 0.0;
  int wall_clock_caps = 0;  ///< summed WaypointReport::wall_clock_caps
  int failed = 0;           ///< reports with ok == false
};

/// What one planning step produced.
struct NodeStep {
  NodeStatus status = NodeStatus::kWaitingForMap;
  std::string message;
  bool reset = false;       ///< the generator was Reset in this step (new map or goal)
  double query_time = 0.0;  ///< [s] odometry stamp minus the stamp at the Reset
  double odometry_stamp = 0.0;
  WaypointReport report;
  std::vector<Vec2> global_path;
  std::vector<Vec2> landmarks;  ///< ST-WP's landmarks (empty for the other generators)
  std::vector<Obstacle> obstacles;  ///< what the generator was given
};

/// Owns the generator and the latest inputs. Not thread-safe: the ROS shell calls the
/// setters from its callbacks under its own mutex, and Step() from the planning thread
/// after copying the inputs out (Snapshot()).
class WaypointNodeCore {
 public:
  /// Throws InputError (file "<params>") for invalid options or an unknown generator.
  explicit WaypointNodeCore(const WaypointNodeOptions& options);

  /// A new static map; the next Step() Resets the generator. Throws InputError.
  void SetMap(const GridMessage& message, const std::string& source = "<map>");
  void SetMap(const OccupancyGrid& grid);
  /// A new goal; the next Step() Resets the generator unless it is the current goal.
  void SetGoal(const Vec2& goal);
  /// The latest odometry (world frame) and its stamp [s].
  void SetOdometry(const RobotState& state, double stamp);
  /// The latest observed obstacles (already tracked).
  void SetObstacles(std::vector<Obstacle> obstacles);

  /// One planning step on the latest inputs.
  NodeStep Step();

  const PlanningStats& stats() const { return stats_; }
  const WaypointNodeOptions& options() const { return options_; }
  std::shared_ptr<const StaticMap> map() const { return map_; }

 private:
  WaypointNodeOptions options_;
  std::unique_ptr<WaypointGenerator> generator_;
  std::shared_ptr<const StaticMap> map_;
  std::optional<Vec2> goal_;
  std::optional<RobotState> robot_;
  double odometry_stamp_ = 0.0;
  std::vector<Obstacle> obstacles_;
  bool needs_reset_ = true;
  bool episode_ = false;  ///< the generator has been Reset on the current map and goal
  double episode_start_stamp_ = 0.0;
  PlanningStats stats_;
};

}  // namespace stwp::ros_bridge
