#include "stwp/sim/scene_family.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <utility>

#include "scene_layouts.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/esdf.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/validation.hpp"

namespace stwp {

using scene_detail::Box;
using scene_detail::SceneLayout;

std::optional<SceneKind> SceneKindFromString(const std::string& s) {
  SceneKind kind;
  if (FromName(s, kSceneKindNames, &kind)) return kind;
  return std::nullopt;
}

std::vector<SceneKind> AllSceneKinds() {
  std::vector<SceneKind> out;
  for (const EnumName<SceneKind>& row : kSceneKindNames) out.push_back(row.value);
  return out;
}

bool SceneFamilyOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "SceneFamilyOptions::");
  if (!std::isfinite(resolution) || resolution < 0.02 || resolution > 0.2) {
    return fail("resolution", resolution, "in [0.02, 0.2]");
  }
  if (!std::isfinite(min_width) || min_width < 10.0) return fail("min_width", min_width, ">= 10");
  if (!std::isfinite(max_width) || max_width < min_width || max_width > 200.0) {
    return fail("max_width", max_width, ">= min_width and <= 200");
  }
  if (!std::isfinite(min_height) || min_height < 10.0) {
    return fail("min_height", min_height, ">= 10");
  }
  if (!std::isfinite(max_height) || max_height < min_height || max_height > 200.0) {
    return fail("max_height", max_height, ">= min_height and <= 200");
  }
  if (!IsPositive(min_route)) return fail("min_route", min_route, "finite and > 0");
  if (!std::isfinite(max_route) || max_route < min_route) {
    return fail("max_route", max_route, "finite and >= min_route");
  }
  if (!IsPositive(robot_radius)) return fail("robot_radius", robot_radius, "finite and > 0");
  if (min_obstacles < 0) return fail("min_obstacles", min_obstacles, ">= 0");
  if (max_obstacles < min_obstacles)
    return fail("max_obstacles", max_obstacles, ">= min_obstacles");
  if (!IsPositive(obstacle_radius)) {
    return fail("obstacle_radius", obstacle_radius, "finite and > 0");
  }
  if (!IsPositive(min_speed)) return fail("min_speed", min_speed, "finite and > 0");
  if (!std::isfinite(max_speed) || max_speed < min_speed) {
    return fail("max_speed", max_speed, "finite and >= min_speed");
  }
  if (!std::isfinite(min_door) || min_door <= 2.0 * obstacle_radius) {
    return fail("min_door", min_door, "finite and > 2 x obstacle_radius");
  }
  if (!std::isfinite(max_door) || max_door < min_door) {
    return fail("max_door", max_door, "finite and >= min_door");
  }
  if (!std::isfinite(min_corridor) || min_corridor <= 2.0 * robot_radius) {
    return fail("min_corridor", min_corridor, "finite and > 2 x robot_radius");
  }
  if (!std::isfinite(max_corridor) || max_corridor < min_corridor) {
    return fail("max_corridor", max_corridor, "finite and >= min_corridor");
  }
  if (!IsPositive(min_trigger_range)) {
    return fail("min_trigger_range", min_trigger_range, "finite and > 0");
  }
  if (!std::isfinite(max_trigger_range) || max_trigger_range < min_trigger_range) {
    return fail("max_trigger_range", max_trigger_range, "finite and >= min_trigger_range");
  }
  if (!IsNonNegative(clear_of_start)) {
    return fail("clear_of_start", clear_of_start, "finite and >= 0");
  }
  if (!IsNonNegative(start_clearance)) {
    return fail("start_clearance", start_clearance, "finite and >= 0");
  }
  if (max_layout_attempts < 1) return fail("max_layout_attempts", max_layout_attempts, ">= 1");
  return true;
}

int SceneSummary::planned_total() const {
  int n = 0;
  for (int v : planned) n += v;
  return n;
}

int SceneSummary::placed_total() const {
  int n = 0;
  for (int v : placed) n += v;
  return n;
}

std::string SceneSummary::Brief() const {
  std::ostringstream os;
  os << placed_total() << "/" << requested << " obstacles (";
  for (int r = 0; r < kNumObstacleRoles; ++r) {
    os << (r ? ", " : "") << ToString(static_cast<ObstacleRole>(r)) << " " << placed[r] << "/"
       << planned[r];
  }
  os << "); " << doors << " doors, " << corridors << " corridor pieces, " << clutter << " clutter";
  if (!failures.empty()) os << "; " << failures.size() << " not placed";
  return os.str();
}

