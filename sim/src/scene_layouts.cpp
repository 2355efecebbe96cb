#include "scene_layouts.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "stwp/core/random.hpp"

namespace stwp::scene_detail {

namespace {

constexpr double kOuterWall = 0.2;  // [m] outer walls of every kind
constexpr double kInnerWall = 0.15;
// [m] free ring every piece of clutter keeps to walls and other clutter: wider than the robot
// (0.6 m) plus inflation rounding, so clutter never cuts the free space into parts.
constexpr double kClutterRing = 0.8;

// Every wall and gap edge lies on a cell boundary, so a gap of width w leaves exactly
// w / resolution free cells (FillPolygon marks cells by their centre, which then never lies on
// an edge): door and corridor widths measured on the grid equal the drawn ones.
class Drafter {
 public:
  Drafter(const SceneFamilyOptions& o, std::mt19937_64* rng) : o_(o), rng_(rng) {}

  double U(double lo, double hi) const { return UniformReal(*rng_, lo, hi); }
  bool Chance(double p) const { return UniformReal(*rng_, 0.0, 1.0) < p; }
  std::size_t Index(std::size_t n) const { return UniformIndex(*rng_, n); }
  double Snap(double x) const { return std::round(x / o_.resolution) * o_.resolution; }
  // A value drawn from [lo, hi] and snapped to the grid without leaving [lo, hi].
  double SnappedIn(double lo, double hi) const {
    const double a = std::ceil(lo / o_.resolution - 1e-9),
                 b = std::floor(hi / o_.resolution + 1e-9);
    if (b <= a) return a * o_.resolution;
    return (a + static_cast<double>(Index(static_cast<std::size_t>(b - a) + 1))) * o_.resolution;
  }
  double DoorWidth() const { return SnappedIn(o_.min_door, o_.max_door); }
  double CorridorWidth() const { return SnappedIn(o_.min_corridor, o_.max_corridor); }
  // Map extent: drawn from the options' ranges, snapped.
  double Width() const { return SnappedIn(o_.min_width, o_.max_width); }
  double Height() const { return SnappedIn(o_.min_height, o_.max_height); }

