#include "stwp/backend/collision_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp::backend {

namespace {
// Directions closer than this (cosine) count as the same obstacle side.
constexpr double kSimilarDirectionCos = 0.9;
}  // namespace

CollisionPairBuilder::CollisionPairBuilder(const StaticMap* map,
                                           const CollisionPairOptions& options,
                                           GridPathSearch* search)
    : map_(map), options_(options), search_(search != nullptr ? search : &own_search_) {}

bool CollisionPairBuilder::InCollision(const Vec2& q) const {
  return map_->inflated.IsBlockedWorld(q);
}

std::vector<PolygonRun> CollisionPairBuilder::FindRuns(const Eigen::Matrix2Xd& q) const {
  std::vector<PolygonRun> runs;
  const int n = static_cast<int>(q.cols());
  if (n == 0) return runs;
  const double step = options_.walk_step * map_->inflated.resolution();
  bool inside = false;
  PolygonRun run;
  Vec2 last_free = q.col(0);
  int last_free_segment = 0;
  auto visit = [&](const Vec2& p, int segment, bool first) {
    const bool blocked = InCollision(p);
    if (blocked && !inside) {
      run = PolygonRun();
      if (first) {
        run.entry = p;
        run.entry_segment = -1;
      } else {
        run.entry = last_free;
        run.entry_segment = last_free_segment;
      }
      inside = true;
    } else if (!blocked && inside) {
      run.exit = p;
      run.exit_segment = segment;
      runs.push_back(run);
      inside = false;
    }
    if (!blocked) {
      last_free = p;
      last_free_segment = segment;
    }
  };
  for (int i = 0; i + 1 < n; ++i) {
    const Vec2 a = q.col(i), b = q.col(i + 1);
    const int m = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 0; k < m; ++k)
      visit(a + (b - a) * (static_cast<double>(k) / m), i, i == 0 && k == 0);
  }
  visit(q.col(n - 1), n - 1, n == 1);
  if (inside) {
    run.exit = q.col(n - 1);
    run.exit_segment = -1;
    runs.push_back(run);
  }
  return runs;
}

bool CollisionPairBuilder::DirectionFromPath(const Vec2& q, const Vec2& tangent,
                                             const std::vector<Vec2>& path, Vec2* v,
                                             double* distance) const {
  if (path.size() < 2 || tangent.squaredNorm() < 1e-18) return false;
  const Vec2 t = tangent.normalized();
  double prev = (path[0] - q).dot(t);
  for (size_t k = 1; k < path.size(); ++k) {
    const double cur = (path[k] - q).dot(t);
    if (prev < 0.0 && cur >= 0.0) {
      const double u = prev / (prev - cur);
      const Vec2 cross = path[k - 1] + u * (path[k] - path[k - 1]);
      const Vec2 d = cross - q;
      if (d.norm() < 1e-6) return false;
      *v = d.normalized();
      *distance = d.norm();
      return true;
    }
    prev = cur;
  }
  return false;
}

bool CollisionPairBuilder::GradientDirection(const Vec2& q, Vec2* v) const {
  Vec2 g = Vec2::Zero();
  map_->esdf.DistanceWithGradient(q, &g);
  if (!g.allFinite() || g.norm() < 1e-9) return false;
  *v = g.normalized();
  return true;
}

bool CollisionPairBuilder::SurfacePoint(const Vec2& q, const Vec2& v, double max_distance,
                                        Vec2* p) const {
  const double step = 0.5 * map_->inflated.resolution();
  if (!InCollision(q)) {
    *p = q;
    return true;
  }
  for (double s = step; s <= max_distance + step; s += step) {
    if (InCollision(q + s * v)) continue;
    double lo = s - step, hi = s;  // blocked at lo, free at hi
    for (int it = 0; it < 6; ++it) {
      const double mid = 0.5 * (lo + hi);
      (InCollision(q + mid * v) ? lo : hi) = mid;
    }
    *p = q + hi * v;
    return true;
  }
  return false;
}

bool CollisionPairBuilder::HasSimilarPair(const std::vector<CollisionPair>& pairs, int j,
                                          const Vec2& v) {
  for (const CollisionPair& pair : pairs) {
    if (pair.control_index == j && pair.v.dot(v) > kSimilarDirectionCos) return true;
  }
  return false;
}