std::uint64_t SceneSeed(std::uint64_t family_seed, int index) {
  return DeriveSeed(family_seed, static_cast<std::uint64_t>(index), "scene");
}

std::string SceneName(SceneKind kind, int index) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%03d", index);
  return std::string(ToString(kind)) + "_" + buf;
}

std::vector<StaticCircle> NeverTriggeredDiscs(const GeneratedScene& scene) {
  std::vector<StaticCircle> out;
  for (std::size_t i = 0; i < scene.roles.size(); ++i) {
    if (scene.roles[i] != ObstacleRole::kParked) continue;
    const DynamicObstacle& d = scene.scenario.dynamic_obstacles[i];
    out.push_back({d.name, d.path.front(), d.radius});
  }
  return out;
}

namespace {

double SegmentPointDistance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double PolylineDistance(const std::vector<Vec2>& line, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  if (line.size() == 1) return (line[0] - p).norm();
  for (std::size_t i = 1; i < line.size(); ++i) {
    best = std::min(best, SegmentPointDistance(line[i - 1], line[i], p));
  }
  return best;
}

std::vector<double> ArcLengths(const std::vector<Vec2>& pts) {
  std::vector<double> arc(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) arc[i] = arc[i - 1] + (pts[i] - pts[i - 1]).norm();
  return arc;
}

// Route distances from one point over a coarse copy of the inflated grid (a coarse cell is
// free when all its fine cells are): a cheap filter for goal candidates and way-round checks
// before the exact FindGridPath. Coarse cells are at most 0.1 m, so a 0.3 m gap stays open.
// Dial's bucket queue over integer step costs 5 and 7 (1 and 1.4 cells: diagonals 1 % short),
// diagonal steps only where both orthogonal neighbours are free, as in FindGridPath.
class CoarseRouteField {
 public:
  CoarseRouteField(const OccupancyGrid& inflated, const Vec2& from) : grid_(inflated) {
    f_ = std::max(1, static_cast<int>(std::floor(0.1 / inflated.resolution() + 1e-9)));
    w_ = (inflated.width() + f_ - 1) / f_;
    h_ = (inflated.height() + f_ - 1) / f_;
    free_.assign(static_cast<std::size_t>(w_) * h_, 1);
    for (int iy = 0; iy < inflated.height(); ++iy) {
      for (int ix = 0; ix < inflated.width(); ++ix) {
        if (inflated.IsBlocked(ix, iy)) free_[Index(ix / f_, iy / f_)] = 0;
      }
    }
    dist_.assign(free_.size(), kUnreached);
    const Vec2i c = inflated.WorldToCell(from);
    if (!inflated.InBounds(c.x(), c.y())) return;
    const int s = Index(c.x() / f_, c.y() / f_);
    if (!free_[s]) return;
    std::vector<int> buckets[8];
    dist_[s] = 0;
    buckets[0].push_back(s);
    std::size_t pending = 1;
    for (std::int32_t d = 0; pending > 0; ++d) {
      std::vector<int>& bucket = buckets[d % 8];
      // Relaxing never adds to the current bucket (costs 5 and 7 < 8), so iterate by index.
      for (std::size_t k = 0; k < bucket.size(); ++k) {
        const int i = bucket[k];
        if (dist_[i] != d) continue;
        const int x = i % w_, y = i / w_;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (!Step(x, y, dx, dy)) continue;
            const int n = Index(x + dx, y + dy);
            const std::int32_t nd = d + (dx && dy ? 7 : 5);
            if (nd < dist_[n]) {
              dist_[n] = nd;
              buckets[nd % 8].push_back(n);
              ++pending;
            }
          }
        }
      }
      pending -= bucket.size();
      bucket.clear();
    }
  }
  /// Route distance [m] to p; +inf when unreachable or outside.
  double At(const Vec2& p) const {
    const int i = CellOf(p);
    if (i < 0 || dist_[i] == kUnreached) return std::numeric_limits<double>::infinity();
    return dist_[i] * (f_ * grid_.resolution() / 5.0);
  }
  /// The coarse route to p (steepest descent of the field from p's cell): `from`, coarse
  /// cell centres, p; empty when p is unreachable.
  std::vector<Vec2> PathTo(const Vec2& from, const Vec2& p) const {
    int i = CellOf(p);
    if (i < 0 || dist_[i] == kUnreached) return {};
    const double size = f_ * grid_.resolution();
    std::vector<Vec2> back = {p};
    while (dist_[i] > 0) {
      const int x = i % w_, y = i / w_;
      int best = i;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (Step(x, y, dx, dy) && dist_[Index(x + dx, y + dy)] < dist_[best]) {
            best = Index(x + dx, y + dy);
          }
        }
      }
      if (best == i) return {};
      i = best;
      back.push_back(grid_.origin() + size * Vec2(i % w_ + 0.5, i / w_ + 0.5));
    }
    back.back() = from;
    std::reverse(back.begin(), back.end());
    return back;
  }

 private:
  static constexpr std::int32_t kUnreached = std::numeric_limits<std::int32_t>::max();
  int Index(int cx, int cy) const { return cy * w_ + cx; }
  int CellOf(const Vec2& p) const {
    const Vec2i c = grid_.WorldToCell(p);
    return grid_.InBounds(c.x(), c.y()) ? Index(c.x() / f_, c.y() / f_) : -1;
  }
  // A move from (x, y) by (dx, dy) onto a free cell, diagonals without cutting a corner.
  bool Step(int x, int y, int dx, int dy) const {
    if (!dx && !dy) return false;
    const int nx = x + dx, ny = y + dy;
    if (nx < 0 || ny < 0 || nx >= w_ || ny >= h_ || !free_[Index(nx, ny)]) return false;
    return !(dx && dy) || (free_[Index(x + dx, y)] && free_[Index(x, y + dy)]);
  }
  const OccupancyGrid& grid_;
  int f_ = 1, w_ = 0, h_ = 0;
  std::vector<std::uint8_t> free_;
  std::vector<std::int32_t> dist_;
};

