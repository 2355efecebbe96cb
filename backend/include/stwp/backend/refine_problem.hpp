#pragma once
// The input of a B-spline refinement (docs/backend.md#the-problem): the initial cubic spline (from
// the front-end, or any curve, possibly through obstacles), the known static map, the predicted
// dynamic obstacles, the kinematic limits and the wall clearance.
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/bspline.hpp"
#include "stwp/core/obstacle.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"

namespace stwp::backend {

/// Speed and acceleration limits of the robot (norms, not per axis).
struct KinematicLimits {
  double v_max = 1.0;  ///< [m/s], > 0
  double a_max = 1.0;  ///< [m/s^2], > 0
};

struct RefineProblem {
  /// Static world: raw + inflated grids and their ESDFs; the robot radius comes from here.
  std::shared_ptr<const StaticMap> map;
  /// Initial cubic B-spline; its first and last three control points are kept fixed (they
  /// fix position, velocity and acceleration at both ends). At least 4 control points.
  UniformBspline initial;
  /// Predicted obstacles: positions at the spline's t = 0, constant velocity
  /// (Obstacle::PositionAt); radius > 0.
  std::vector<Obstacle> obstacles;
  KinematicLimits limits;
  /// s_f: desired distance of the control points beyond the inflated obstacle surface [m].
  double clearance = 0.5;
  /// Optional front-end path to stay near (fitness term): points and their spline times,
  /// the same length, times within [0, initial.duration()]. Empty = no fitness term.
  std::vector<Vec2> reference_points;
  std::vector<double> reference_times;

  /// Returns false and names the first bad field and value in *error.
  bool IsValid(std::string* error) const;
};

/// Which control points the optimiser may move: all but the first and last three.
struct ControlLayout {
  int num_points = 0;
  int first_free = 3;
  int last_free = -1;  ///< inclusive; last_free < first_free when nothing is free

  explicit ControlLayout(int n) : num_points(n), first_free(3), last_free(n - 4) {}
  int num_free() const { return last_free >= first_free ? last_free - first_free + 1 : 0; }
  bool IsFree(int j) const { return j >= first_free && j <= last_free; }
};

}  // namespace stwp::backend
