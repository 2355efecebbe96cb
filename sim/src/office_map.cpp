#include "stwp/sim/office_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "stwp/core/static_map.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

// ---------------------------------------------------------------------------------------
// Layout (metres). The office is 30 x 20 m; walls are 0.2 m (outer) and 0.15 m (inner).
// ---------------------------------------------------------------------------------------
constexpr double kWidth = 30.0;
constexpr double kHeight = 20.0;
constexpr double kResolution = 0.05;
constexpr double kOuter = 0.2;
constexpr double kInner = 0.15;
constexpr double kCorridorLow = 8.5;  // corridor free space y in [8.5, 11.5]
constexpr double kCorridorHigh = 11.5;
constexpr double kDoor = 1.4;      // corridor doors
constexpr double kSideDoor = 1.0;  // door between rooms B1 and B2
// The T4-T5 side door is on the default route: as wide as the corridor doors, so the route
// has no gap narrower than 1.4 m (a 0.6 m robot keeps 0.4 m either side).
constexpr double kSideDoorT4T5 = 1.4;

// Room partitions (x of the wall's left face) and corridor door left edges.
constexpr double kBottomWalls[] = {7.5, 15.0, 22.5};
constexpr double kBottomDoors[] = {5.0, 10.6, 17.0, 23.5};
constexpr double kTopWalls[] = {6.0, 12.0, 18.0, 24.0};
constexpr double kTopDoors[] = {2.0, 8.5, 14.4, 20.3, 25.0};

struct Box {
  double x0, y0, x1, y1;
};

void FillBox(OccupancyGrid* g, const Box& b) {
  g->FillPolygon({Vec2(b.x0, b.y0), Vec2(b.x1, b.y0), Vec2(b.x1, b.y1), Vec2(b.x0, b.y1)});
}

// A horizontal wall band [x0, x1] x [y, y + t] with gaps [a, a + w) cut out.
void HorizontalWall(OccupancyGrid* g, double x0, double x1, double y, double t,
                    std::vector<std::pair<double, double>> gaps) {
  std::sort(gaps.begin(), gaps.end());
  double x = x0;
  for (const auto& gap : gaps) {
    if (gap.first > x) FillBox(g, {x, y, gap.first, y + t});
    x = gap.first + gap.second;
  }
  if (x < x1) FillBox(g, {x, y, x1, y + t});
}

void VerticalWall(OccupancyGrid* g, double x, double t, double y0, double y1,
                  std::vector<std::pair<double, double>> gaps) {
  std::sort(gaps.begin(), gaps.end());
  double y = y0;
  for (const auto& gap : gaps) {
    if (gap.first > y) FillBox(g, {x, y, x + t, gap.first});
    y = gap.first + gap.second;
  }
  if (y < y1) FillBox(g, {x, y, x + t, y1});
}

// Side doors: (wall x, y of the gap's lower edge).
constexpr double kSideDoorB1B2Y = 2.0;   // in the bottom wall at x = 7.5
constexpr double kSideDoorT4T5Y = 16.3;  // in the top wall at x = 24.0

}  // namespace

