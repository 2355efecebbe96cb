#pragma once
// Dense check of a finished trajectory (docs/backend.md#after-the-solve-check-re-time-fall-back):
// sampled at most max_sample_spacing apart against the raw map's ESDF (robot disc vs walls),
// against every predicted obstacle at the sample's time, and against v_max / a_max.
#include <string>
#include <vector>

#include "stwp/backend/refine_options.hpp"
#include "stwp/backend/refine_problem.hpp"
#include "stwp/core/bspline.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp::backend {

struct TrajectoryCheck {
  bool checked = false;                 ///< false only for a default-constructed report
  bool wall_free = false;               ///< robot disc keeps wall_margin from every wall
  bool obstacle_free = false;           ///< keeps obstacle_margin from every predicted obstacle
  bool velocity_ok = false;             ///< sampled speed <= v_max (1 + tolerance)
  bool acceleration_ok = false;         ///< acceleration <= a_max (1 + tolerance), exact at knots
  bool start_overlap = false;           ///< the start was already in collision (ignored until free)
  double min_wall_clearance = 0.0;      ///< min over samples of esdf - r_robot [m]
  double min_obstacle_clearance = 0.0;  ///< min surface-to-surface distance [m] (inf: none)
  double max_speed = 0.0;               ///< [m/s]
  double max_acceleration = 0.0;        ///< [m/s^2]
  double first_wall_hit_time = -1.0;    ///< time of the first wall violation, -1 if none
  double first_obstacle_hit_time = -1.0;  ///< time of the first obstacle violation
  int samples = 0;

  bool collision_free() const { return wall_free && obstacle_free; }
  bool within_limits() const { return velocity_ok && acceleration_ok; }
  bool ok() const { return checked && collision_free() && within_limits(); }
  /// One line: "ok" or what failed, with the numbers.
  std::string Describe() const;
};

/// Checks `spline` (cubic) against the problem's map, obstacles and limits.
TrajectoryCheck CheckTrajectory(const UniformBspline& spline, const RefineProblem& problem,
                                const TrajectoryCheckOptions& options);

}  // namespace stwp::backend