  void StartGrid(SceneLayout* l, double w, double h) const {
    l->grid = OccupancyGrid(static_cast<int>(std::lround(w / o_.resolution)),
                            static_cast<int>(std::lround(h / o_.resolution)), o_.resolution,
                            Vec2::Zero());
    Fill(l, {0.0, 0.0, w, kOuterWall});
    Fill(l, {0.0, h - kOuterWall, w, h});
    Fill(l, {0.0, 0.0, kOuterWall, h});
    Fill(l, {w - kOuterWall, 0.0, w, h});
  }
  static void Fill(SceneLayout* l, const Box& b) {
    if (b.x1 <= b.x0 || b.y1 <= b.y0) return;
    l->grid.FillPolygon({Vec2(b.x0, b.y0), Vec2(b.x1, b.y0), Vec2(b.x1, b.y1), Vec2(b.x0, b.y1)});
  }
  // The wall `band` (a box), minus gaps given as [lo, hi) intervals along its long side.
  static void WallWithGaps(SceneLayout* l, const Box& band, bool horizontal,
                           std::vector<std::pair<double, double>> gaps) {
    std::sort(gaps.begin(), gaps.end());
    double from = horizontal ? band.x0 : band.y0;
    const double to = horizontal ? band.x1 : band.y1;
    gaps.emplace_back(to, to);
    for (const auto& [lo, hi] : gaps) {
      if (lo > from) {
        Fill(l, horizontal ? Box{from, band.y0, lo, band.y1} : Box{band.x0, from, band.x1, lo});
      }
      from = std::max(from, hi);
    }
  }
  // True when no blocked cell lies in the box (clipped to the grid counts as blocked).
  static bool BoxFree(const OccupancyGrid& g, const Box& b) {
    const Vec2i lo = g.WorldToCell(Vec2(b.x0, b.y0)), hi = g.WorldToCell(Vec2(b.x1, b.y1));
    for (int iy = lo.y(); iy <= hi.y(); ++iy) {
      for (int ix = lo.x(); ix <= hi.x(); ++ix) {
        if (g.IsBlocked(ix, iy)) return false;
      }
    }
    return true;
  }
  // Up to `count` pieces of clutter (boxes of side [min_side, max_side], or discs of radius
  // side / 2 with probability `round_share`) inside `region`, each keeping kClutterRing free
  // all round; `tries` samples per piece. Returns the number placed.
  int Clutter(SceneLayout* l, const Box& region, int count, double min_side, double max_side,
              double round_share, int tries = 30) const {
    int placed = 0;
    for (int k = 0; k < count; ++k) {
      for (int t = 0; t < tries; ++t) {
        const double sx = Snap(U(min_side, max_side));
        const bool round = Chance(round_share);
        const double sy = round ? sx : Snap(U(min_side, max_side));
        const double x0 = Snap(U(region.x0 + kClutterRing, region.x1 - kClutterRing - sx));
        const double y0 = Snap(U(region.y0 + kClutterRing, region.y1 - kClutterRing - sy));
        const Box b{x0, y0, x0 + sx, y0 + sy};
        if (b.x0 < region.x0 + kClutterRing || b.x1 > region.x1 - kClutterRing ||
            b.y0 < region.y0 + kClutterRing || b.y1 > region.y1 - kClutterRing) {
          continue;
        }
        const Box ring{b.x0 - kClutterRing, b.y0 - kClutterRing, b.x1 + kClutterRing,
                       b.y1 + kClutterRing};
        if (!BoxFree(l->grid, ring)) continue;
        if (round) {
          l->grid.FillCircle(Vec2(0.5 * (b.x0 + b.x1), 0.5 * (b.y0 + b.y1)), 0.5 * sx);
        } else {
          Fill(l, b);
        }
        ++placed;
        break;
      }
    }
    l->clutter += placed;
    return placed;
  }