OccupancyGrid MakeOfficeMap() {
  OccupancyGrid g(static_cast<int>(std::lround(kWidth / kResolution)),
                  static_cast<int>(std::lround(kHeight / kResolution)), kResolution,
                  Vec2(0.0, 0.0));
  // Outer walls.
  FillBox(&g, {0.0, 0.0, kWidth, kOuter});
  FillBox(&g, {0.0, kHeight - kOuter, kWidth, kHeight});
  FillBox(&g, {0.0, 0.0, kOuter, kHeight});
  FillBox(&g, {kWidth - kOuter, 0.0, kWidth, kHeight});

  // Corridor walls with one door per room.
  std::vector<std::pair<double, double>> bottom_gaps, top_gaps;
  for (double x : kBottomDoors) bottom_gaps.emplace_back(x, kDoor);
  for (double x : kTopDoors) top_gaps.emplace_back(x, kDoor);
  HorizontalWall(&g, kOuter, kWidth - kOuter, kCorridorLow - kInner, kInner, bottom_gaps);
  HorizontalWall(&g, kOuter, kWidth - kOuter, kCorridorHigh, kInner, top_gaps);

  // Partitions between rooms.
  const double bottom_top = kCorridorLow - kInner;
  const double top_bottom = kCorridorHigh + kInner;
  for (double x : kBottomWalls) {
    std::vector<std::pair<double, double>> gaps;
    if (x == kBottomWalls[0]) gaps.emplace_back(kSideDoorB1B2Y, kSideDoor);
    VerticalWall(&g, x, kInner, kOuter, bottom_top, gaps);
  }
  for (double x : kTopWalls) {
    std::vector<std::pair<double, double>> gaps;
    if (x == kTopWalls[3]) gaps.emplace_back(kSideDoorT4T5Y, kSideDoorT4T5);
    VerticalWall(&g, x, kInner, top_bottom, kHeight - kOuter, gaps);
  }

  // Furniture. Room B1 (start room, x 0.2-7.5): a table and a shelf.
  FillBox(&g, {1.0, 5.4, 3.0, 6.2});
  FillBox(&g, {0.2, 6.6, 0.6, 8.35});
  FillBox(&g, {4.2, 1.6, 5.8, 2.4});
  // Room B2 (x 7.65-15): meeting table, shelves along the left and bottom walls.
  FillBox(&g, {9.5, 3.0, 13.0, 5.0});
  FillBox(&g, {7.65, 5.0, 8.05, 7.5});
  FillBox(&g, {10.0, 0.2, 14.0, 0.6});
  // Room B3 (x 15.15-22.5): four desks.
  for (double x : {16.5, 19.5}) {
    for (double y : {2.0, 5.0}) FillBox(&g, {x, y, x + 1.6, y + 0.8});
  }
  // Room B4 (x 22.65-29.8): a shelf on the right wall and a table.
  FillBox(&g, {29.4, 1.0, 29.8, 7.0});
  FillBox(&g, {24.5, 3.5, 27.5, 5.0});
  // Corridor: a printer and a bench against the walls, two plants.
  FillBox(&g, {13.0, 10.9, 13.8, 11.5});
  FillBox(&g, {19.5, 8.5, 21.0, 8.9});
  g.FillCircle(Vec2(4.2, 11.1), 0.3);
  g.FillCircle(Vec2(28.6, 8.9), 0.3);
  // Room T1 (x 0.2-6): shelf and table.
  FillBox(&g, {0.2, 13.0, 0.6, 19.0});
  FillBox(&g, {2.0, 15.0, 4.0, 16.0});
  // Room T2 (x 6.15-12): four desks.
  for (double x : {7.0, 9.5}) {
    for (double y : {14.0, 17.0}) FillBox(&g, {x, y, x + 1.6, y + 0.8});
  }
  // Room T3 (x 12.15-18): round table and a shelf along the top wall.
  g.FillCircle(Vec2(15.0, 16.0), 0.8);
  FillBox(&g, {12.15, 19.4, 17.5, 19.8});
  // Room T4 (x 18.15-24): two desks and a sofa. The route from the T4 door to the T4-T5
  // side door passes between the desks: the 1.4 m gap lies straight below the door.
  FillBox(&g, {18.7, 13.5, 20.3, 14.3});
  FillBox(&g, {21.7, 13.5, 23.3, 14.3});
  FillBox(&g, {19.0, 18.8, 23.0, 19.8});
  // Room T5 (goal room, x 24.15-29.8): a table, a shelf and a desk.
  FillBox(&g, {25.5, 14.0, 27.0, 15.0});
  FillBox(&g, {29.4, 12.5, 29.8, 16.0});
  FillBox(&g, {25.0, 18.5, 26.6, 19.3});
  return g;
}

Vec2 OfficeStart() { return Vec2(2.0, 3.0); }
Vec2 OfficeGoal() { return Vec2(28.0, 17.5); }

std::vector<OfficeDoor> OfficeDoors() {
  std::vector<OfficeDoor> doors;
  const char* bottom_names[] = {"B1", "B2", "B3", "B4"};
  for (int i = 0; i < 4; ++i) {
    doors.push_back({std::string(bottom_names[i]) + "-corridor",
                     Vec2(kBottomDoors[i] + 0.5 * kDoor, kCorridorLow - 0.5 * kInner),
                     Vec2::UnitY(), kDoor});
  }
  const char* top_names[] = {"T1", "T2", "T3", "T4", "T5"};
  for (int i = 0; i < 5; ++i) {
    doors.push_back({std::string(top_names[i]) + "-corridor",
                     Vec2(kTopDoors[i] + 0.5 * kDoor, kCorridorHigh + 0.5 * kInner), Vec2::UnitY(),
                     kDoor});
  }
  doors.push_back({"B1-B2", Vec2(kBottomWalls[0] + 0.5 * kInner, kSideDoorB1B2Y + 0.5 * kSideDoor),
                   Vec2::UnitX(), kSideDoor});
  doors.push_back({"T4-T5",
                   Vec2(kTopWalls[3] + 0.5 * kInner, kSideDoorT4T5Y + 0.5 * kSideDoorT4T5),
                   Vec2::UnitX(), kSideDoorT4T5});
  return doors;
}

