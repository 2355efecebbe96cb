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
  if (radius == 0.0) return SweepClear(p, p, 0.0);  // a point outside the blocked region
  if (!AllFinite(p) || !raw.InBoundsWorld(p) || raw.IsBlockedWorld(p)) return radius <= 0.0;
  if (SquareDistanceLowerBound(p) >= radius) return true;
  if (SquareDistanceUpperBound(p) < radius) return false;
  const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
  const double edge = std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
  if (edge < radius) return false;
  return ScanSquares(*this, p, radius, edge, radius) >= radius;
}

double StaticMap::SightClearance(const Vec2& from, double wanted) const {
  if (!(wanted > 0.0)) return 0.0;
  return std::max(0.0, std::min(wanted, SquareDistance(from, wanted)));
}

// ---- The disc sweep (docs/core-maps.md#disc-sweep) ----
//
// The segment is p(t) = a + t (b - a), t in [0, 1]. The disc at p(t) overlaps the open
// square S exactly when p(t) lies in the open set S grown by the radius: the union of S
// grown along x, S grown along y (open boxes) and the four open corner discs. Each piece
// meets the line in an open t-interval (closed form), so the first contact with a square is
// the smallest left end among its pieces; the disc is clear up to and including it.

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Open t-interval where lo < a + t d < hi; empty (lo >= hi) when it never is.
void OpenSlab(double a, double d, double lo, double hi, double* t_lo, double* t_hi) {
  if (d == 0.0) {
    if (lo < a && a < hi) {
      *t_lo = -kInfinity;
      *t_hi = kInfinity;
    } else {
      *t_lo = kInfinity;
      *t_hi = -kInfinity;
    }
    return;
  }
  const double u = (lo - a) / d, v = (hi - a) / d;
  *t_lo = std::min(u, v);
  *t_hi = std::max(u, v);
}

struct Sweep {
  Vec2 a, d;     // p(t) = a + t d
  double r = 0.0;
  double r2 = 0.0;
  double dd = 0.0;  // |d|^2

  // Smallest left end, within [t0, t1], of the open t-intervals where the disc overlaps the
  // open square [x0, x1] x [y0, y1]: +inf when it does not there; t0 - 1 when p(t0) itself
  // overlaps (the interval's left end lies before t0). Radius 0 also counts a segment running
  // along the square's right (top) edge when the cell on that side is blocked too
  // (`right_blocked`, `top_blocked`): that edge lies inside the blocked region.
  double Contact(double x0, double x1, double y0, double y1, double t0, double t1,
                 bool right_blocked, bool top_blocked) const {
    double best = kInfinity;
    auto take = [&](double lo, double hi) {
      if (lo < hi && lo < t1 && hi > t0) best = std::min(best, lo < t0 ? t0 - 1.0 : lo);
    };
    double ax, bx, ay, by;
    OpenSlab(a.x(), d.x(), x0 - r, x1 + r, &ax, &bx);
    OpenSlab(a.y(), d.y(), y0, y1, &ay, &by);
    take(std::max(ax, ay), std::min(bx, by));
    if (r == 0.0) {
      if (right_blocked && d.x() == 0.0 && a.x() == x1) take(ay, by);
      if (top_blocked && d.y() == 0.0 && a.y() == y1) {
        OpenSlab(a.x(), d.x(), x0, x1, &ax, &bx);
        take(ax, bx);
      }
    } else {
      OpenSlab(a.x(), d.x(), x0, x1, &ax, &bx);
      OpenSlab(a.y(), d.y(), y0 - r, y1 + r, &ay, &by);
      take(std::max(ax, ay), std::min(bx, by));
      const double cx[2] = {x0, x1}, cy[2] = {y0, y1};
      for (double x : cx) {
        for (double y : cy) {
          // |m + t d|^2 < r^2 with m = a - corner: dd t^2 + 2 h t + c < 0.
          const Vec2 m(a.x() - x, a.y() - y);
          const double h = m.dot(d), c = m.squaredNorm() - r2;
          if (dd == 0.0) {
            if (c < 0.0) take(-kInfinity, kInfinity);
            continue;
          }
          const double disc = h * h - dd * c;
          if (!(disc > 0.0)) continue;
          const double root = std::sqrt(disc);
          take((-h - root) / dd, (-h + root) / dd);
        }
      }
    }
    return best;
  }
};