struct RouteChoice {
  Vec2 start = Vec2::Zero(), goal = Vec2::Zero();
  GridPathResult path;
};

// A start in a start region and a goal in a goal region, both with the wanted clearance,
// whose grid route on the inflated map is in [min_route, max_route]; false when none found.
bool PickStartGoal(const SceneLayout& l, const Esdf& esdf, const OccupancyGrid& inflated,
                   const SceneFamilyOptions& o, std::mt19937_64* rng, RouteChoice* out) {
  const double need = o.robot_radius + o.start_clearance;
  auto sample = [&](const std::vector<Box>& regions, Vec2* p) {
    if (regions.empty()) return false;
    for (int t = 0; t < 60; ++t) {
      const Box& b = regions[UniformIndex(*rng, regions.size())];
      *p = Vec2(UniformReal(*rng, b.x0, b.x1), UniformReal(*rng, b.y0, b.y1));
      if (esdf.Distance(*p) >= need && !inflated.IsBlockedWorld(*p)) return true;
    }
    return false;
  };
  for (int t = 0; t < 6; ++t) {
    Vec2 s;
    if (!sample(l.start_regions, &s)) continue;
    const CoarseRouteField field(inflated, s);
    std::vector<Vec2> candidates;
    for (int k = 0; k < 400 && candidates.size() < 24; ++k) {
      Vec2 g;
      if (!sample(l.goal_regions, &g)) break;
      const double d = field.At(g);
      if (d >= o.min_route + 0.5 && d <= o.max_route - 0.5) candidates.push_back(g);
    }
    for (int k = 0; k < 3 && !candidates.empty(); ++k) {
      const std::size_t pick = UniformIndex(*rng, candidates.size());
      const Vec2 g = candidates[pick];
      candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(pick));
      GridPathResult path = FindGridPath(inflated, s, g);
      if (path.ok() && path.length >= o.min_route && path.length <= o.max_route) {
        out->start = s;
        out->goal = g;
        out->path = std::move(path);
        return true;
      }
    }
  }
  return false;
}

std::string TwoDigits(int k) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%02d", k);
  return buf;
}

// Places the dynamic obstacles of one scene (docs/scenes.md, "Obstacles").
class ObstaclePlacer {
 public:
  ObstaclePlacer(const SceneLayout& l, const StaticMap& map, const SceneFamilyOptions& o,
                 std::uint64_t seed, int attempt, GeneratedScene* s)
      : l_(l),
        map_(map),
        esdf_(map.esdf),
        o_(o),
        rng_(MakeRng(seed, static_cast<std::uint64_t>(attempt), "scene_obstacles")),
        s_(s),
        blocked_inflated_(map.inflated) {}

