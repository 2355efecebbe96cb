#include "stwp/core/static_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp {

std::shared_ptr<const StaticMap> StaticMap::Build(OccupancyGrid raw, double robot_radius) {
  if (!std::isfinite(robot_radius) || robot_radius < 0.0) {
    throw InputError("<static map>", "robot_radius", FormatNumber(robot_radius),
                     "must be finite and >= 0");
  }
  if (raw.empty()) throw InputError("<static map>", "raw", "", "empty occupancy grid");
  auto map = std::make_shared<StaticMap>();
  map->robot_radius = robot_radius;
  map->inflated = raw.Inflated(robot_radius);
  map->esdf.Recompute(raw);
  map->esdf_inflated.Recompute(map->inflated);
  map->raw = std::move(raw);
  const OccupancyGrid& g = map->raw;
  map->boundary_row_start.assign(static_cast<std::size_t>(g.height()) + 1, 0);
  for (int iy = 0; iy < g.height(); ++iy) {
    map->boundary_row_start[iy] = static_cast<int>(map->boundary_x.size());
    for (int ix = 0; ix < g.width(); ++ix) {
      if (g.at(ix, iy) == Cell::kFree) continue;
      const bool edge_of_free = (g.InBounds(ix - 1, iy) && !g.IsBlocked(ix - 1, iy)) ||
                                (g.InBounds(ix + 1, iy) && !g.IsBlocked(ix + 1, iy)) ||
                                (g.InBounds(ix, iy - 1) && !g.IsBlocked(ix, iy - 1)) ||
                                (g.InBounds(ix, iy + 1) && !g.IsBlocked(ix, iy + 1));
      if (edge_of_free) map->boundary_x.push_back(ix);
    }
  }
  map->boundary_row_start[g.height()] = static_cast<int>(map->boundary_x.size());
  return map;
}

bool StaticMap::SegmentClear(const Vec2& a, const Vec2& b, double clearance) const {
  const double step = 0.5 * esdf.resolution();
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 1; k <= n; ++k) {
    if (esdf.Distance(a + (b - a) * (static_cast<double>(k) / n)) < clearance) return false;
  }
  return true;
}

namespace {
// At a free centre the raw ESDF exceeds the exact square distance by at most
// (1/sqrt(2) - 1/2) cells; at a blocked centre it is <= 0 = the exact value.
constexpr double kCentreExcessCells = 0.20710678118654757;

struct Corners {
  double f[4];
  Vec2 c[4];
  bool free[4];
};

// The four cell centres around p (those of the bilinear cell) and their raw ESDF values;
// `with_state` also fills `free`.
Corners CornersAround(const StaticMap& map, const Vec2& p, bool with_state) {
  const Esdf& esdf = map.esdf;
  const double res = esdf.resolution();
  const int bx = static_cast<int>(std::floor((p.x() - esdf.origin().x()) / res - 0.5));
  const int by = static_cast<int>(std::floor((p.y() - esdf.origin().y()) / res - 0.5));
  Corners k;
  int i = 0;
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx, ++i) {
      const int x = bx + dx, y = by + dy;
      k.f[i] = esdf.CellDistance(x, y);
      k.c[i] = esdf.origin() + res * Vec2(x + 0.5, y + 0.5);
      k.free[i] = with_state && !map.raw.IsBlocked(x, y);
    }
  }
  return k;
}

}  // namespace

double StaticMap::SquareDistanceLowerBound(const Vec2& p) const {
  if (!AllFinite(p) || !raw.InBoundsWorld(p)) return 0.0;
  const Corners k = CornersAround(*this, p, false);
  double lower = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) lower = std::max(lower, k.f[i] - (k.c[i] - p).norm());
  return lower - kCentreExcessCells * esdf.resolution();
}

double StaticMap::SquareDistanceUpperBound(const Vec2& p) const {
  if (!AllFinite(p) || !raw.InBoundsWorld(p)) return 0.0;
  if (raw.IsBlockedWorld(p)) return 0.0;
  const Corners k = CornersAround(*this, p, true);
  double upper = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    // A blocked centre's square is at most |p - c| away; a free centre's exact value is at
    // most its ESDF value.
    upper = std::min(upper, (k.free[i] ? std::max(k.f[i], 0.0) : 0.0) + (k.c[i] - p).norm());
  }
  const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
  return std::min({upper, p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
}

namespace {

// Smallest distance from p to a blocked square among the cells within `reach` of p, started
// at `best` (the distance to the outside of the grid); stops as soon as a value below `stop`
// is found (stop = -inf: never). Uses the boundary index when the map has one.
double ScanSquares(const StaticMap& map, const Vec2& p, double reach, double best, double stop) {
  const OccupancyGrid& raw = map.raw;
  const double res = raw.resolution();
  const Vec2 lo = raw.min_corner();
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - reach - lo.x()) / res)));
  const int x1 =
      std::min(raw.width() - 1, static_cast<int>(std::floor((p.x() + reach - lo.x()) / res)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - reach - lo.y()) / res)));
  const int y1 =
      std::min(raw.height() - 1, static_cast<int>(std::floor((p.y() + reach - lo.y()) / res)));
  const double half = 0.5 * res;
  const bool indexed = static_cast<int>(map.boundary_row_start.size()) == raw.height() + 1;
  const std::vector<Cell>& cells = raw.cells();
  for (int iy = y0; iy <= y1; ++iy) {
    const double dy = std::max(0.0, std::abs(p.y() - (lo.y() + (iy + 0.5) * res)) - half);
    if (dy >= best) continue;
    auto visit = [&](int ix) {
      const double dx = std::max(0.0, std::abs(p.x() - (lo.x() + (ix + 0.5) * res)) - half);
      if (dx < best) best = std::min(best, std::hypot(dx, dy));
    };
    if (indexed) {
      const auto first = map.boundary_x.begin() + map.boundary_row_start[iy];
      const auto last = map.boundary_x.begin() + map.boundary_row_start[iy + 1];
      for (auto it = std::lower_bound(first, last, x0); it != last && *it <= x1; ++it) {
        visit(*it);
        if (best < stop) return best;
      }
    } else {
      const Cell* row = cells.data() + static_cast<std::size_t>(iy) * raw.width();
      for (int ix = x0; ix <= x1; ++ix) {
        if (row[ix] == Cell::kFree) continue;
        visit(ix);
        if (best < stop) return best;
      }
    }
  }
  return best;
}

}  // namespace

double StaticMap::SquareDistance(const Vec2& p, double cutoff) const {
  if (!AllFinite(p) || !raw.InBoundsWorld(p) || raw.IsBlockedWorld(p)) return 0.0;
  const double lower = SquareDistanceLowerBound(p);
  if (lower >= cutoff) return lower;
  const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
  const double edge = std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
  const double best = ScanSquares(*this, p, std::min(edge, cutoff), edge,
                                  -std::numeric_limits<double>::infinity());
  return best < cutoff ? best : std::max(cutoff, lower);
}

bool StaticMap::DiscClear(const Vec2& p, double radius) const {
  if (!AllFinite(p) || !raw.InBoundsWorld(p) || raw.IsBlockedWorld(p)) return radius <= 0.0;
  if (SquareDistanceLowerBound(p) >= radius) return true;
  if (SquareDistanceUpperBound(p) < radius) return false;
  const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
  const double edge = std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
  if (edge < radius) return false;
  return ScanSquares(*this, p, radius, edge, radius) >= radius;
}

double StaticMap::SightClearance(const Vec2& from, double wanted) const {
  return std::max(0.0, std::min(wanted, esdf.Distance(from)));
}

}  // namespace stwp