  const SceneFamilyOptions& o_;
  std::mt19937_64* rng_;
};

// Widths summing to `total`, each >= min_each, at most max_each where possible: pieces drawn
// from [min_each, max_each] until the rest is shorter than min_each, which joins the last.
std::vector<double> Partition(const Drafter& d, double total, double min_each, double max_each) {
  std::vector<double> out;
  double rest = total;
  while (rest >= 2.0 * min_each) {
    const double w = d.Snap(d.U(min_each, std::min(max_each, rest - min_each)));
    out.push_back(w);
    rest -= w;
  }
  if (out.empty() || rest >= min_each) {
    out.push_back(rest);
  } else {
    out.back() += rest;
  }
  return out;
}

OfficeDoor MakeDoor(const std::string& name, const Vec2& center, const Vec2& across, double width) {
  OfficeDoor door;
  door.name = name;
  door.center = center;
  door.across = across;
  door.width = width;
  return door;
}

// --------------------------------------------------------------------------------------
// Office: bands of rooms between one or two horizontal corridors (a vertical connector
// joins two corridors); every room has a door onto a corridor, some rooms side doors.
// --------------------------------------------------------------------------------------
SceneLayout Office(const Drafter& d) {
  SceneLayout l;
  const double W = d.Width(), H = d.Height();
  d.StartGrid(&l, W, H);
  const double t = kInnerWall;
  constexpr double kMinBand = 4.0, kMinRoom = 3.5, kMaxRoom = 8.0;
  int corridors = H >= 30.0 && d.Chance(0.6) ? 2 : 1;
  std::vector<double> cw(corridors);
  for (double& c : cw) c = d.CorridorWidth();
  double avail = H - 2 * kOuterWall - 2 * t * corridors;
  for (double c : cw) avail -= c;
  if (corridors == 2 && avail < 3 * kMinBand) {
    corridors = 1;
    cw.resize(1);
    avail = H - 2 * kOuterWall - 2 * t - cw[0];
  }
  // Band heights: kMinBand each plus a random share of the rest.
  const int bands = corridors + 1;
  std::vector<double> share(bands);
  double share_sum = 0.0;
  for (double& s : share) share_sum += (s = d.U(0.6, 1.4));
  std::vector<double> band_h(bands);
  double used = 0.0;
  for (int b = 0; b < bands; ++b) {
    band_h[b] = b + 1 < bands ? d.Snap(kMinBand + (avail - kMinBand * bands) * share[b] / share_sum)
                              : avail - used;
    used += band_h[b];
  }
  // Vertical layout: band 0, wall, corridor 0, wall, band 1, ...
  std::vector<Box> band_box(bands);
  std::vector<double> corr_lo(corridors), corr_hi(corridors);
  double y = kOuterWall;
  for (int b = 0; b < bands; ++b) {
    band_box[b] = {kOuterWall, y, W - kOuterWall, y + band_h[b]};
    y += band_h[b];
    if (b < corridors) {
      corr_lo[b] = y + t;
      corr_hi[b] = y + t + cw[b];
      y = corr_hi[b] + t;
    }
  }
  // Per corridor wall: gaps (doors, the connector) collected first, drawn at the end.
  std::vector<std::vector<std::pair<double, double>>> below(corridors), above(corridors);
  // Middle band: the vertical connector between the two corridors.
  double conn_x0 = -1.0, conn_x1 = -1.0;
  if (corridors == 2) {
    const double c = d.CorridorWidth();
    conn_x0 = d.Snap(d.U(0.3 * W, 0.7 * W - c));
    conn_x1 = conn_x0 + c;
    above[0].emplace_back(conn_x0, conn_x1);
    below[1].emplace_back(conn_x0, conn_x1);
    const Box& m = band_box[1];
    d.Fill(&l, {conn_x0 - t, m.y0, conn_x0, m.y1});
    d.Fill(&l, {conn_x1, m.y0, conn_x1 + t, m.y1});
    l.corridors.push_back({"connector", Vec2(0.5 * (conn_x0 + conn_x1), m.y0 + 0.3),
                           Vec2(0.5 * (conn_x0 + conn_x1), m.y1 - 0.3), c});
  }
  for (int k = 0; k < corridors; ++k) {
    const double yc = 0.5 * (corr_lo[k] + corr_hi[k]);
    l.corridors.push_back({"corridor_" + std::to_string(k), Vec2(kOuterWall + 0.3, yc),
                           Vec2(W - kOuterWall - 0.3, yc), cw[k]});
  }
  int door_id = 0;
  for (int b = 0; b < bands; ++b) {
    const Box& band = band_box[b];
    // The band's runs of rooms (the connector splits the middle band in two).
    std::vector<std::pair<double, double>> runs;
    if (b == 1 && corridors == 2) {
      runs = {{band.x0, conn_x0 - t}, {conn_x1 + t, band.x1}};
    } else {
      runs = {{band.x0, band.x1}};
    }
    for (const auto& [run_x0, run_x1] : runs) {
      if (run_x1 - run_x0 < kMinRoom) continue;
      const std::vector<double> widths = Partition(d, run_x1 - run_x0, kMinRoom + t, kMaxRoom + t);
      double x = run_x0;
      std::vector<Box> rooms;
      for (std::size_t r = 0; r < widths.size(); ++r) {
        const bool last = r + 1 == widths.size();
        const double x1 = last ? run_x1 : x + widths[r] - t;
        rooms.push_back({x, band.y0, x1, band.y1});
        if (!last) {
          // Partition wall, with a side door into the next room now and then.
          std::vector<std::pair<double, double>> gaps;
          if (d.Chance(0.4)) {
            const double w = d.DoorWidth();
            const double y0 = d.Snap(d.U(band.y0 + 0.3, band.y1 - 0.3 - w));
            gaps.emplace_back(y0, y0 + w);
            l.doors.push_back(MakeDoor("door_" + std::to_string(door_id++),
                                       Vec2(x1 + 0.5 * t, y0 + 0.5 * w), Vec2::UnitX(), w));
          }
          d.WallWithGaps(&l, {x1, band.y0, x1 + t, band.y1}, false, gaps);
        }
        x = x1 + t;
      }
      for (const Box& room : rooms) {
        // Doors onto the corridor below (k = b - 1) and / or above (k = b).
        std::vector<int> sides;
        if (b > 0) sides.push_back(b - 1);
        if (b < corridors) sides.push_back(b);
        if (sides.size() == 2 && d.Chance(0.5)) sides.erase(sides.begin() + d.Index(2));
        for (int k : sides) {
          const double w = d.DoorWidth();
          const double x0 = d.Snap(d.U(room.x0 + 0.3, room.x1 - 0.3 - w));
          const bool room_below = k == b;  // the corridor is above the room
          (room_below ? below[k] : above[k]).emplace_back(x0, x0 + w);
          const double wall_y = room_below ? corr_lo[k] - 0.5 * t : corr_hi[k] + 0.5 * t;
          l.doors.push_back(MakeDoor("door_" + std::to_string(door_id++),
                                     Vec2(x0 + 0.5 * w, wall_y), Vec2::UnitY(), w));
        }
        d.Clutter(&l, room, static_cast<int>(d.Index(4)), 0.6, 2.0, 0.2);
        l.start_regions.push_back(room);
        l.goal_regions.push_back(room);
      }
    }
  }
  for (int k = 0; k < corridors; ++k) {
    d.WallWithGaps(&l, {kOuterWall, corr_lo[k] - t, W - kOuterWall, corr_lo[k]}, true, below[k]);
    d.WallWithGaps(&l, {kOuterWall, corr_hi[k], W - kOuterWall, corr_hi[k] + t}, true, above[k]);
  }
  return l;
}

// --------------------------------------------------------------------------------------
// Field: open ground with boxes and round clutter.
// --------------------------------------------------------------------------------------
SceneLayout Field(const Drafter& d) {
  SceneLayout l;
  const double W = d.Width(), H = d.Height();
  d.StartGrid(&l, W, H);
  const Box inside{kOuterWall, kOuterWall, W - kOuterWall, H - kOuterWall};
  const int count = static_cast<int>(inside.width() * inside.height() * d.U(0.02, 0.05));
  d.Clutter(&l, inside, count, 0.4, 2.5, 0.4);
  l.start_regions = {inside};
  l.goal_regions = {inside};
  return l;
}

// --------------------------------------------------------------------------------------
// Warehouse: rows of racks along x with aisles between them, cross aisles, side and back
// aisles, and a loading zone with pallets at the front (bottom).
// --------------------------------------------------------------------------------------
SceneLayout Warehouse(const Drafter& d) {
  SceneLayout l;
  const double W = d.Width(), H = d.Height();
  d.StartGrid(&l, W, H);
  const double loading = d.Snap(d.U(3.0, 6.0));
  const double back = d.Snap(d.U(2.0, 3.0));
  const double side_l = d.Snap(d.U(2.0, 3.0)), side_r = d.Snap(d.U(2.0, 3.0));
  const double rack_x0 = kOuterWall + side_l, rack_x1 = W - kOuterWall - side_r;
  // Rack segments along x, split by cross aisles every 12-20 m.
  std::vector<std::pair<double, double>> segments;
  {
    const int cross = static_cast<int>((rack_x1 - rack_x0) / d.U(12.0, 20.0));
    const double cross_w = d.Snap(d.U(2.0, 3.0));
    const double seg = (rack_x1 - rack_x0 - cross * cross_w) / (cross + 1);
    double x = rack_x0;
    for (int s = 0; s <= cross; ++s) {
      const double x1 = s == cross ? rack_x1 : d.Snap(x + seg);
      segments.emplace_back(x, x1);
      x = x1 + cross_w;
    }
  }
  const double top = H - kOuterWall - back;
  double y = kOuterWall + loading;
  double prev_rack_top = -1.0;
  int row = 0;
  while (true) {
    const double depth = d.Snap(d.U(0.8, 1.4));
    const double aisle = row == 0 ? 0.0 : d.CorridorWidth();
    if (y + aisle + depth > top) break;
    const double r0 = y + aisle, r1 = r0 + depth;
    for (const auto& [x0, x1] : segments) d.Fill(&l, {x0, r0, x1, r1});
    if (row > 0) {
      const double yc = 0.5 * (prev_rack_top + r0);
      for (std::size_t s = 0; s < segments.size(); ++s) {
        const auto& [x0, x1] = segments[s];
        const std::string id = std::to_string(row) + "_" + std::to_string(s);
        l.corridors.push_back({"aisle_" + id, Vec2(x0 + 0.3, yc), Vec2(x1 - 0.3, yc), aisle});
        l.passages.push_back(
            MakeDoor("aisle_" + id + "_w", Vec2(x0 + 0.5, yc), Vec2::UnitX(), aisle));
        l.passages.push_back(
            MakeDoor("aisle_" + id + "_e", Vec2(x1 - 0.5, yc), Vec2::UnitX(), aisle));
        l.goal_regions.push_back({x0, prev_rack_top, x1, r0});
      }
    }
    prev_rack_top = r1;
    y = r1;
    ++row;
  }
  const Box dock{kOuterWall, kOuterWall, W - kOuterWall, kOuterWall + loading};
  d.Clutter(&l, dock, static_cast<int>(dock.width() / 6.0), 0.8, 1.2, 0.0);
  l.start_regions = {dock};
  l.goal_regions.push_back({kOuterWall, top, W - kOuterWall, H - kOuterWall});
  return l;
}

// --------------------------------------------------------------------------------------
// Maze: a depth-first spanning tree over a grid of cells (corridors of one width), braided
// by opening a few more walls so that there are loops.
// --------------------------------------------------------------------------------------
SceneLayout Maze(const Drafter& d, const SceneFamilyOptions& o) {
  SceneLayout l;
  const double t = d.SnappedIn(0.1, 0.25);
  const double w = d.CorridorWidth();
  const double pitch = w + t;
  auto cells_for = [&](double want, double lo, double hi) {
    int n = static_cast<int>(std::floor((want - t) / pitch));
    while (n * pitch + t < lo) ++n;
    while (n > 2 && n * pitch + t > hi) --n;
    return std::max(n, 2);
  };
  const int nx = cells_for(d.Width(), o.min_width, o.max_width);
  const int ny = cells_for(d.Height(), o.min_height, o.max_height);
  const double W = nx * pitch + t, H = ny * pitch + t;
  l.grid =
      OccupancyGrid(static_cast<int>(std::lround(W / o.resolution)),
                    static_cast<int>(std::lround(H / o.resolution)), o.resolution, Vec2::Zero());
  // open_e[i][j]: wall between (i, j) and (i + 1, j) removed; open_n: to (i, j + 1).
  std::vector<std::vector<bool>> open_e(nx, std::vector<bool>(ny, false));
  std::vector<std::vector<bool>> open_n(nx, std::vector<bool>(ny, false));
  std::vector<std::vector<bool>> seen(nx, std::vector<bool>(ny, false));
  std::vector<Vec2i> stack = {Vec2i(static_cast<int>(d.Index(nx)), static_cast<int>(d.Index(ny)))};
  seen[stack[0].x()][stack[0].y()] = true;
  const Vec2i steps[4] = {Vec2i(1, 0), Vec2i(-1, 0), Vec2i(0, 1), Vec2i(0, -1)};
  while (!stack.empty()) {
    const Vec2i c = stack.back();
    std::vector<Vec2i> next;
    for (const Vec2i& s : steps) {
      const Vec2i n = c + s;
      if (n.x() >= 0 && n.y() >= 0 && n.x() < nx && n.y() < ny && !seen[n.x()][n.y()]) {
        next.push_back(n);
      }
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const Vec2i n = next[d.Index(next.size())];
    if (n.x() != c.x()) {
      open_e[std::min(n.x(), c.x())][c.y()] = true;
    } else {
      open_n[c.x()][std::min(n.y(), c.y())] = true;
    }
    seen[n.x()][n.y()] = true;
    stack.push_back(n);
  }
  const double braid = d.U(0.05, 0.15);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      if (i + 1 < nx && !open_e[i][j] && d.Chance(braid)) open_e[i][j] = true;
      if (j + 1 < ny && !open_n[i][j] && d.Chance(braid)) open_n[i][j] = true;
    }
  }
  // Posts at every lattice point, walls where closed (always on the boundary).
  for (int i = 0; i <= nx; ++i) {
    for (int j = 0; j <= ny; ++j) {
      const double x = i * pitch, yy = j * pitch;
      d.Fill(&l, {x, yy, x + t, yy + t});
      if (i < nx && (j == 0 || j == ny || !open_n[i][j - 1])) {
        d.Fill(&l, {x + t, yy, x + pitch, yy + t});
      }
      if (j < ny && (i == 0 || i == nx || !open_e[i - 1][j])) {
        d.Fill(&l, {x, yy + t, x + t, yy + pitch});
      }
    }
  }
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double cx = i * pitch + t + 0.5 * w, cy = j * pitch + t + 0.5 * w;
      const std::string id = std::to_string(i) + "_" + std::to_string(j);
      if (i + 1 < nx && open_e[i][j]) {
        const double x = (i + 1) * pitch;
        l.passages.push_back(
            MakeDoor("pass_" + id + "_e", Vec2(x + 0.5 * t, cy), Vec2::UnitX(), w));
        l.corridors.push_back({"pass_" + id + "_e", Vec2(x, cy), Vec2(x + t, cy), w});
      }
      if (j + 1 < ny && open_n[i][j]) {
        const double yy = (j + 1) * pitch;
        l.passages.push_back(
            MakeDoor("pass_" + id + "_n", Vec2(cx, yy + 0.5 * t), Vec2::UnitY(), w));
        l.corridors.push_back({"pass_" + id + "_n", Vec2(cx, yy), Vec2(cx, yy + t), w});
      }
    }
  }
  const Box inside{t, t, W - t, H - t};
  l.start_regions = {inside};
  l.goal_regions = {inside};
  return l;
}