  void Run() {
    SceneSummary& sum = s_->summary;
    const int n =
        o_.min_obstacles +
        static_cast<int>(Index(static_cast<std::size_t>(o_.max_obstacles - o_.min_obstacles) + 1));
    sum.requested = n;
    // Parking spots: doors and passages whose centre holds the obstacle disc clear of start
    // and goal.
    std::vector<OfficeDoor> spots;
    for (const auto* list : {&l_.doors, &l_.passages}) {
      for (const OfficeDoor& d : *list) {
        if (esdf_.Distance(d.center) >= o_.obstacle_radius + 0.5 * esdf_.resolution() &&
            FarFromEnds(d.center)) {
          spots.push_back(d);
        }
      }
    }
    std::vector<OfficeDoor> on_route = DoorsOnRoute(spots, s_->route);
    int& parked = sum.planned[static_cast<int>(ObstacleRole::kParked)];
    int& door = sum.planned[static_cast<int>(ObstacleRole::kDoor)];
    int& loop = sum.planned[static_cast<int>(ObstacleRole::kLoop)];
    int& along = sum.planned[static_cast<int>(ObstacleRole::kAlong)];
    int& cross = sum.planned[static_cast<int>(ObstacleRole::kCross)];
    parked = spots.empty() || n < 3 ? 0 : std::max(1, Round(n * U(0.05, 0.15)));
    // At most one parked obstacle goes on the route (a detour is enough), so the other
    // doors on it stay for the door obstacles.
    const int free_on_route =
        static_cast<int>(on_route.size()) - (parked > 0 && on_route.size() > 1 ? 1 : 0);
    door = on_route.empty() || n < 3
               ? 0
               : std::min(free_on_route, std::max(1, Round(n * U(0.1, 0.25))));
    loop = Round(n * U(0.1, 0.2));
    along = Round(n * U(0.15, 0.3));
    for (int* r : {&along, &loop, &door, &parked}) {
      const int excess = parked + door + loop + along - n;
      if (excess > 0) *r -= std::min(*r, excess);
    }
    cross = n - parked - door - loop - along;

    PlaceParked(parked, spots, on_route);
    route_ = s_->blocked_route.empty() ? s_->route : s_->blocked_route;
    arc_ = ArcLengths(route_);
    PlaceDoors(door, spots);
    PrepareRoute();
    PlaceOnRoute(ObstacleRole::kAlong, along);
    PlaceOnRoute(ObstacleRole::kLoop, loop);
    // Cross obstacles take the place of any obstacle of another role that did not fit.
    const int shortfall = parked + door + along + loop - Placed(ObstacleRole::kParked) -
                          Placed(ObstacleRole::kDoor) - Placed(ObstacleRole::kAlong) -
                          Placed(ObstacleRole::kLoop);
    PlaceOnRoute(ObstacleRole::kCross, cross + shortfall);
    PlaceParkedWatchers();
  }

 private:
  double U(double lo, double hi) { return UniformReal(rng_, lo, hi); }
  std::size_t Index(std::size_t n) { return UniformIndex(rng_, n); }
  static int Round(double x) { return static_cast<int>(std::lround(x)); }
  int Placed(ObstacleRole r) const { return s_->summary.placed[static_cast<int>(r)]; }
  double Speed() { return U(o_.min_speed, o_.max_speed); }
  double Range() { return U(o_.min_trigger_range, o_.max_trigger_range); }
  bool FarFromEnds(const Vec2& p) const {
    const double clear = o_.clear_of_start + o_.obstacle_radius;
    return (p - s_->scenario.start).norm() >= clear && (p - s_->scenario.goal).norm() >= clear;
  }
  bool SegmentFarFromEnds(const Vec2& a, const Vec2& b) const {
    const double clear = o_.clear_of_start + o_.obstacle_radius;
    return SegmentPointDistance(a, b, s_->scenario.start) >= clear &&
           SegmentPointDistance(a, b, s_->scenario.goal) >= clear;
  }
  // The segment keeps out of the used parking spots and the doors on the route.
  bool SegmentKeepsOut(const Vec2& a, const Vec2& b) const {
    for (const auto& [p, r] : keep_out_) {
      if (SegmentPointDistance(a, b, p) < r) return false;
    }
    return true;
  }
  void Fail(const std::string& what) { s_->summary.failures.push_back(what); }
  void Add(ObstacleRole role, DynamicObstacle d, const Watcher* w) {
    if (w) {
      d.triggers = {w->name};
      s_->scenario.watchers.push_back(*w);
    }
    s_->scenario.dynamic_obstacles.push_back(std::move(d));
    s_->roles.push_back(role);
    ++s_->summary.placed[static_cast<int>(role)];
  }
  std::string NextName(ObstacleRole role) {
    return std::string(ToString(role)) + "_" + TwoDigits(count_[static_cast<int>(role)]++);
  }
  // An obstacle of `role` parked at the spot, with a yoyo leg to `end`.
  DynamicObstacle SpotObstacle(ObstacleRole role, const OfficeDoor& spot, const Vec2& end) {
    DynamicObstacle d;
    d.name = NextName(role);
    d.radius = o_.obstacle_radius;
    d.speed = Speed();
    d.path = {spot.center, end};
    d.mode = MotionMode::kYoyo;
    return d;
  }
  // A short free yoyo leg from a parking spot through its door (either way, `prefer` first).
  bool SpotLeg(const OfficeDoor& spot, double prefer, double max_len, Vec2* end) {
    for (double sign : {prefer, -prefer}) {
      const Vec2 dir = sign * spot.across.normalized();
      const double ext = FreeExtent(spot.center, dir, max_len);
      if (ext < 1.0) continue;
      const Vec2 e = spot.center + dir * std::min(ext, U(1.5, max_len));
      if (!SegmentFarFromEnds(spot.center, e)) continue;
      *end = e;
      return true;
    }
    return false;
  }