// -----------------------------------------------------------------------------------------
// Crowd scenarios
// -----------------------------------------------------------------------------------------

bool CrowdOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "CrowdOptions::");
  if (num_obstacles < 0) return fail("num_obstacles", num_obstacles, ">= 0");
  if (!std::isfinite(speed) || speed <= 0.0) return fail("speed", speed, "finite and > 0");
  if (!std::isfinite(radius) || radius <= 0.0) return fail("radius", radius, "finite and > 0");
  if (!std::isfinite(min_travel) || min_travel <= 0.0) {
    return fail("min_travel", min_travel, "finite and > 0");
  }
  if (!std::isfinite(max_travel) || max_travel < min_travel) {
    return fail("max_travel", max_travel, "finite and >= min_travel");
  }
  if (!std::isfinite(clear_of_start) || clear_of_start < 0.0) {
    return fail("clear_of_start", clear_of_start, "finite and >= 0");
  }
  if (!std::isfinite(robot_radius) || robot_radius < 0.0) {
    return fail("robot_radius", robot_radius, "finite and >= 0");
  }
  if (max_attempts < 1) return fail("max_attempts", max_attempts, ">= 1");
  if (!std::isfinite(keep_out_radius) || keep_out_radius < 0.0) {
    return fail("keep_out_radius", keep_out_radius, "finite and >= 0");
  }
  for (const Vec2& p : keep_out) {
    if (!p.allFinite()) return fail("keep_out", p.x() + p.y(), "finite points");
  }
  if (!std::isfinite(trigger_range) || trigger_range < 0.0) {
    return fail("trigger_range", trigger_range, "finite and >= 0");
  }
  if (max_per_interval < 1) return fail("max_per_interval", max_per_interval, ">= 1");
  if (!std::isfinite(route_clearance) || route_clearance < 0.0) {
    return fail("route_clearance", route_clearance, "finite and >= 0");
  }
  return true;
}

namespace {

double SegmentPointDistance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

std::string Point(const Vec2& p) { return FormatNumber(p.x()) + ", " + FormatNumber(p.y()); }

// The route the legs are placed across: on the map inflated by robot_radius + route_clearance
// when that leaves start, goal and a way between them free, else by robot_radius alone.
GridPathResult PlacementRoute(const OccupancyGrid& map, const OccupancyGrid& inflated,
                              const Vec2& start, const Vec2& goal, const CrowdOptions& options,
                              double* inflation = nullptr) {
  if (options.route_clearance > 0.0) {
    const double wide_inflation = options.robot_radius + options.route_clearance;
    GridPathResult route = FindGridPath(map.Inflated(wide_inflation), start, goal);
    if (route.ok()) {
      if (inflation) *inflation = wide_inflation;
      return route;
    }
  }
  if (inflation) *inflation = options.robot_radius;
  return FindGridPath(inflated, start, goal);
}

bool SegmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  return d1 * d2 <= 0.0 && d3 * d4 <= 0.0;
}

}  // namespace

std::vector<Vec2> CrowdRoute(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                             const CrowdOptions& options) {
  ValidateOrThrow(options, "<crowd scenario>", "options");
  const GridPathResult route =
      PlacementRoute(map, map.Inflated(options.robot_radius), start, goal, options);
  return route.ok() ? route.points : std::vector<Vec2>{};
}

std::vector<OfficeDoor> DoorsOnRoute(const std::vector<OfficeDoor>& doors,
                                     const std::vector<Vec2>& route) {
  std::vector<OfficeDoor> out;
  for (const OfficeDoor& door : doors) {
    const Vec2 along(-door.across.y(), door.across.x());
    const Vec2 a = door.center - 0.5 * door.width * along;
    const Vec2 b = door.center + 0.5 * door.width * along;
    bool crosses = false;
    for (std::size_t i = 1; i < route.size() && !crosses; ++i) {
      crosses = SegmentsCross(a, b, route[i - 1], route[i]);
    }
    if (crosses) out.push_back(door);
  }
  return out;
}

