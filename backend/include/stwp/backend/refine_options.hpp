#pragma once
// Options shared by both refiners (the problem they solve is the same; only the solver
// differs). Every number is a default of the reference design or tuned on the map1 problems
// (docs/backend.md#the-problem, #deviations-from-the-reference-design).
#include <string>

#include "stwp/core/enum_names.hpp"

namespace stwp::backend {

/// Static collision model.
enum class StaticCollisionModel {
  kPairs,  ///< EGO-Planner {p, v} pairs from a grid A* (no ESDF needed)
  kEsdf,   ///< ESDF clearance of each control point
};
/// The names of StaticCollisionModel's values: ToString and FromName read only this table.
inline constexpr EnumName<StaticCollisionModel> kStaticCollisionModelNames[] = {
    {StaticCollisionModel::kPairs, "pairs"},
    {StaticCollisionModel::kEsdf, "esdf"},
};
inline const char* ToString(StaticCollisionModel value) {
  return NameOf(kStaticCollisionModelNames, value);
}
/// "pairs" | "esdf"; false otherwise.
bool StaticCollisionModelFromString(const std::string& name, StaticCollisionModel* model);

/// Weights of the cost terms (lambda in docs/backend.md#the-problem). Ipopt uses only smoothness
/// and fitness: the others become hard constraints there.
struct CostWeights {
  double smoothness = 1.0;  ///< lambda_s, jerk differences; > 0
  /// lambda_c, {p, v} pairs; >= 0. Far above the reference 0.5-1.5: a stiff penalty keeps the
  /// control points within millimetres of s_f, so the Ceres optimum is Ipopt's
  /// hard-constraint optimum (smoothness within a few percent, docs/backend.md).
  double static_collision = 32.0;
  double esdf_clearance = 32.0;    ///< ESDF clearance (kEsdf model); >= 0
  double dynamic_clearance = 4.0;  ///< predicted-obstacle clearance; >= 0
  double velocity = 4.0;           ///< lambda_f for velocity control points; >= 0
  double acceleration = 4.0;       ///< lambda_f for acceleration control points; >= 0
  double fitness = 0.1;            ///< fit to RefineProblem::reference_points; >= 0

  bool IsValid(std::string* error) const;
};

/// EGO-style pair generation (the polygon walk and the grid A* around each run).
struct CollisionPairOptions {
  double walk_step = 0.5;      ///< polygon walk step in cells of the inflated grid; (0, 1]
  /// A* window margin around a run [m]; > 0. A window without a path is searched to
  /// exhaustion before it grows: on the 200 map1 problems a 2 m margin did that in 25 of 294
  /// searches (43 % of all expansions); from 4 m on none do, and the paths are the same.
  double window_margin = 4.0;
  int window_growths = 3;      ///< no detour: double the margin and retry this often; >= 0
  int max_expansions = 50000;  ///< A* expansion budget per search; >= 1
  /// Weight of the A* heuristic; >= 1. The detour only gives the pairs their direction, so
  /// a weighted search (a path within this factor of the shortest) is enough.
  double heuristic_weight = 2.0;
  /// Longest walk from a point to the obstacle surface along the ESDF gradient [m] (along an
  /// A* direction the walk reaches as far as the A* path); > 0.
  double max_surface_search = 3.0;

  bool IsValid(std::string* error) const;
};

/// Dense check of a finished trajectory against map, predicted obstacles and limits.
struct TrajectoryCheckOptions {
  double max_sample_spacing = 0.02;  ///< largest distance between samples [m]; > 0
  double max_sample_dt = 0.05;       ///< largest time between samples [s]; > 0
  double wall_margin = 0.0;          ///< required robot-surface-to-wall distance [m]; >= 0
  double obstacle_margin = 0.0;      ///< required surface-to-surface obstacle distance [m]
  double limit_tolerance = 0.02;     ///< relative slack on v_max and a_max; >= 0
  /// When the start itself is in collision (robot already too close), ignore collisions
  /// until the curve first becomes free, so an escape is not rejected. Reported.
  bool ignore_initial_overlap = true;

  bool IsValid(std::string* error) const;
};

struct RefineOptions {
  CostWeights weights;
  StaticCollisionModel static_model = StaticCollisionModel::kPairs;
  CollisionPairOptions pairs;
  TrajectoryCheckOptions check;
  /// Safe distance to a predicted obstacle: r_robot + r_obstacle + dynamic_margin [m]; >= 0.
  double dynamic_margin = 0.2;
  /// s of the dynamic clearance penalty [m]; > 0.
  double dynamic_penalty_scale = 0.5;
  /// A curve sample gets a dynamic term for an obstacle when it comes within safe distance
  /// + this [m] of its prediction (checked again after every solve); >= 0.
  double dynamic_activation = 0.5;
  /// Largest time between dynamic-clearance samples [s]; > 0. The curve is sampled
  /// ceil(ts / this) times per knot span.
  double dynamic_sample_dt = 0.2;
  /// Samples per knot span for a problem of span ts.
  int DynamicSamplesPerSpan(double ts) const;
  /// Rebound restarts: new collisions after a solve add pairs and restart; >= 0.
  int max_rebounds = 20;
  /// When the converged curve still collides or exceeds a limit, double the weights of the
  /// violated terms and re-solve at most this often; >= 0.
  int max_weight_doublings = 5;
  /// The weights are tuned at this knot span [s]; > 0. With scale_weights_with_ts, a
  /// problem of another span gets each term weighted so that it stays the same physical
  /// integral: jerk^2 dt (x (ref/ts)^5), excess velocity^2 dt (x ref/ts), excess
  /// acceleration^2 dt (x (ref/ts)^3), penalty dt for the collision terms (x ts/ref). Without
  /// it a 0.1 s span would weight smoothness 1000 times less than a 0.4 s span.
  double reference_ts = 0.4;
  bool scale_weights_with_ts = true;
  /// Slow the result down uniformly when it exceeds v_max or a_max.
  bool retime = true;
  /// Fallbacks when the refined curve fails the dense check.
  bool fallback_to_initial = true;
  bool fallback_to_quintic = true;

  bool IsValid(std::string* error) const;
};

}  // namespace stwp::backend