  // Never-triggered obstacles, parked in a door or passage: on the route only where the
  // scene keeps a way round (unless allow_blocking), else off the route.
  void PlaceParked(int count, const std::vector<OfficeDoor>& spots,
                   const std::vector<OfficeDoor>& on_route) {
    std::vector<const OfficeDoor*> first, then;
    for (const OfficeDoor& d : spots) {
      const bool on = std::any_of(on_route.begin(), on_route.end(),
                                  [&](const OfficeDoor& r) { return r.name == d.name; });
      (on ? first : then).push_back(&d);
    }
    Shuffle(&first);
    Shuffle(&then);
    // One spot on the route first, then the spots off it, then the rest of the route's.
    if (!first.empty()) {
      then.insert(then.begin(), first.front());
      then.insert(then.end(), first.begin() + 1, first.end());
    }
    first = then;
    const double block = o_.obstacle_radius + o_.robot_radius;
    bool on_route_parked = false;
    std::size_t next = 0;
    for (int k = 0; k < count; ++k) {
      bool placed = false;
      for (; next < first.size() && !placed; ++next) {
        const OfficeDoor& spot = *first[next];
        Vec2 end;
        if (!SpotLeg(spot, Index(2) ? 1.0 : -1.0, 3.0, &end)) continue;
        // The disc grown by the robot radius covers the robot-radius inflation of the disc,
        // so a way found here is a way on the map with the disc in it.
        OccupancyGrid test = blocked_inflated_;
        test.FillCircle(spot.center, block);
        // Only where a way no longer than max_route remains, measured on the coarse field
        // (which only closes gaps, never opens one); the exact route follows below. Checked
        // for every spot: an earlier parked obstacle may have moved the way onto this one.
        if (!o_.allow_blocking &&
            !(checks_++ < kMaxParkedChecks &&
              CoarseRouteField(test, s_->scenario.start).At(s_->scenario.goal) <=
                  o_.max_route - 0.5)) {
          continue;
        }
        if (PolylineDistance(s_->route, spot.center) < block + 2.0 * esdf_.resolution()) {
          on_route_parked = true;  // the shortest route changes
        }
        blocked_inflated_ = std::move(test);
        Add(ObstacleRole::kParked, SpotObstacle(ObstacleRole::kParked, spot, end), nullptr);
        // Its watcher is placed when the route is final (PlaceParkedWatchers).
        DynamicObstacle& d = s_->scenario.dynamic_obstacles.back();
        d.triggers = {"watch_" + d.name};
        used_spots_.push_back(spot.name);
        keep_out_.emplace_back(spot.center, 2.0 * o_.obstacle_radius + 0.5);
        placed = true;
      }
      if (!placed) {
        Fail(std::string("parked obstacle ") + std::to_string(k) +
             ": no door or passage left where it leaves a way round (a cross obstacle takes " +
             "its place)");
      }
    }
    if (on_route_parked) {
      // The coarse route is enough to lay obstacles on (an exact search round a blocked door
      // can cost half a second on an 80 x 40 m map).
      const CoarseRouteField field(blocked_inflated_, s_->scenario.start);
      s_->blocked_route = field.PathTo(s_->scenario.start, s_->scenario.goal);
      s_->blocked_route_length =
          s_->blocked_route.empty() ? 0.0 : ArcLengths(s_->blocked_route).back();
    } else {
      s_->blocked_route = s_->route;
      s_->blocked_route_length = s_->route_length;
    }
  }

