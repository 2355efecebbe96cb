#pragma once
// State-time A* over the timed Delaunay triangle graph (docs/frontend.md#state-time-a, paper
// "Frontend").
//
// A node is a robot pose at a time. An action turns in place at omega_max towards a sample
// point, then drives straight to it at one of a few speeds. Samples come from the edges of
// the triangles around the node in the slice of its time. Each action is checked exactly
// against every obstacle moving at constant velocity (time-to-collision of the relative
// motion, no horizon cut-off) and densely against the static map's ESDF; a drive that
// would collide is shortened to end t_safe before the collision when that still leaves a
// useful move. The cost g is the elapsed time, and the node time advances with it.
#include <string>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"
#include "stwp/frontend/timed_delaunay_graph.hpp"

namespace stwp {

struct StateTimeAStarOptions {
  /// Drive speeds [m/s], each in (0, RobotParams::v_max]. Default v_max, 0.6 v_max, 0.3
  /// (docs/frontend.md#state-time-a).
  std::vector<double> drive_speeds = {1.0, 0.6, 0.3};
  /// SAFE_DIST = robot radius + obstacle radius + safety_margin [m], >= 0.
  double safety_margin = 0.1;
  /// Obstacle radius used for the edge-length test (edges shorter than robot radius + this
  /// + safety_margin give no samples) [m], >= 0.
  double edge_obstacle_radius = 0.3;
  /// Points spread along each long-enough edge (k), >= 1; more on the first expansion.
  int edge_samples = 10;
  int first_edge_samples = 30;
  /// A drive whose collision is nearer than this is rejected; otherwise it is shortened to
  /// end t_safe before the collision [s], > 0.
  double t_safe = 1.0;
  /// A shortened drive is kept only when it is at least this long [m], > 0.
  double min_shortened_length = 1.0;
  /// Also try the target itself from every node, not only from the triangles that have
  /// it as a corner (an "analytic shot" as in hybrid A*).
  bool always_try_target = true;
  /// Extra actions that stand still for these durations [s] (each > 0); empty = none.
  std::vector<double> wait_durations = {};
  /// Heuristic h = distance / heuristic_speed + |heading error| / omega_max
  ///             + avoid_weight * max(0, t_safe - min TTC standing still).
  double heuristic_speed = 0.3;  ///< [m/s], > 0 (v_min, docs/frontend.md#state-time-a)
  double avoid_weight = 1.0;     ///< >= 0
  /// Duplicate detection cell (x / xy_resolution, y / xy_resolution, t / time_resolution).
  double xy_resolution = 0.1;    ///< [m], > 0
  double time_resolution = 0.2;  ///< [s], > 0
  /// The search succeeds at a node within this distance of the (clipped) target [m], > 0.
  double goal_tolerance = 0.5;
  /// Nodes whose time exceeds this are not generated [s], > 0. Obstacles keep moving at
  /// constant velocity beyond the graph horizon for the collision checks.
  double max_node_time = 10.0;
  /// Bounded node pool: the search stops (best so far) when this many candidate children
  /// (checked or not) have been created, >= 2.
  int max_nodes = 50000;
  /// The search stops (best so far, kApproximate) after this many expansions, >= 1. Most
  /// targets that can be reached at all are reached within a few dozen expansions; the rest
  /// would otherwise explore the whole state-time space up to max_node_time.
  int max_expansions = 300;
  /// Required clearance between the robot disc and the walls, from the static ESDF [m].
  double wall_clearance = 0.0;
  /// Escape mode: an obstacle (wall) closer than SAFE_DIST (the wall clearance) at the start
  /// may come this much closer than at the start, no more [m], >= 0.
  double escape_allowance = 0.1;
  /// Step of the output path [s], > 0.
  double output_dt = 0.2;

  bool IsValid(std::string* error) const;
};

enum class FrontendStatus {
  kReached,       ///< a node within goal_tolerance of the target was expanded
  kApproximate,   ///< search space, node pool or expansion limit exhausted: path to the node
                  ///< nearest the target
  kTimeout,       ///< budget exhausted: path to the node nearest the target so far
  kNoPath,        ///< no safe action from the start: the path is the start alone
  kInvalidStart,  ///< non-finite robot state or start outside the static map
  kInvalidInput,  ///< invalid options, non-finite target or obstacle
};
/// The names of FrontendStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<FrontendStatus> kFrontendStatusNames[] = {
    {FrontendStatus::kReached, "reached"},
    {FrontendStatus::kApproximate, "approximate"},
    {FrontendStatus::kTimeout, "timeout"},
    {FrontendStatus::kNoPath, "no_path"},
    {FrontendStatus::kInvalidStart, "invalid_start"},
    {FrontendStatus::kInvalidInput, "invalid_input"},
};
inline const char* ToString(FrontendStatus value) { return NameOf(kFrontendStatusNames, value); }

