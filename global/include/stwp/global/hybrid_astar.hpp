#pragma once
// Hybrid A* over (p, v) with 2-D double-integrator motion primitives
// (docs/global.md#hybrid-a-hybridastar).
//
// Primitives: constant input u = (ux, uy), each axis from `accel_levels` values evenly spread
// over [-a_max, a_max] (5 -> {-1, -0.5, 0, 0.5, 1} a_max, 25 primitives), held for tau.
// A child whose speed |v| exceeds v_max, that lands in its parent's hash cell, in a closed
// cell, or whose primitive touches an obstacle is rejected. Edge cost (|u|^2 + rho) tau;
// heuristic epsilon * MinimumBoundaryValueCost to the goal at rest. Within shot_distance of the
// goal an analytic shot (BoundaryValueCubic to the goal at rest) is tried and, when feasible
// and collision-free, ends the search with an kExact result.
//
// Collision: the robot centre at p is free when p lies inside the map and the disc of radius
// robot_radius + clearance around p overlaps no blocked map cell SQUARE (StaticMap::
// SquareDistance, exact at any resolution; the outside of the map counts as blocked). Each
// primitive is checked at >= min_samples points, at most min(max_sample_spacing_cells cells,
// 2 clearance) apart along the curve, which makes the robot disc (radius robot_radius)
// collision-free along the whole curve, not only at the samples.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/types.hpp"
#include "stwp/global/disc_test.hpp"
#include "stwp/global/double_integrator.hpp"

