#pragma once
// Seeded refinement problems on a map (the EGO-Planner benchmark's kind and the short
// horizon the ST-WP cycle solves): a start and a goal in free space whose straight line runs
// through obstacles of the inflated map while a detour exists, the initial spline along that
// line, and optionally moving obstacles near it. Problem `index` of series `seed` is always
// the same problem.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "stwp/backend/refine_problem.hpp"

namespace stwp::backend {

struct LineProblemOptions {
  double min_length = 4.0;  ///< start-goal distance range [m]; 0 < min <= max
  double max_length = 7.0;
  double v_max = 1.0;  ///< limits of the problem; > 0
  double a_max = 1.0;
  double clearance = 0.5;  ///< s_f of the problem [m]; > 0
  /// Mean distance between consecutive control points of the initial spline [m]; > 0
  /// sets the knot span to spacing / mean speed. 0.4 m is EGO-Planner's own
  /// manager/control_points_distance, so its optimiser and ours see problems of the same
  /// size (a 5.5 m line: 17 control points). 0: use `ts` as given.
  double control_point_spacing = 0.4;
  double ts = 0.4;  ///< knot span [s] when control_point_spacing is 0; > 0
  /// true: rest-to-rest quintic along the line, peak speed speed_fraction * v_max (the
  /// EGO-Planner benchmark); false: constant speed speed_fraction * v_max from the start
  /// (a receding-horizon piece of a longer motion).
  bool rest_to_rest = true;
  double speed_fraction = 0.8;   ///< (0, 1]
  double end_clearance = 0.2;    ///< start/goal wall clearance of the robot disc [m]; >= 0
  bool require_obstacle = true;  ///< the straight line must cross the inflated map
  /// The shortest 8-connected grid detour may be at most this times the straight distance
  /// (inf: any connected pair); > 1. A fixed-duration horizon needs a short detour.
  double max_detour_ratio = std::numeric_limits<double>::infinity();
  int obstacles = 0;            ///< moving obstacles; >= 0
  double obstacle_range = 3.5;  ///< obstacles start within this of the line's midpoint [m]
  double obstacle_min_speed = 0.3, obstacle_max_speed = 1.0;  ///< [m/s], 0 <= min <= max
  double obstacle_radius = 0.3;                               ///< [m], > 0
  int max_attempts = 100000;                                  ///< rejection-sampling attempts; >= 1

  bool IsValid(std::string* error) const;
};

/// Problem `index` of series `seed`. Obstacles never overlap the start at t = 0 or the goal
/// at the end time (safe distance r_robot + r + 0.1 m), so every problem has a chance.
/// Throws InputError for invalid options or when no problem is found in max_attempts.
RefineProblem GenerateLineProblem(std::shared_ptr<const StaticMap> map,
                                  const LineProblemOptions& options, std::uint64_t seed, int index);

}  // namespace stwp::backend
