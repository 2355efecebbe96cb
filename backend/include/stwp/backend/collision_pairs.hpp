#pragma once
// EGO-Planner style {p, v} pair generation
// (docs/backend.md#collision-pairs-rebound-weight-doubling): walk the control polygon, find the
// runs that lie inside obstacles of the inflated grid, run the grid A* (core GridPathSearch, in
// a window around the run) from the free point before each run to the free point after it, and give every colliding control point Q a pair:
// v = unit direction from Q to where the A* path crosses the plane through Q normal to the
// local tangent, p = the obstacle surface point on that ray.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "stwp/backend/refine_options.hpp"
#include "stwp/backend/refine_problem.hpp"
#include "stwp/backend/static_collision_term.hpp"
#include "stwp/core/bspline.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp::backend {

/// A stretch of the control polygon inside obstacles.
struct PolygonRun {
  Vec2 entry = Vec2::Zero();  ///< last free sample before the run
  Vec2 exit = Vec2::Zero();   ///< first free sample after it
  int entry_segment = -1;     ///< segment (Q_i -> Q_{i+1}) holding the entry sample
  int exit_segment = -1;      ///< segment holding the exit sample
};

struct PairBuildStats {
  int runs = 0;            ///< colliding polygon runs found
  int astar_failures = 0;  ///< runs whose A* found no detour (gradient fallback used)
  int pairs_added = 0;
  int astar_expansions = 0;
};

class CollisionPairBuilder {
 public:
  /// `map` must outlive the builder; the inflated grid is the collision model. `search`, when
  /// given, is the search scratch to use (it must outlive the builder): a refiner keeps one
  /// across calls so the A* memory is allocated once, not per refinement.
  CollisionPairBuilder(const StaticMap* map, const CollisionPairOptions& options,
                       GridPathSearch* search = nullptr);
  CollisionPairBuilder(const CollisionPairBuilder&) = delete;  // search_ may point into itself
  CollisionPairBuilder& operator=(const CollisionPairBuilder&) = delete;

  /// True when q lies in a blocked cell of the inflated grid (outside counts as blocked).
  bool InCollision(const Vec2& q) const;

  /// Runs of the polygon q (2 x n) inside obstacles. A polygon that starts or ends inside
  /// gives a run without entry / exit (entry_segment or exit_segment = -1).
  std::vector<PolygonRun> FindRuns(const Eigen::Matrix2Xd& q) const;

  /// Adds pairs for the free control points (layout) inside obstacles that are "new": no
  /// existing pair still sees them behind its plane ((Q - p) . v < 0). Runs without an
  /// interior free control point give their pair to the free end points of the run's
  /// segments that have no pair of a similar direction yet. Returns the number of pairs
  /// added; 0 after a solve means "no new collision" (the rebound test).
  int AddPairs(const Eigen::Matrix2Xd& q, const ControlLayout& layout,
               std::vector<CollisionPair>* pairs, PairBuildStats* stats = nullptr);

  /// Pairs from a dense curve check: for every sample of `spline` closer than `clearance`
  /// to the inflated surface (or inside), a pair along the ESDF gradient for the free
  /// control points of its segment that have no pair with a similar direction. Used after
  /// convergence when the curve, not the polygon, still collides.
  int AddPairsFromCurve(const UniformBspline& spline, const ControlLayout& layout,
                        double sample_spacing, std::vector<CollisionPair>* pairs);

 private:
  // Direction out of an obstacle for the point q with tangent t, from the A* path (may be
  // empty), and the distance to the path's crossing; false when no direction was found.
  bool DirectionFromPath(const Vec2& q, const Vec2& tangent, const std::vector<Vec2>& path, Vec2* v,
                         double* distance) const;
  // Surface point from q (inside) along v: the first inflated-free point, refined by
  // bisection. False when none within max_distance.
  bool SurfacePoint(const Vec2& q, const Vec2& v, double max_distance, Vec2* p) const;
  // Fallback direction: the ESDF gradient (points out of obstacles).
  bool GradientDirection(const Vec2& q, Vec2* v) const;
  // Whether some pair of control point j has a direction within ~25 degrees of v.
  static bool HasSimilarPair(const std::vector<CollisionPair>& pairs, int j, const Vec2& v);

  const StaticMap* map_;
  CollisionPairOptions options_;
  GridPathSearch own_search_;  // used when no external scratch was given
  GridPathSearch* search_;
};

}  // namespace stwp::backend