  // Obstacles parked in a door on the route, set off by a watcher on the route before it.
  void PlaceDoors(int count, const std::vector<OfficeDoor>& spots) {
    std::vector<OfficeDoor> free_spots;
    for (const OfficeDoor& d : spots) {
      if (std::find(used_spots_.begin(), used_spots_.end(), d.name) == used_spots_.end()) {
        free_spots.push_back(d);
      }
    }
    std::vector<OfficeDoor> crossed =
        route_.empty() ? std::vector<OfficeDoor>{} : DoorsOnRoute(free_spots, route_);
    std::vector<const OfficeDoor*> order;
    for (const OfficeDoor& d : crossed) order.push_back(&d);
    Shuffle(&order);
    std::size_t next = 0;
    for (int k = 0; k < count; ++k) {
      bool placed = false;
      for (; next < order.size() && !placed; ++next) {
        const OfficeDoor& spot = *order[next];
        std::size_t ic = 0;
        for (std::size_t i = 1; i < route_.size(); ++i) {
          if ((route_[i] - spot.center).norm() < (route_[ic] - spot.center).norm()) ic = i;
        }
        const double sw = arc_[ic] - U(1.5, 4.0);
        if (sw < 0.5) continue;
        std::size_t iw = ic;
        while (iw > 0 && arc_[iw] > sw) --iw;
        Watcher w;
        w.pos = route_[iw];
        w.range = Range();
        // Out of the door towards the robot's side, or away from it.
        const double toward = (w.pos - spot.center).dot(spot.across) >= 0.0 ? 1.0 : -1.0;
        Vec2 end;
        if (!SpotLeg(spot, Index(2) ? toward : -toward, 4.0, &end)) continue;
        const DynamicObstacle d = SpotObstacle(ObstacleRole::kDoor, spot, end);
        w.name = "watch_" + d.name;
        Add(ObstacleRole::kDoor, d, &w);
        used_spots_.push_back(spot.name);
        keep_out_.emplace_back(spot.center, 1.0 + o_.obstacle_radius);
        placed = true;
      }
      if (!placed) {
        Fail(std::string("door obstacle ") + std::to_string(k) +
             ": no door or passage on the route left with room for its watcher before it (a " +
             "cross obstacle takes its place)");
      }
    }
  }

  // Keep-outs and the stretch of the route the moving obstacles are spread over.
  void PrepareRoute() {
    // Real doors on the route stay clear (crossing a doorway is the door obstacles' job);
    // maze passages and aisle mouths are ordinary corridor.
    if (!route_.empty()) {
      for (const OfficeDoor& d : DoorsOnRoute(l_.doors, route_)) {
        keep_out_.emplace_back(d.center, 1.0 + o_.obstacle_radius);
      }
    }
    const double clear = o_.clear_of_start + o_.obstacle_radius + 0.5;
    for (std::size_t i = 0; i < route_.size(); ++i) {
      if ((route_[i] - s_->scenario.start).norm() > clear &&
          (route_[i] - s_->scenario.goal).norm() > clear) {
        eligible_.push_back(i);
      }
    }
  }

  // How far the obstacle's disc moves from p along the unit vector dir (up to `limit`) and
  // stays clear of the walls (StaticMap::SweepClearFraction); 0 when it is not clear at p.
  double FreeExtent(const Vec2& p, const Vec2& dir, double limit) const {
    return limit * std::max(0.0, map_.SweepClearFraction(p, p + limit * dir, o_.obstacle_radius));
  }

  // A straight leg through p along the unit vector dir, of length in [min_len, max_len]
  // (shortened to the free extent), with p at least `inset` of the length in from either end;
  // false when none is free, near start / goal or in a keep-out.
  bool Leg(const Vec2& p, const Vec2& dir, double min_len, double max_len, double inset, Vec2* a,
           Vec2* b) {
    const double back = FreeExtent(p, -dir, max_len);
    const double fwd = FreeExtent(p, dir, max_len);
    const double len = std::min(U(min_len, max_len), back + fwd);
    if (len < min_len) return false;
    const double lo = std::max(len - fwd, inset * len), hi = std::min(back, (1.0 - inset) * len);
    if (lo > hi) return false;
    *a = p - dir * U(lo, hi);
    *b = *a + dir * len;
    return map_.SweepClear(*a, *b, o_.obstacle_radius) && SegmentFarFromEnds(*a, *b) &&
           SegmentKeepsOut(*a, *b);
  }