CrowdScenario MakeCrowd(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                        const CrowdOptions& options) {
  const std::string source = "<crowd scenario>";
  ValidateOrThrow(options, source, "options");
  if (map.empty()) throw InputError(source, "map", "", "empty map");
  const OccupancyGrid inflated = map.Inflated(options.robot_radius);
  if (!start.allFinite() || inflated.IsBlockedWorld(start)) {
    throw InputError(
        source, "start", Point(start),
        "outside the map or blocked for a robot of radius " + FormatNumber(options.robot_radius));
  }
  if (!goal.allFinite() || inflated.IsBlockedWorld(goal)) {
    throw InputError(
        source, "goal", Point(goal),
        "outside the map or blocked for a robot of radius " + FormatNumber(options.robot_radius));
  }
  double route_inflation = options.robot_radius;
  const GridPathResult route =
      PlacementRoute(map, inflated, start, goal, options, &route_inflation);
  if (!route.ok()) {
    throw InputError(source, "goal", Point(goal), "not reachable from start: " + route.message);
  }

  // Arc length along the route, and the part of it far enough from start and goal.
  const std::vector<Vec2>& pts = route.points;
  std::vector<double> arc(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) arc[i] = arc[i - 1] + (pts[i] - pts[i - 1]).norm();
  std::vector<std::size_t> eligible;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if ((pts[i] - start).norm() > options.clear_of_start + options.radius &&
        (pts[i] - goal).norm() > options.clear_of_start + options.radius) {
      eligible.push_back(i);
    }
  }
  CrowdScenario result;
  result.requested = options.num_obstacles;
  result.route = pts;
  result.route_inflation = route_inflation;
  result.route_length = arc.back();
  Scenario& scenario = result.scenario;
  std::ostringstream name;
  name << "crowd_" << options.num_obstacles << "_v" << options.speed << "_seed" << options.seed;
  scenario.name = name.str();
  scenario.source = source;
  scenario.start = start;
  scenario.goal = goal;
  scenario.start_yaw = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  scenario.seed = options.seed;
  if (options.num_obstacles == 0) return result;
  if (eligible.empty()) {
    throw InputError(source, "clear_of_start", FormatNumber(options.clear_of_start),
                     "leaves no part of the route to place obstacles on");
  }

  const auto walls = StaticMap::Build(map, 0.0);
  // How far the disc moves from p along the unit vector dir (up to `limit`) and stays clear
  // of the walls; 0 when it is not clear at p.
  auto free_extent = [&](const Vec2& p, const Vec2& dir, double limit) {
    return limit * std::max(0.0, walls->SweepClearFraction(p, p + limit * dir, options.radius));
  };
  std::mt19937_64 rng = MakeRng(options.seed, 0, "crowd_scenario");
  const double span_lo = arc[eligible.front()];
  const double span_hi = arc[eligible.back()];
  result.span_begin = span_lo;
  result.span_end = span_hi;
  const int n = options.num_obstacles;
  const double slot = (span_hi - span_lo) / n;
  auto route_index_at = [&](double s) {
    // The eligible route point whose arc length is nearest s.
    std::size_t best = eligible.front();
    for (std::size_t i : eligible) {
      if (std::abs(arc[i] - s) < std::abs(arc[best] - s)) best = i;
    }
    return best;
  };
  constexpr double kMaxTilt = 60.0 * 3.14159265358979323846 / 180.0;
  // One leg sample anchored in interval `j`; true (and *obstacle set) when it is accepted.
  auto try_leg = [&](int j, DynamicObstacle* obstacle, double* anchor_arc, Vec2* anchor_point) {
    const double s = span_lo + slot * (j + UniformReal(rng, 0.1, 0.9));
    const std::size_t i = route_index_at(s);
    const Vec2 anchor = pts[i];
    const Vec2 ahead = pts[std::min(i + 3, pts.size() - 1)];
    const Vec2 behind = pts[i >= 3 ? i - 3 : 0];
    Vec2 tangent = ahead - behind;
    if (tangent.norm() < 1e-9) return false;
    tangent.normalize();
    const Vec2 normal(-tangent.y(), tangent.x());
    const double tilt = UniformReal(rng, -kMaxTilt, kMaxTilt);
    const Vec2 dir = std::cos(tilt) * normal + std::sin(tilt) * tangent;
    // Free extent of the obstacle's disc from the anchor both ways along dir.
    const double behind_free =
        free_extent(anchor, -dir, options.max_travel);
    const double ahead_free = free_extent(anchor, dir, options.max_travel);
    const double length = std::min(UniformReal(rng, options.min_travel, options.max_travel),
                                   behind_free + ahead_free);
    if (length < options.min_travel) return false;
    // Part of the leg behind the anchor: inside both free extents, and the anchor at least
    // 10 % in from either end so the leg really crosses the route.
    const double lo = std::max(length - ahead_free, 0.1 * length);
    const double hi = std::min(behind_free, 0.9 * length);
    if (lo > hi) return false;
    const double back = UniformReal(rng, lo, hi);
    const Vec2 a = anchor - back * dir;
    const Vec2 b = anchor + (length - back) * dir;
    if (!walls->SweepClear(a, b, options.radius)) return false;
    if (SegmentPointDistance(a, b, start) < options.clear_of_start + options.radius ||
        SegmentPointDistance(a, b, goal) < options.clear_of_start + options.radius) {
      return false;
    }
    for (const Vec2& k_out : options.keep_out) {
      if (SegmentPointDistance(a, b, k_out) < options.keep_out_radius + options.radius) {
        return false;
      }
    }
    obstacle->radius = options.radius;
    obstacle->speed = options.speed;
    obstacle->mode = MotionMode::kYoyo;
    if (UniformReal(rng, 0.0, 1.0) < 0.5) {
      obstacle->path = {a, b};
    } else {
      obstacle->path = {b, a};
    }
    *anchor_arc = arc[i];
    *anchor_point = anchor;
    return true;
  };
  std::vector<int> per_interval(n, 0);
  for (int k = 0; k < n; ++k) {
    // Own interval first, then the others nearest first (k+1, k-1, k+2, ...).
    std::vector<int> order = {k};
    for (int d = 1; d < n; ++d) {
      if (k + d < n) order.push_back(k + d);
      if (k - d >= 0) order.push_back(k - d);
    }
    bool placed = false;
    for (int j : order) {
      if (per_interval[j] >= options.max_per_interval) continue;
      for (int attempt = 0; attempt < options.max_attempts && !placed; ++attempt) {
        DynamicObstacle obstacle;
        double anchor_arc = 0.0;
        Vec2 anchor = Vec2::Zero();
        if (!try_leg(j, &obstacle, &anchor_arc, &anchor)) continue;
        obstacle.name = "crowd_" + std::to_string(k);
        if (options.trigger_range > 0.0) {
          // The obstacle's own watcher, where its leg crosses the route.
          Watcher w;
          w.name = "watch_" + std::to_string(k);
          w.pos = anchor;
          w.range = options.trigger_range;
          obstacle.triggers = {w.name};
          scenario.watchers.push_back(w);
        }
        scenario.dynamic_obstacles.push_back(obstacle);
        result.anchor_arc.push_back(anchor_arc);
        result.interval.push_back(j);
        ++per_interval[j];
        if (j != k) ++result.moved;
        placed = true;
      }
      if (placed) break;
    }
    if (!placed) {
      result.failures.push_back("obstacle " + std::to_string(k) + ": no collision-free leg in " +
                                "route interval " + std::to_string(k) + " or any other interval " +
                                "with room (" + std::to_string(options.max_attempts) +
                                " attempts each)");
    }
  }
  result.placed = static_cast<int>(scenario.dynamic_obstacles.size());
  return result;
}

Scenario MakeCrowdScenario(const OccupancyGrid& map, const Vec2& start, const Vec2& goal,
                           const CrowdOptions& options) {
  CrowdScenario crowd = MakeCrowd(map, start, goal, options);
  if (crowd.placed < crowd.requested) {
    throw InputError(crowd.scenario.source, "num_obstacles", std::to_string(crowd.requested),
                     "placed only " + std::to_string(crowd.placed) + ": " +
                         crowd.failures.front());
  }
  return std::move(crowd.scenario);
}

}  // namespace stwp