namespace stwp {

/// What to do when the start or the goal is in collision.
enum class EndpointPolicy {
  kReject,       ///< kInvalidStart / kInvalidGoal
  kNearestFree,  ///< move it to the nearest free point within nudge_max_distance (reported)
};
/// The names of EndpointPolicy's values: ToString and FromName read only this table.
inline constexpr EnumName<EndpointPolicy> kEndpointPolicyNames[] = {
    {EndpointPolicy::kReject, "reject"},
    {EndpointPolicy::kNearestFree, "nearest_free"},
};
inline const char* ToString(EndpointPolicy value) { return NameOf(kEndpointPolicyNames, value); }

struct HybridAStarOptions {
  // The speed limit on |v| and the per-axis input limit are the robot's v_max and a_max
  // (RobotParams, passed to the constructor), not options.
  int accel_levels = 5;  ///< input values per axis, odd, >= 3 (25 primitives for 5)
  double tau = 0.6;      ///< primitive duration [s], > 0
  double rho = 10.0;     ///< time weight in the edge cost (|u|^2 + rho) tau, > 0
  double epsilon = 1.5;  ///< heuristic weight, >= 1 (1 = plain A*)
  /// Lower bound of the heuristic's T: T >= |dp|_inf / (heuristic_speed_fraction v_max), in
  /// (0, 1]. 1 is the true minimum time (admissible); the reference design writes 0.5, which
  /// doubles the bound and so inflates only the time term. We keep the bound exact and put all the
  /// weighting into epsilon (measured in docs/global.md: shorter paths, fewer expansions).
  double heuristic_speed_fraction = 1.0;
  /// Also bound the cost-to-go from below by rho * d / v_max, where d is the free-space
  /// distance to the goal from one Dijkstra per plan over a coarse grid (8-connected; a coarse
  /// cell is free when any map cell inside it is free; d is the octile distance divided by
  /// 1.0824, its largest excess over the Euclidean, minus a cell diagonal). In rooms and
  /// mazes the straight-line heuristic leads into dead ends; this one does not.
  bool obstacle_heuristic = true;
  /// Coarse cell size [m], >= 0; rounded to a whole number (>= 1) of map cells so coarse
  /// cells are unions of map cells. 0 = derived: max(map cell, 2/3 robot radius,
  /// sqrt(map area / max_coarse_cells)) (0.2 m on a 0.05 m map for a 0.3 m robot, one cell
  /// on a 1 m map).
  double obstacle_heuristic_resolution = 0.0;
  std::int64_t max_coarse_cells = 1000000;  ///< bound of the derived coarse grid, > 0
  /// Position hash cell [m], >= 0. 0 = derived: max(robot radius / 3, sqrt(map area /
  /// max_hash_cells)), or two map cells for a point robot (0.1 m for a 0.3 m robot on maps
  /// up to 40 000 m^2, 0.26 m on a 512 m x 512 m map).
  double resolution = 0.0;
  std::int64_t max_hash_cells = 4000000;  ///< bound of the derived hash grid, > 0
  int velocity_bins = 0;    ///< velocity hash bins per axis over [-v_max, v_max]; 0 = off
  /// Margin [m] beyond the robot radius that every collision sample keeps from the blocked
  /// squares, > 0; samples at most 2 clearance apart then keep the robot disc itself clear
  /// along the whole curve.
  double clearance = 0.05;
  int min_samples = 5;      ///< collision samples per primitive, >= 1
  double max_sample_spacing_cells = 0.5;  ///< max sample spacing in map cells, in (0, 1]
  /// Skip the samples that an earlier lookup certifies free: a point with exact square
  /// distance d certifies the disc of radius d - robot_radius - clearance around it (the
  /// distance is 1-Lipschitz). Same answers as looking up every sample.
  bool distance_certificate = true;
  double shot_distance = 1.0;  ///< try the analytic shot within this distance of the goal [m]
  /// Durations tried for the shot, as multiples of the heuristic's optimal T (all > 0).
  std::vector<double> shot_time_scales = {1.0, 1.5, 2.0, 3.0};
  double min_shot_duration = 0.1;  ///< lower bound of a shot's duration [s], > 0
  EndpointPolicy start_policy = EndpointPolicy::kReject;  ///< start in collision
  EndpointPolicy goal_policy = EndpointPolicy::kReject;   ///< goal in collision
  double nudge_max_distance = 1.0;  ///< search radius of kNearestFree [m], > 0
  /// Before searching, compare the 8-connected components of the map cells that may hold a
  /// free point (free cells whose raw ESDF + half a cell diagonal reaches robot_radius +
  /// clearance; a conservative test: never rejects a reachable goal) and return kNoPath at
  /// once when start and goal do not share one.
  bool connectivity_check = true;
  /// Node pool limit, >= 0. 0 = derived: twice the number of hash keys, within
  /// [200 000, 4 000 000] (every key is closed at most once).
  std::int64_t max_nodes = 0;
  /// When the search has not reached the goal after this many expansions, or ends with the
  /// node pool full or the open list empty, the grid fallback runs (if on). >= 0; 0 =
  /// derived from the map and the query: max(fallback_area / resolution^2,
  /// fallback_expansions_per_step * d / (v_max tau)), d = the obstacle-heuristic distance
  /// from start to goal (at least the straight one): a fixed area's worth of hash cells for
  /// short routes (10 000 on 0.1 m hash cells), and so many expansions per primitive length
  /// of the shortest free route.
  std::int64_t fallback_expansions = 0;
  double fallback_area = 100.0;               ///< [m^2], > 0 (see fallback_expansions)
  double fallback_expansions_per_step = 10.0;  ///< > 0 (see fallback_expansions)
  /// Grid fallback: a shortest 8-connected path over the map cells whose centres are free by
  /// the search's rule (no corner cutting), string-pulled with the search's segment check and
  /// followed by rest-to-rest cubics (a stop at every corner; smoothing removes the stops).
  /// It makes the search complete on the cell graph: when start and goal are connected
  /// through free cell centres the result is kExact.
  bool grid_fallback = true;
  /// Weight w >= 1 on the fallback's A* heuristic (the octile distance and the obstacle
  /// heuristic's coarse field): its cell path is at most about w times the shortest, and on
  /// large maps it expands a band along the route instead of every equally short cell path.
  double fallback_heuristic_weight = 1.2;
  bool record_expansions = false;    ///< keep the expanded nodes for pictures