  // `count` obstacles of a moving role spread over the eligible route by arc length: the
  // k-th in the k-th of `count` equal stretches (anywhere after 40 failed attempts).
  //   cross: a yoyo leg of 0.8-6 m across the route, within 60 degrees of its normal;
  //   along: a yoyo leg of 2-8 m along the route, up to 0.5 m to its side;
  //   loop:  a rectangle of 1.6-6 x 0.3-3 m over or beside the route.
  // Half of the along and loop obstacles and three quarters of the cross ones wait for a
  // watcher on the route where they are placed.
  void PlaceOnRoute(ObstacleRole role, int count) {
    constexpr double kMaxTilt = 60.0 * 3.14159265358979323846 / 180.0;
    for (int k = 0; k < count; ++k) {
      bool placed = false;
      for (int attempt = 0; attempt < 80 && !placed && !eligible_.empty(); ++attempt) {
        const double f = attempt < 40 ? (k + U(0.0, 1.0)) / count : U(0.0, 1.0);
        const std::size_t i = eligible_[std::min(
            eligible_.size() - 1,
            static_cast<std::size_t>(f * static_cast<double>(eligible_.size())))];
        Vec2 tangent = route_[std::min(i + 4, route_.size() - 1)] - route_[i >= 4 ? i - 4 : 0];
        if (tangent.norm() < 1e-9) continue;
        tangent.normalize();
        const Vec2 normal(-tangent.y(), tangent.x());
        DynamicObstacle d;
        d.radius = o_.obstacle_radius;
        d.speed = Speed();
        d.mode = MotionMode::kYoyo;
        Vec2 a, b;
        if (role == ObstacleRole::kCross) {
          const double tilt = U(-kMaxTilt, kMaxTilt);
          const Vec2 dir = std::cos(tilt) * normal + std::sin(tilt) * tangent;
          if (!Leg(route_[i] + tangent * U(-0.3, 0.3), dir, 0.8, 6.0, 0.1, &a, &b)) continue;
          d.path = {a, b};
        } else if (role == ObstacleRole::kAlong) {
          if (!Leg(route_[i] + normal * U(-0.5, 0.5), tangent, 2.0, 8.0, 0.0, &a, &b)) continue;
          d.path = {a, b};
        } else {
          const Vec2 c = route_[i] + normal * U(-1.5, 1.5);
          const double hx = U(0.8, 3.0), hy = U(0.15, 1.5);
          std::vector<Vec2> corners = {
              c + tangent * hx + normal * hy, c - tangent * hx + normal * hy,
              c - tangent * hx - normal * hy, c + tangent * hx - normal * hy};
          bool ok = true;
          for (std::size_t e = 0; e < 4 && ok; ++e) {
            const Vec2& p = corners[e];
            const Vec2& q = corners[(e + 1) % 4];
            ok = map_.SweepClear(p, q, d.radius) && SegmentFarFromEnds(p, q) &&
                 SegmentKeepsOut(p, q);
          }
          if (!ok) continue;
          if (Index(2)) std::reverse(corners.begin(), corners.end());
          std::rotate(corners.begin(), corners.begin() + static_cast<std::ptrdiff_t>(Index(4)),
                      corners.end());
          d.path = corners;
          d.mode = MotionMode::kLoop;
        }
        if (d.mode == MotionMode::kYoyo && Index(2)) std::swap(d.path[0], d.path[1]);
        d.name = NextName(role);
        const double watch_share = role == ObstacleRole::kCross ? 0.75 : 0.5;
        if (U(0.0, 1.0) < watch_share) {
          Watcher w;
          w.name = "watch_" + d.name;
          w.pos = route_[i];
          w.range = Range();
          Add(role, d, &w);
        } else {
          Add(role, d, nullptr);
        }
        placed = true;
      }
      if (!placed) {
        Fail(std::string(ToString(role)) + " obstacle " + std::to_string(k) +
             ": no free place near its stretch of the route in 80 attempts" +
             (role == ObstacleRole::kCross ? "" : " (a cross obstacle takes its place)"));
      }
    }
  }