/// One point of the timed path; t [s] is measured from the query instant.
struct TimedPoint {
  Vec2 p = Vec2::Zero();
  double t = 0.0;
};

/// One action of the chosen path: turn in place, then drive straight.
struct FrontendAction {
  Vec2 start = Vec2::Zero();    ///< position at the start of the action
  double start_yaw = 0.0;       ///< heading before the turn [rad]
  double start_time = 0.0;      ///< [s]
  double omega = 0.0;           ///< signed turn rate [rad/s] (0 when no turn)
  double turn_duration = 0.0;   ///< [s]
  double v = 0.0;               ///< drive speed [m/s] (0 for a wait)
  double drive_duration = 0.0;  ///< [s]; for a wait, the waiting time
  Vec2 end = Vec2::Zero();      ///< position at the end
  double end_yaw = 0.0;         ///< heading after the action [rad]
  bool shortened = false;       ///< the drive was cut to end t_safe before a collision
  double end_time() const { return start_time + turn_duration + drive_duration; }
};

struct FrontendResult {
  FrontendStatus status = FrontendStatus::kInvalidInput;
  std::string message;
  /// Points every output_dt along the actions from t = 0, plus the final point.
  std::vector<TimedPoint> path;
  std::vector<FrontendAction> actions;
  Vec2 target = Vec2::Zero();  ///< the (clipped) target the search aimed at
  bool target_clipped = false;
  double distance_to_target = 0;    ///< from the end of the path [m]
  double path_duration = 0.0;       ///< time of the last path point [s]
  bool start_in_collision = false;  ///< start closer than SAFE_DIST / wall clearance: escape mode
  // Counters.
  int expansions = 0;
  int nodes = 0;       ///< validated nodes
  int candidates = 0;  ///< pool usage: candidates created (validated or not)
  int samples = 0;     ///< candidate actions tried
  int rejected_turn = 0, rejected_drive = 0, rejected_wall = 0, shortened = 0;
  int duplicates = 0;
  int graph_obstacles = 0;  ///< obstacles in the graph (within sensing range)
  // Timings [s].
  double graph_time_s = 0.0, search_time_s = 0.0, total_time_s = 0.0;

  /// True when the path moves the robot and ends reasonably: reached, approximate or timeout.
  bool ok() const;
  /// Robot position at time t [s] along the actions (exact, not interpolated from `path`):
  /// the start before t = 0 or without actions, the end of the path after it.
  Vec2 PositionAt(double t) const;
  /// One line: status, message, counters, timings.
  std::string BriefReport() const;
};

/// The search. Stateless apart from its options; safe to reuse across queries.
class StateTimeAStar {
 public:
  explicit StateTimeAStar(const StateTimeAStarOptions& options = StateTimeAStarOptions(),
                          const RobotParams& robot = RobotParams());

  /// Searches from `robot` to graph.target(). `obstacles` are all observed obstacles (the
  /// collision checks use all of them, not only those in the graph); `map` may be null.
  /// Fills everything in the result except the graph timings.
  FrontendResult Search(const TimedDelaunayGraph& graph, const RobotState& robot,
                        const std::vector<Obstacle>& obstacles, const StaticMap* map,
                        const Budget& budget) const;

  const StateTimeAStarOptions& options() const { return options_; }

 private:
  StateTimeAStarOptions options_;
  RobotParams robot_;
};

/// Time-to-collision of two discs with relative position p_rel and relative velocity v_rel
/// (docs/frontend.md#state-time-a): the smaller non-negative root of |v_rel|^2 t^2 + 2 (p_rel .
/// v_rel) t
/// + |p_rel|^2 - safe_dist^2 = 0; 0 when already closer than safe_dist; +inf when none.
double TimeToCollision(const Vec2& p_rel, const Vec2& v_rel, double safe_dist);

}  // namespace stwp