// First contact in [t0, t1] with the blocked squares of `map` near the piece p(t0) -> p(t1)
// (as Sweep::Contact; +inf when none). With `indexed`, only the boundary cells are looked at:
// that is exact when the disc at p(t0) is clear and the radius is > 0 (a connected open
// capsule holding a free point that meets a blocked square meets the boundary of the blocked
// region, which lies on boundary cells). `first`: return at the first contact found.
double PieceContact(const StaticMap& map, const Sweep& s, double t0, double t1, bool indexed,
                    bool first) {
  const OccupancyGrid& raw = map.raw;
  const double res = raw.resolution();
  const Vec2 lo = raw.min_corner();
  const Vec2 p0 = s.a + t0 * s.d, p1 = s.a + t1 * s.d;
  auto cell_lo = [&](double v, double o) { return static_cast<int>(std::floor((v - o) / res)); };
  // One cell more below and to the left: the cell whose right / top edge the piece runs along
  // (radius 0), and rounding of the floor at a cell edge.
  const int x0 = std::max(0, cell_lo(std::min(p0.x(), p1.x()) - s.r, lo.x()) - 1);
  const int x1 = std::min(raw.width() - 1, cell_lo(std::max(p0.x(), p1.x()) + s.r, lo.x()));
  const int y0 = std::max(0, cell_lo(std::min(p0.y(), p1.y()) - s.r, lo.y()) - 1);
  const int y1 = std::min(raw.height() - 1, cell_lo(std::max(p0.y(), p1.y()) + s.r, lo.y()));
  double best = kInfinity;
  const std::vector<Cell>& cells = raw.cells();
  for (int iy = y0; iy <= y1; ++iy) {
    const double sy0 = lo.y() + iy * res, sy1 = lo.y() + (iy + 1) * res;
    auto visit = [&](int ix) {
      const bool right = s.r == 0.0 && raw.InBounds(ix + 1, iy) && raw.IsBlocked(ix + 1, iy);
      const bool top = s.r == 0.0 && raw.InBounds(ix, iy + 1) && raw.IsBlocked(ix, iy + 1);
      const double c = s.Contact(lo.x() + ix * res, lo.x() + (ix + 1) * res, sy0, sy1, t0, t1,
                                 right, top);
      best = std::min(best, c);
      return first && best < kInfinity;
    };
    if (indexed) {
      const auto begin = map.boundary_x.begin() + map.boundary_row_start[iy];
      const auto end = map.boundary_x.begin() + map.boundary_row_start[iy + 1];
      for (auto it = std::lower_bound(begin, end, x0); it != end && *it <= x1; ++it) {
        if (visit(*it)) return best;
      }
    } else {
      const Cell* row = cells.data() + static_cast<std::size_t>(iy) * raw.width();
      for (int ix = x0; ix <= x1; ++ix) {
        if (row[ix] != Cell::kFree && visit(ix)) return best;
      }
    }
  }
  return best;
}