  // Watchers of the parked obstacles: free points farther than range + 2 m from both routes,
  // or, when none is found, outside the map (so they can never fire).
  void PlaceParkedWatchers() {
    const Vec2 lo = l_.grid.min_corner(), hi = l_.grid.max_corner();
    for (std::size_t i = 0; i < s_->roles.size(); ++i) {
      if (s_->roles[i] != ObstacleRole::kParked) continue;
      const DynamicObstacle& d = s_->scenario.dynamic_obstacles[i];
      Watcher w;
      w.name = d.triggers.front();
      w.range = Range();
      bool found = false;
      for (int t = 0; t < 300 && !found; ++t) {
        const Vec2 p(U(lo.x(), hi.x()), U(lo.y(), hi.y()));
        found = esdf_.Distance(p) > 0.0 && PolylineDistance(s_->route, p) > w.range + 2.0 &&
                (route_.empty() || PolylineDistance(route_, p) > w.range + 2.0);
        if (found) w.pos = p;
      }
      if (!found) w.pos = lo - Vec2(w.range + 5.0, w.range + 5.0);
      s_->scenario.watchers.push_back(w);
    }
  }

  template <typename T>
  void Shuffle(std::vector<T>* v) {
    for (std::size_t i = v->size(); i > 1; --i) std::swap((*v)[i - 1], (*v)[Index(i)]);
  }

  const SceneLayout& l_;
  const StaticMap& map_;
  const Esdf& esdf_;
  const SceneFamilyOptions& o_;
  std::mt19937_64 rng_;
  GeneratedScene* s_;
  OccupancyGrid blocked_inflated_;  ///< inflated map, parked discs grown by the robot radius
  std::vector<Vec2> route_;         ///< the route the moving obstacles are laid on
  std::vector<double> arc_;
  std::vector<std::size_t> eligible_;  ///< route indices far enough from start and goal
  std::vector<std::string> used_spots_;
  std::vector<std::pair<Vec2, double>> keep_out_;  ///< (point, distance) legs keep from
  int count_[kNumObstacleRoles] = {};
  static constexpr int kMaxParkedChecks = 10;  ///< way-round checks per scene (~40 ms each)
  int checks_ = 0;
};

}  // namespace

GeneratedScene GenerateScene(SceneKind kind, std::uint64_t seed, const SceneFamilyOptions& o) {
  ValidateOrThrow(o, "<scene family>", "options");
  const Stopwatch watch;
  GeneratedScene out;
  out.kind = kind;
  out.seed = seed;
  for (int attempt = 0; attempt < o.max_layout_attempts; ++attempt) {
    out.layout_attempts = attempt + 1;
    std::mt19937_64 layout_rng = MakeRng(seed, static_cast<std::uint64_t>(attempt),
                                         std::string("scene_layout_") + ToString(kind));
    const SceneLayout layout = scene_detail::MakeLayout(kind, o, &layout_rng);
    const auto map = StaticMap::Build(layout.grid, o.robot_radius);
    const Esdf& esdf = map->esdf;
    const OccupancyGrid& inflated = map->inflated;
    std::mt19937_64 route_rng = MakeRng(seed, static_cast<std::uint64_t>(attempt), "scene_route");
    RouteChoice choice;
    if (!PickStartGoal(layout, esdf, inflated, o, &route_rng, &choice)) continue;

    out.grid = layout.grid;
    out.doors = layout.doors;
    out.passages = layout.passages;
    out.corridors = layout.corridors;
    out.route = choice.path.points;
    out.route_length = choice.path.length;
    Scenario& sc = out.scenario;
    sc.name = std::string(ToString(kind)) + "_" + std::to_string(seed);
    sc.source = "<scene family>";
    sc.map = "map.yaml";
    sc.start = choice.start;
    sc.goal = choice.goal;
    // Heading: towards the route point about 1 m ahead.
    Vec2 ahead = out.route.back();
    for (const Vec2& p : out.route) {
      if ((p - sc.start).norm() >= 1.0) {
        ahead = p;
        break;
      }
    }
    sc.start_yaw = std::atan2(ahead.y() - sc.start.y(), ahead.x() - sc.start.x());
    sc.seed = seed;
    sc.robot.radius = o.robot_radius;
    out.summary.doors = static_cast<int>(layout.doors.size());
    out.summary.corridors = static_cast<int>(layout.corridors.size());
    out.summary.clutter = layout.clutter;
    ObstaclePlacer(layout, *map, o, seed, attempt, &out).Run();
    out.status = SceneStatus::kOk;
    out.message.clear();
    out.time_s = watch.Seconds();
    return out;
  }
  out.status = SceneStatus::kNoLayout;
  out.message = std::string("no ") + ToString(kind) + " layout with a start and goal " +
                FormatNumber(o.min_route) + "-" + FormatNumber(o.max_route) +
                " m apart along the grid route in " + std::to_string(o.max_layout_attempts) +
                " attempts (seed " + std::to_string(seed) + ")";
  out.time_s = watch.Seconds();
  return out;
}

}  // namespace stwp