  /// Returns false and names the first bad field and the violated bound in *error.
  bool IsValid(std::string* error) const;
};

enum class HybridAStarStatus {
  kExact,         ///< reached the goal (analytic shot)
  kApproximate,   ///< search space exhausted; trajectory to the node nearest the goal
  kInvalidStart,  ///< start outside the map, non-finite, too fast, or in collision (kReject)
  kInvalidGoal,   ///< goal outside the map, non-finite or in collision (kReject)
  kNoPath,        ///< start and goal are not connected
  kTimeout,       ///< budget ran out; trajectory to the node nearest the goal so far
};
/// The names of HybridAStarStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<HybridAStarStatus> kHybridAStarStatusNames[] = {
    {HybridAStarStatus::kExact, "exact"},
    {HybridAStarStatus::kApproximate, "approximate"},
    {HybridAStarStatus::kInvalidStart, "invalid_start"},
    {HybridAStarStatus::kInvalidGoal, "invalid_goal"},
    {HybridAStarStatus::kNoPath, "no_path"},
    {HybridAStarStatus::kTimeout, "timeout"},
};
inline const char* ToString(HybridAStarStatus value) {
  return NameOf(kHybridAStarStatusNames, value);
}

/// One expanded node, for pictures.
struct ExpansionRecord {
  Vec2 position = Vec2::Zero();
  Vec2 parent = Vec2::Zero();
};

struct HybridAStarResult {
  HybridAStarStatus status = HybridAStarStatus::kNoPath;
  std::string message;
  PolynomialTrajectory trajectory;  ///< from start_used; ends at goal_used when kExact
  double cost = 0.0;                ///< sum of edge costs (+ the shot's cost)
  std::int64_t expansions = 0;
  std::int64_t nodes_generated = 0;
  double time_s = 0.0;
  Vec2 start_requested = Vec2::Zero(), start_used = Vec2::Zero();
  Vec2 goal_requested = Vec2::Zero(), goal_used = Vec2::Zero();
  bool grid_fallback = false;                   ///< the trajectory comes from the fallback
  bool start_adjusted = false;                  ///< kNearestFree moved the start
  bool goal_adjusted = false;                   ///< kNearestFree moved the goal
  std::vector<ExpansionRecord> expansions_log;  ///< when record_expansions

  /// The search reached the goal (kExact): the trajectory ends at goal_used.
  bool ok() const { return status == HybridAStarStatus::kExact; }
  /// Unlike ok(), also true for a partial trajectory (kApproximate, kTimeout: it ends at the
  /// node nearest the goal), which a caller may still follow.
  bool HasTrajectory() const { return !trajectory.empty(); }
};

class HybridAStar {
 public:
  /// Throws InputError for a null/empty map, invalid options or an invalid robot. The robot
  /// gives the limits: |v| <= robot.v_max, per-axis |u| <= robot.a_max; the disc radius is
  /// the map's (StaticMap::robot_radius, built for the robot). Resolves the derived options
  /// (options() returns the resolved values) and precomputes, once per map, the
  /// connectivity labels, the coarse grid and the fallback's cell grid (O(cells)).
  HybridAStar(std::shared_ptr<const StaticMap> map, const HybridAStarOptions& options = {},
              const RobotParams& robot = RobotParams());

  /// Plans from (start, start_velocity) to goal at rest. Not thread-safe (reuses buffers).
  HybridAStarResult Plan(const Vec2& start, const Vec2& start_velocity, const Vec2& goal,
                         const Budget& budget = Budget());

  /// The search's collision rule for a single point (exact disc-versus-squares test).
  bool IsFree(const Vec2& p) const;
  /// The search's collision rule along a segment (>= min_samples points, spacing rule).
  bool IsSegmentFree(const TrajectorySegment& segment, double speed_bound) const;

  const HybridAStarOptions& options() const { return options_; }
  const RobotParams& robot() const { return robot_; }
  /// The point rule's disc test (its per-cell tables serve other radii: DiscTest::WithRadius).
  const DiscTest& disc_test() const { return disc_; }
  const StaticMap& map() const { return *map_; }

 private:
  struct Node {
    Vec2 p, v, u;
    double g = 0.0, f = 0.0;
    int parent = -1;
    int key = -1;
  };
  struct HeapEntry {
    double f;
    int node;
  };