int CollisionPairBuilder::AddPairs(const Eigen::Matrix2Xd& q, const ControlLayout& layout,
                                   std::vector<CollisionPair>* pairs, PairBuildStats* stats) {
  PairBuildStats local_stats;
  PairBuildStats& st = stats != nullptr ? *stats : local_stats;
  const int n = static_cast<int>(q.cols());
  const OccupancyGrid& grid = map_->inflated;
  const std::vector<PolygonRun> runs = FindRuns(q);
  int added = 0;
  for (const PolygonRun& run : runs) {
    ++st.runs;
    const int a = run.entry_segment < 0 ? 0 : run.entry_segment;
    const int b = run.exit_segment < 0 ? n - 1 : run.exit_segment;
    // Colliding free control points of the run that no existing pair already handles.
    std::vector<int> interior_free;
    std::vector<int> fresh;
    for (int j = a + 1; j <= b && j < n; ++j) {
      if (!layout.IsFree(j) || !InCollision(q.col(j))) continue;
      interior_free.push_back(j);
      bool handled = false;
      for (const CollisionPair& pair : *pairs) {
        if (pair.control_index == j && PairGap(pair, q.col(j)) < 0.0) {
          handled = true;
          break;
        }
      }
      if (!handled) fresh.push_back(j);
    }
    // A run between two control points (or next to the fixed ends): the segment's free end
    // points carry the pair of the run's midpoint.
    std::vector<int> carriers;
    if (interior_free.empty()) {
      for (int j : {a, a + 1, b, b + 1}) {
        if (j >= 0 && j < n && layout.IsFree(j) &&
            std::find(carriers.begin(), carriers.end(), j) == carriers.end()) {
          carriers.push_back(j);
        }
      }
      if (carriers.empty()) continue;
    } else if (fresh.empty()) {
      continue;
    }

    // Detour around the run.
    std::vector<Vec2> path;
    if (run.entry_segment >= 0 && run.exit_segment >= 0) {
      Vec2 lo = run.entry.cwiseMin(run.exit), hi = run.entry.cwiseMax(run.exit);
      for (int j : fresh) {
        lo = lo.cwiseMin(Vec2(q.col(j)));
        hi = hi.cwiseMax(Vec2(q.col(j)));
      }
      // A window too small for the detour (a long wall) is grown until it covers the map.
      // The path is the cells' centres (start and goal cells included).
      GridSearchOptions search;
      search.heuristic_weight = options_.heuristic_weight;
      double margin = options_.window_margin;
      for (int growth = 0; growth <= options_.window_growths; ++growth, margin *= 2.0) {
        search.window_lo = grid.WorldToCell(lo - Vec2::Constant(margin));
        search.window_hi = grid.WorldToCell(hi + Vec2::Constant(margin));
        const GridPathResult r =
            search_->Find(grid, run.entry, run.exit,
                          Budget(std::numeric_limits<double>::infinity(), options_.max_expansions),
                          search);
        st.astar_expansions += static_cast<int>(r.expansions);
        if (r.ok()) {
          for (const Vec2i& c : r.cells) path.push_back(grid.CellToWorld(c.x(), c.y()));
          break;
        }
        const bool whole_map = search.window_lo.x() <= 0 && search.window_lo.y() <= 0 &&
                               search.window_hi.x() >= grid.width() - 1 &&
                               search.window_hi.y() >= grid.height() - 1;
        if (r.status != GridPathStatus::kNoPath || whole_map) break;
      }
    }
    if (path.empty()) ++st.astar_failures;

    auto make_pair = [&](const Vec2& point, const Vec2& tangent, Vec2* v, Vec2* p) {
      double reach = 0.0;
      if (DirectionFromPath(point, tangent, path, v, &reach) && SurfacePoint(point, *v, reach, p)) {
        return true;
      }
      return GradientDirection(point, v) && SurfacePoint(point, *v, options_.max_surface_search, p);
    };
    if (!interior_free.empty()) {
      for (int j : fresh) {
        Vec2 tangent = Vec2(q.col(std::min(j + 1, n - 1))) - Vec2(q.col(std::max(j - 1, 0)));
        if (tangent.squaredNorm() < 1e-18) tangent = run.exit - run.entry;
        Vec2 v, p;
        if (!make_pair(q.col(j), tangent, &v, &p)) continue;
        pairs->push_back({j, p, v});
        ++added;
      }
    } else {
      // Midpoint of the run on the polygon: the deepest blocked sample is not needed, the
      // pair's plane only has to separate the segment from the obstacle.
      const Vec2 mid = 0.5 * (run.entry + run.exit);
      Vec2 point = mid;
      if (!InCollision(point)) {
        // The midpoint of a bent run can be free; use the nearest blocked sample instead.
        const Vec2 d = run.exit - run.entry;
        for (int k = 1; k < 16 && !InCollision(point); ++k) point = run.entry + d * (k / 16.0);
        if (!InCollision(point)) continue;
      }
      Vec2 v, p;
      if (!make_pair(point, run.exit - run.entry, &v, &p)) continue;
      for (int j : carriers) {
        if (HasSimilarPair(*pairs, j, v)) continue;
        pairs->push_back({j, p, v});
        ++added;
      }
    }
  }
  st.pairs_added += added;
  return added;
}

int CollisionPairBuilder::AddPairsFromCurve(const UniformBspline& spline,
                                            const ControlLayout& layout, double sample_spacing,
                                            std::vector<CollisionPair>* pairs) {
  const int n = spline.num_control_points();
  const double ts = spline.ts();
  const double duration = spline.duration();
  const double vmax = std::max(spline.MaxVelocityControlNorm(), 1e-6);
  const double dt = std::min(ts, sample_spacing / vmax);
  // Worst (lowest clearance) colliding sample of each segment.
  std::vector<double> worst(std::max(n - 3, 0), std::numeric_limits<double>::infinity());
  std::vector<Vec2> worst_point(worst.size(), Vec2::Zero());
  const int steps = static_cast<int>(std::ceil(duration / dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(k * dt, duration);
    const Vec2 x = spline.Evaluate(t);
    if (!InCollision(x)) continue;
    const int seg = std::clamp(static_cast<int>(std::floor(t / ts)), 0, n - 4);
    const double d = map_->esdf.Distance(x);
    if (d < worst[seg]) {
      worst[seg] = d;
      worst_point[seg] = x;
    }
  }
  int added = 0;
  for (int seg = 0; seg < static_cast<int>(worst.size()); ++seg) {
    if (!std::isfinite(worst[seg])) continue;
    Vec2 v, p;
    if (!GradientDirection(worst_point[seg], &v) ||
        !SurfacePoint(worst_point[seg], v, options_.max_surface_search, &p)) {
      continue;
    }
    for (int j = seg; j < seg + 4; ++j) {
      if (!layout.IsFree(j) || HasSimilarPair(*pairs, j, v)) continue;
      pairs->push_back({j, p, v});
      ++added;
    }
  }
  return added;
}

}  // namespace stwp::backend