// --------------------------------------------------------------------------------------
// Campus: single-room buildings (one or two doors, some furniture) on open ground with
// trees and benches.
// --------------------------------------------------------------------------------------
SceneLayout Campus(const Drafter& d) {
  SceneLayout l;
  const double W = d.Width(), H = d.Height();
  d.StartGrid(&l, W, H);
  const double t = 0.2;
  constexpr double kGap = 2.0;  // [m] free ground around every building
  const int wanted = std::max(2, static_cast<int>(W * H / d.U(120.0, 220.0)));
  std::vector<Box> buildings;
  int door_id = 0;
  for (int k = 0; k < wanted; ++k) {
    for (int tries = 0; tries < 40; ++tries) {
      const double bw = d.Snap(d.U(5.0, std::min(12.0, W - 2 * kOuterWall - 2 * kGap)));
      const double bh = d.Snap(d.U(4.0, std::min(9.0, H - 2 * kOuterWall - 2 * kGap)));
      const double x0 = d.Snap(d.U(kOuterWall + kGap, W - kOuterWall - kGap - bw));
      const double y0 = d.Snap(d.U(kOuterWall + kGap, H - kOuterWall - kGap - bh));
      const Box b{x0, y0, x0 + bw, y0 + bh};
      if (b.x0 < kOuterWall + kGap || b.y0 < kOuterWall + kGap || b.x1 > W - kOuterWall - kGap ||
          b.y1 > H - kOuterWall - kGap) {
        continue;
      }
      bool clear = true;
      for (const Box& o : buildings) {
        clear = clear && (b.x1 + kGap <= o.x0 || o.x1 + kGap <= b.x0 || b.y1 + kGap <= o.y0 ||
                          o.y1 + kGap <= b.y0);
      }
      if (!clear) continue;
      buildings.push_back(b);
      // Doors on one or two different sides: 0 bottom, 1 top, 2 left, 3 right.
      int sides[4] = {0, 1, 2, 3};
      for (int s = 3; s > 0; --s) std::swap(sides[s], sides[d.Index(s + 1)]);
      const int doors = d.Chance(0.5) ? 2 : 1;
      std::vector<std::pair<double, double>> gaps[4];
      for (int k2 = 0; k2 < doors; ++k2) {
        const int s = sides[k2];
        const double w = d.DoorWidth();
        const bool horizontal = s < 2;
        const double lo = horizontal ? b.x0 + t + 0.3 : b.y0 + t + 0.3;
        const double hi = horizontal ? b.x1 - t - 0.3 - w : b.y1 - t - 0.3 - w;
        const double a = d.Snap(d.U(lo, hi));
        gaps[s].emplace_back(a, a + w);
        const Vec2 c = s == 0   ? Vec2(a + 0.5 * w, b.y0 + 0.5 * t)
                       : s == 1 ? Vec2(a + 0.5 * w, b.y1 - 0.5 * t)
                       : s == 2 ? Vec2(b.x0 + 0.5 * t, a + 0.5 * w)
                                : Vec2(b.x1 - 0.5 * t, a + 0.5 * w);
        l.doors.push_back(MakeDoor("door_" + std::to_string(door_id++), c,
                                   horizontal ? Vec2::UnitY() : Vec2::UnitX(), w));
      }
      d.WallWithGaps(&l, {b.x0, b.y0, b.x1, b.y0 + t}, true, gaps[0]);
      d.WallWithGaps(&l, {b.x0, b.y1 - t, b.x1, b.y1}, true, gaps[1]);
      d.WallWithGaps(&l, {b.x0, b.y0 + t, b.x0 + t, b.y1 - t}, false, gaps[2]);
      d.WallWithGaps(&l, {b.x1 - t, b.y0 + t, b.x1, b.y1 - t}, false, gaps[3]);
      const Box room{b.x0 + t, b.y0 + t, b.x1 - t, b.y1 - t};
      d.Clutter(&l, room, static_cast<int>(d.Index(3)), 0.6, 1.6, 0.3);
      l.start_regions.push_back(room);
      l.goal_regions.push_back(room);
      break;
    }
  }
  const Box inside{kOuterWall, kOuterWall, W - kOuterWall, H - kOuterWall};
  d.Clutter(&l, inside, static_cast<int>(W * H * d.U(0.005, 0.015)), 0.4, 1.4, 0.7);
  if (l.start_regions.size() < 2) l.start_regions.push_back(inside);
  l.goal_regions.push_back(inside);
  return l;
}

}  // namespace

SceneLayout MakeLayout(SceneKind kind, const SceneFamilyOptions& options, std::mt19937_64* rng) {
  const Drafter d(options, rng);
  switch (kind) {
    case SceneKind::kOffice:
      return Office(d);
    case SceneKind::kField:
      return Field(d);
    case SceneKind::kWarehouse:
      return Warehouse(d);
    case SceneKind::kMaze:
      return Maze(d, options);
    case SceneKind::kCampus:
      return Campus(d);
  }
  return Field(d);
}

}  // namespace stwp::scene_detail
