#pragma once
// The global planning step (docs/global.md), reusable by every waypoint generator: hybrid A* on
// the inflated map, then B-spline smoothing and re-timing, then a dense path.
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/bspline.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/global/bspline_smoother.hpp"
#include "stwp/global/hybrid_astar.hpp"

namespace stwp {

struct GlobalPlannerOptions {
  HybridAStarOptions search;         ///< hybrid A*
  BsplineSmootherOptions smoothing;  ///< smoothing and re-timing
  double path_spacing = 0.1;         ///< arc-length spacing of GlobalPlan::path [m], > 0

  /// The parts' IsValid, and what ties them (an error naming the field, never adjusted):
  /// smoothing.min_clearance <= search.clearance / 2 (the search's trajectories keep that
  /// along the whole curve).
  bool IsValid(std::string* error) const;
};

/// A global plan: the re-timed smooth trajectory and its dense path.
struct GlobalPlan {
  HybridAStarStatus status = HybridAStarStatus::kNoPath;  ///< of the search
  std::string message;
  HybridAStarResult search;    ///< the raw search result (kinodynamic trajectory, counts)
  SmoothingSummary smoothing;  ///< what the smoother did
  UniformBspline trajectory;   ///< cubic, starts at search.start_used; empty without a path
  std::vector<Vec2> path;      ///< trajectory resampled every path_spacing metres
  double length = 0.0;         ///< arc length of `path` [m]
  double duration = 0.0;       ///< trajectory duration after re-timing [s]
  double search_time_s = 0.0, smoothing_time_s = 0.0, total_time_s = 0.0;

  /// The goal was reached and the smoothed trajectory passed its clearance check.
  bool ok() const { return status == HybridAStarStatus::kExact && smoothing.ok(); }
  /// Unlike ok(), also true for a partial path (search kApproximate or kTimeout, or a
  /// smoothing that failed its check): something a caller may follow while it replans.
  bool HasPath() const { return !path.empty(); }
};

class GlobalPlanner {
 public:
  /// Throws InputError for a null map, invalid options or an invalid robot. The search and
  /// the smoother both take the robot's v_max and a_max; the disc radius is the map's
  /// (StaticMap::robot_radius, built for the robot).
  GlobalPlanner(std::shared_ptr<const StaticMap> map, const GlobalPlannerOptions& options = {},
                const RobotParams& robot = RobotParams());

  /// Plans from (start, start_velocity) to goal at rest. Not thread-safe.
  GlobalPlan Plan(const Vec2& start, const Vec2& goal, const Vec2& start_velocity = Vec2::Zero(),
                  const Budget& budget = Budget());

  const GlobalPlannerOptions& options() const { return options_; }
  const RobotParams& robot() const { return search_.robot(); }
  const std::shared_ptr<const StaticMap>& map() const { return map_; }
  HybridAStar& search() { return search_; }

 private:
  std::shared_ptr<const StaticMap> map_;
  GlobalPlannerOptions options_;
  HybridAStar search_;
  BsplineSmoother smoother_;
};

}  // namespace stwp