  bool InMap(const Vec2& p) const {
    return p.x() >= map_min_.x() && p.y() >= map_min_.y() && p.x() < map_max_.x() &&
           p.y() < map_max_.y();
  }
  int PositionCell(const Vec2& p) const;  // -1 outside the hash grid
  int Key(int cell, const Vec2& v) const;
  double Heuristic(const Vec2& p, const Vec2& v, double* duration) const;
  bool TryShot(const Node& node, TrajectorySegment* shot, double* shot_cost) const;
  bool Nudge(const Vec2& p, Vec2* free_point) const;
  void LabelComponents(const std::vector<std::uint8_t>& candidate);  // per raw cell
  bool Connected(const Vec2& a, const Vec2& b) const;
  PolynomialTrajectory Reconstruct(int node) const;
  // Grid fallback from start to goal (both free by IsFree); false when no cell path exists.
  // *cell_expansions: what its grid search expanded.
  bool GridFallback(const Vec2& start, const Vec2& start_velocity, const Vec2& goal,
                    PolynomialTrajectory* trajectory, double* cost,
                    std::int64_t* cell_expansions) const;
  void ResolveDerivedOptions();

  std::shared_ptr<const StaticMap> map_;
  HybridAStarOptions options_;
  RobotParams robot_;
  std::vector<Vec2> inputs_;
  std::vector<double> input_costs_;
  Vec2 goal_ = Vec2::Zero();
  double sample_spacing_ = 0.025;
  double threshold_ = 0.35;  // robot_radius + clearance
  Vec2 map_min_ = Vec2::Zero(), map_max_ = Vec2::Zero();
  // Hash grid.
  Vec2 hash_origin_ = Vec2::Zero();
  int hash_width_ = 0, hash_height_ = 0;
  int num_velocity_keys_ = 1;
  // Per-key search state, valid when keys_[key].stamp == generation_.
  struct KeyState {
    std::uint32_t stamp;  // valid when == generation_
    int node;             // the open or closed node of this key
    std::uint32_t closed;
  };
  struct FreeDeleter {
    void operator()(KeyState* p) const { std::free(p); }
  };
  std::unique_ptr<KeyState[], FreeDeleter> keys_;
  std::size_t num_keys_ = 0;
  std::uint32_t generation_ = 0;
  std::vector<Node> nodes_;
  std::vector<HeapEntry> heap_;
  // Connected components of the cells that may hold a free point, per run of such cells in
  // a row: row iy's runs are [run_row_start_[iy], run_row_start_[iy + 1]), run r covers
  // x in [run_begin_[r], run_end_[r]) and has component run_label_[r]. Empty: no check.
  std::vector<int> run_row_start_, run_begin_, run_end_, run_label_;
  int ComponentOf(int ix, int iy) const;  // -1: not a candidate cell
  // Obstacle heuristic: coarse free mask and the current plan's distance-to-goal field.
  void BuildCoarseGrid();
  void ComputeGoalDistances();
  double GoalDistanceBound(const Vec2& p) const;  // metres; +inf when cut off
  double CoarseGoalDistance(const Vec2& p) const;  // the field's octile value [m]; +inf: cut off
  int coarse_width_ = 0, coarse_height_ = 0;
  std::vector<std::uint8_t> coarse_free_;
  // The distance field is filled lazily (SettleCoarse): a paused Dijkstra.
  using CoarseItem = std::pair<float, int>;
  void SettleCoarse(int cell) const;
  mutable std::vector<float> coarse_distance_;
  mutable std::vector<std::uint8_t> coarse_settled_;
  mutable std::vector<CoarseItem> coarse_heap_;
  int coarse_goal_cell_ = -1;  // goal cell of coarse_distance_ (it depends on nothing else)
  int coarse_factor_ = 1;      // map cells per coarse cell side
  // Map cells whose centres are free by the search's rule (free) or not (occupied): the
  // coarse grid's cells and the fallback's graph.
  OccupancyGrid free_centres_;
  // The fallback's grid search, its arrays kept between plans (allocated at the first one).
  mutable GridPathSearch grid_search_;
  mutable bool grid_search_used_ = false;
  DiscTest disc_;  // the point rule: robot_radius + clearance, exact, O(1) mostly
};

}  // namespace stwp