// Radius 0: p lies inside the blocked region (the union of the blocked squares of the map):
// inside a blocked square, on an edge between two blocked cells, or on a corner of four.
bool InsideBlockedRegion(const OccupancyGrid& raw, const Vec2& p) {
  const double res = raw.resolution();
  const Vec2 lo = raw.min_corner();
  int ix = static_cast<int>(std::floor((p.x() - lo.x()) / res));
  int iy = static_cast<int>(std::floor((p.y() - lo.y()) / res));
  auto on_line = [&](int* i, double v, double o) {
    // p on the grid line between cells *i - 1 and *i (checked both ways around the floor).
    for (int k : {*i, *i + 1}) {
      if (v == o + k * res) {
        *i = k;
        return true;
      }
    }
    return false;
  };
  const bool vertical = on_line(&ix, p.x(), lo.x()), horizontal = on_line(&iy, p.y(), lo.y());
  auto blocked = [&](int x, int y) { return raw.InBounds(x, y) && raw.IsBlocked(x, y); };
  for (int dy = horizontal ? -1 : 0; dy <= 0; ++dy) {
    for (int dx = vertical ? -1 : 0; dx <= 0; ++dx) {
      if (!blocked(ix + dx, iy + dy)) return false;
    }
  }
  return true;
}

double EdgeDistance(const OccupancyGrid& raw, const Vec2& p) {
  const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
  return std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
}

// The clear prefix's end (SweepClearFraction); with `first`, any value < 1 only says "not
// clear" (the walk stops at the first contact found, not the first along the segment).
double SweepPrefix(const StaticMap& map, const Vec2& a, const Vec2& b, double radius,
                   bool first) {
  const OccupancyGrid& raw = map.raw;
  if (!AllFinite(a) || !AllFinite(b) || !std::isfinite(radius) || radius < 0.0 || raw.empty()) {
    return -1.0;
  }
  // The map rectangle: the centre stays in it shrunk by the radius (a convex set, so the
  // segment does when both ends do).
  if (!(EdgeDistance(raw, a) >= radius)) return -1.0;
  if (radius > 0.0 ? !map.DiscClear(a, radius) : InsideBlockedRegion(raw, a)) return -1.0;
  Sweep s;
  s.a = a;
  s.d = b - a;
  s.r = radius;
  s.r2 = radius * radius;
  s.dd = s.d.squaredNorm();
  const double length = std::sqrt(s.dd);
  if (!std::isfinite(length)) return -1.0;  // b - a overflows
  const bool indexed = radius > 0.0 &&
                       static_cast<int>(map.boundary_row_start.size()) == raw.height() + 1;
  if (length == 0.0) return 1.0;  // only the disc at a, decided above
  double t_end = 1.0;
  if (!(EdgeDistance(raw, b) >= radius)) {
    const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
    for (int k = 0; k < 2; ++k) {
      if (s.d[k] > 0.0) t_end = std::min(t_end, (hi[k] - radius - a[k]) / s.d[k]);
      if (s.d[k] < 0.0) t_end = std::min(t_end, (lo[k] + radius - a[k]) / s.d[k]);
    }
    t_end = std::max(0.0, std::min(t_end, std::nextafter(1.0, 0.0)));
  }
  const double res = raw.resolution();
  const double piece = std::max(res, radius) / length;  // exact pieces, in t
  const double min_jump = 0.5 * res;
  double t = 0.0;
  while (t < t_end) {
    // Skip what the conservative bound certifies: every disc within lower - radius of p(t).
    const double lower = map.SquareDistanceLowerBound(a + t * s.d);
    if (lower - radius >= min_jump) {
      t += (lower - radius) / length;
      continue;
    }
    const double t1 = std::min(t_end, t + piece);
    const double hit = PieceContact(map, s, t, t1, indexed, first);
    if (hit < kInfinity) return hit < t ? (t == 0.0 ? -1.0 : t) : hit;
    t = t1;
  }
  return t_end;
}

}  // namespace

bool StaticMap::SweepClear(const Vec2& a, const Vec2& b, double radius) const {
  return SweepPrefix(*this, a, b, radius, true) >= 1.0;
}

double StaticMap::SweepClearFraction(const Vec2& a, const Vec2& b, double radius) const {
  return SweepPrefix(*this, a, b, radius, false);
}

}  // namespace stwp
