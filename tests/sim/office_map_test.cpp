#include "stwp/sim/office_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "stwp/core/grid_path.hpp"
#include "stwp/core/map_io.hpp"

namespace stwp {
namespace {

const OccupancyGrid& Office() {
  static const OccupancyGrid office = MakeOfficeMap();
  return office;
}
const OccupancyGrid& InflatedOffice() {
  static const OccupancyGrid inflated = Office().Inflated(0.3);
  return inflated;
}

TEST(OfficeMapTest, SizeAndDeterminism) {
  const OccupancyGrid& g = Office();
  EXPECT_EQ(g.width(), 600);
  EXPECT_EQ(g.height(), 400);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  EXPECT_EQ(g.origin(), Vec2(0.0, 0.0));
  EXPECT_EQ(MakeOfficeMap().cells(), g.cells());
  // Walls and furniture, but mostly free space.
  const double blocked = static_cast<double>(g.CountBlocked()) / g.cells().size();
  EXPECT_GT(blocked, 0.08);
  EXPECT_LT(blocked, 0.35);
  // Closed by outer walls.
  for (int ix = 0; ix < g.width(); ++ix) {
    EXPECT_TRUE(g.IsBlocked(ix, 0));
    EXPECT_TRUE(g.IsBlocked(ix, g.height() - 1));
  }
  for (int iy = 0; iy < g.height(); ++iy) {
    EXPECT_TRUE(g.IsBlocked(0, iy));
    EXPECT_TRUE(g.IsBlocked(g.width() - 1, iy));
  }
}

TEST(OfficeMapTest, CommittedFileEqualsGeneratedMap) {
  const std::string path = std::string(STWP_SOURCE_DATA_DIR) + "/sim/data/office/office.yaml";
  const OccupancyGrid loaded = LoadRosMap(path);
  EXPECT_EQ(loaded.width(), Office().width());
  EXPECT_EQ(loaded.height(), Office().height());
  EXPECT_EQ(loaded.resolution(), Office().resolution());
  EXPECT_EQ(loaded.origin(), Office().origin());
  EXPECT_EQ(loaded.cells(), Office().cells())
      << "regenerate with: stwp-demo-esdf --write-map sim/data/office/office.yaml";
}

TEST(OfficeMapTest, StartAndGoalAreFreeConnectedAndFarApart) {
  const OccupancyGrid& inflated = InflatedOffice();
  EXPECT_FALSE(inflated.IsBlockedWorld(OfficeStart()));
  EXPECT_FALSE(inflated.IsBlockedWorld(OfficeGoal()));
  const GridPathResult route = FindGridPath(inflated, OfficeStart(), OfficeGoal());
  ASSERT_TRUE(route.ok()) << route.message;
  const double straight = (OfficeGoal() - OfficeStart()).norm();
  EXPECT_GT(straight, 20.0);
  // The route has to go through doors and along the corridor, not straight across.
  EXPECT_GT(route.length, 1.15 * straight);
  // ... and it turns: count heading changes of more than 30 degrees over 1 m stretches.
  int turns = 0;
  double last_heading = std::nan("");
  for (std::size_t i = 20; i < route.points.size(); i += 20) {
    const Vec2 d = route.points[i] - route.points[i - 20];
    const double heading = std::atan2(d.y(), d.x());
    if (!std::isnan(last_heading) && std::abs(WrapAngle(heading - last_heading)) > 0.5) ++turns;
    last_heading = heading;
  }
  EXPECT_GE(turns, 3);
}

TEST(OfficeMapTest, DoorsArePassable) {
  const OccupancyGrid& raw = Office();
  const OccupancyGrid& inflated = InflatedOffice();
  const std::vector<OfficeDoor> doors = OfficeDoors();
  EXPECT_GE(doors.size(), 9u);
  for (const OfficeDoor& door : doors) {
    SCOPED_TRACE(door.name);
    EXPECT_GE(door.width, 1.0);
    const Vec2 along(-door.across.y(), door.across.x());
    // The gap is free over its whole width (one cell in from each jamb) ...
    for (double s = -0.5 * door.width + 0.05; s <= 0.5 * door.width - 0.05; s += 0.025) {
      EXPECT_FALSE(raw.IsBlockedWorld(door.center + s * along)) << s;
    }
    // ... and really is a gap in a wall: blocked just beyond the jambs.
    EXPECT_TRUE(raw.IsBlockedWorld(door.center + (0.5 * door.width + 0.05) * along));
    EXPECT_TRUE(raw.IsBlockedWorld(door.center - (0.5 * door.width + 0.05) * along));
    // A robot of radius 0.3 fits through and reaches both sides from the start.
    for (double t : {-0.6, 0.0, 0.6}) {
      const Vec2 p = door.center + t * door.across;
      EXPECT_FALSE(inflated.IsBlockedWorld(p)) << t;
      EXPECT_TRUE(FindGridPath(inflated, OfficeStart(), p).ok()) << t;
    }
  }
}

std::vector<std::string> Names(const std::vector<OfficeDoor>& doors) {
  std::vector<std::string> names;
  for (const OfficeDoor& d : doors) names.push_back(d.name);
  return names;
}

TEST(OfficeMapTest, DefaultRouteHasNoGapNarrowerThan1p3m) {
  // With 0.65 m of inflation (free gaps >= 1.3 m only) the route still goes the same way
  // (same doors) and hardly longer: no door or furniture gap on it is narrower.
  const GridPathResult narrow = FindGridPath(InflatedOffice(), OfficeStart(), OfficeGoal());
  const GridPathResult wide = FindGridPath(Office().Inflated(0.65), OfficeStart(), OfficeGoal());
  ASSERT_TRUE(narrow.ok());
  ASSERT_TRUE(wide.ok()) << wide.message;
  const std::vector<std::string> doors = Names(DoorsOnRoute(OfficeDoors(), narrow.points));
  EXPECT_EQ(doors, (std::vector<std::string>{"B1-corridor", "T4-corridor", "T4-T5"}));
  EXPECT_EQ(Names(DoorsOnRoute(OfficeDoors(), wide.points)), doors);
  EXPECT_LT(wide.length, 1.03 * narrow.length);
}

TEST(OfficeMapTest, DoorsOnRouteAreTheGapsTheRouteCrosses) {
  const std::vector<OfficeDoor> doors = OfficeDoors();
  // A route along the corridor crosses no door; one from room B2 into the corridor crosses
  // B2's door only.
  EXPECT_TRUE(DoorsOnRoute(doors, {Vec2(1.0, 10.0), Vec2(29.0, 10.0)}).empty());
  const OfficeDoor& b2 = doors[1];
  ASSERT_EQ(b2.name, "B2-corridor");
  EXPECT_EQ(Names(DoorsOnRoute(doors, {b2.center - b2.across, b2.center + b2.across})),
            std::vector<std::string>{"B2-corridor"});
  // Passing beside the jamb, outside the gap, does not count.
  const Vec2 along(-b2.across.y(), b2.across.x());
  const Vec2 beside = b2.center + (0.5 * b2.width + 0.2) * along;
  EXPECT_TRUE(DoorsOnRoute(doors, {beside - b2.across, beside + b2.across}).empty());
}

// -----------------------------------------------------------------------------------------
// Crowd scenarios
// -----------------------------------------------------------------------------------------

double SegmentDistance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

bool SegmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  return d1 * d2 <= 0.0 && d3 * d4 <= 0.0;
}

/// The options the main experiment uses: keep-out around the doors on the route.
CrowdOptions ExperimentOptions(int n, double v, std::uint64_t seed) {
  CrowdOptions options;
  options.num_obstacles = n;
  options.speed = v;
  options.seed = seed;
  for (const OfficeDoor& d :
       DoorsOnRoute(OfficeDoors(), CrowdRoute(Office(), OfficeStart(), OfficeGoal(), options))) {
    options.keep_out.push_back(d.center);
  }
  return options;
}

TEST(OfficeMapTest, CrowdScenarioGridOfThePaper) {
  const OccupancyGrid& raw = Office();
  for (int n : {5, 10, 20}) {
    for (double v : {0.3, 0.5, 1.0}) {
      SCOPED_TRACE(::testing::Message() << n << " obstacles at " << v << " m/s");
      const CrowdOptions options = ExperimentOptions(n, v, 7);
      const CrowdScenario crowd = MakeCrowd(raw, OfficeStart(), OfficeGoal(), options);
      const Scenario& s = crowd.scenario;
      EXPECT_EQ(s.start, OfficeStart());
      EXPECT_EQ(s.goal, OfficeGoal());
      EXPECT_EQ(s.seed, 7u);
      // All requested obstacles placed, and the counts say so.
      EXPECT_EQ(crowd.requested, n);
      EXPECT_EQ(crowd.placed, n);
      EXPECT_TRUE(crowd.failures.empty());
      ASSERT_EQ(static_cast<int>(s.dynamic_obstacles.size()), n);
      ASSERT_EQ(s.watchers.size(), s.dynamic_obstacles.size());
      // The route is the one CrowdRoute gives, searched with the wider inflation.
      EXPECT_EQ(crowd.route, CrowdRoute(raw, OfficeStart(), OfficeGoal(), options));
      EXPECT_DOUBLE_EQ(crowd.route_inflation, options.robot_radius + options.route_clearance);
      ValidateScenario(s, raw);  // structurally valid, triggers name watchers
      for (std::size_t k = 0; k < s.dynamic_obstacles.size(); ++k) {
        const DynamicObstacle& o = s.dynamic_obstacles[k];
        SCOPED_TRACE(o.name);
        EXPECT_EQ(o.speed, v);
        EXPECT_EQ(o.radius, options.radius);
        EXPECT_EQ(o.mode, MotionMode::kYoyo);
        ASSERT_EQ(o.path.size(), 2u);
        const Vec2 a = o.path[0], b = o.path[1];
        const double length = (b - a).norm();
        EXPECT_GE(length, options.min_travel - 1e-9);
        EXPECT_LE(length, options.max_travel + 1e-9);
        // Its own watcher, on its leg and on the route, with the configured range.
        ASSERT_EQ(o.triggers.size(), 1u);
        const Watcher& w = s.watchers[k];
        EXPECT_EQ(o.triggers[0], w.name);
        EXPECT_EQ(w.range, options.trigger_range);
        EXPECT_LT(SegmentDistance(a, b, w.pos), 1e-9);
        EXPECT_NE(std::find(crowd.route.begin(), crowd.route.end(), w.pos), crowd.route.end());
        // Clear of the robot's start and goal.
        EXPECT_GE(SegmentDistance(a, b, OfficeStart()), options.clear_of_start);
        EXPECT_GE(SegmentDistance(a, b, OfficeGoal()), options.clear_of_start);
        // The leg is collision-free for the obstacle's disc: no blocked cell centre within
        // the radius of any point of the leg.
        const Vec2i lo = raw.WorldToCell(a.cwiseMin(b) - Vec2::Constant(o.radius + 0.1));
        const Vec2i hi = raw.WorldToCell(a.cwiseMax(b) + Vec2::Constant(o.radius + 0.1));
        for (int iy = lo.y(); iy <= hi.y(); ++iy) {
          for (int ix = lo.x(); ix <= hi.x(); ++ix) {
            if (raw.IsBlocked(ix, iy)) {
              ASSERT_GT(SegmentDistance(a, b, raw.CellToWorld(ix, iy)), o.radius)
                  << ix << "," << iy;
            }
          }
        }
        // The leg crosses the route.
        bool crosses = false;
        for (std::size_t i = 1; i < crowd.route.size() && !crosses; ++i) {
          crosses = SegmentsIntersect(a, b, crowd.route[i - 1], crowd.route[i]);
        }
        EXPECT_TRUE(crosses);
      }
    }
  }
}

TEST(OfficeMapTest, CrowdObstaclesWaitForTheirWatchers) {
  const CrowdScenario crowd =
      MakeCrowd(Office(), OfficeStart(), OfficeGoal(), ExperimentOptions(20, 0.5, 3));
  const Scenario& s = crowd.scenario;
  ScenarioClock clock(s);
  // Walk the robot along the route at 0.5 m/s; record when each watcher latches.
  const std::vector<Vec2>& route = crowd.route;
  std::vector<double> arc(route.size(), 0.0);
  for (std::size_t i = 1; i < route.size(); ++i)
    arc[i] = arc[i - 1] + (route[i] - route[i - 1]).norm();
  clock.Update(0.0, route.front());
  int waiting_at_start = 0;
  for (int i = 0; i < clock.num_obstacles(); ++i) {
    if (!std::isfinite(clock.ActivationTime(i))) {
      ++waiting_at_start;
      // Not triggered: it stands at the start of its leg.
      EXPECT_EQ(clock.Position(i, 5.0), s.dynamic_obstacles[i].path[0]);
      EXPECT_EQ(clock.Velocity(i, 5.0), Vec2::Zero());
    }
  }
  // The robot starts far from most crossings: most obstacles wait at t = 0.
  EXPECT_GE(waiting_at_start, 15);
  for (std::size_t i = 0; i < route.size(); ++i) {
    const double t = arc[i] / 0.5;
    clock.Update(t, route[i]);
    for (int j = 0; j < clock.num_watchers(); ++j) {
      const Watcher& w = clock.watcher(j);
      // Latched exactly when the robot is first within range.
      if ((route[i] - w.pos).norm() <= w.range) {
        EXPECT_TRUE(clock.IsTriggered(w.name));
      }
    }
  }
  // Every watcher fired on the way (each sits on the route), each obstacle moved after.
  for (int i = 0; i < clock.num_obstacles(); ++i) {
    const double start = clock.ActivationTime(i);
    ASSERT_TRUE(std::isfinite(start)) << s.dynamic_obstacles[i].name;
    EXPECT_EQ(clock.Position(i, start), s.dynamic_obstacles[i].path[0]);
    EXPECT_GT((clock.Position(i, start + 1.0) - s.dynamic_obstacles[i].path[0]).norm(), 0.49);
  }
  // trigger_range = 0: no watchers, everything moves from t = 0.
  CrowdOptions free_running = ExperimentOptions(20, 0.5, 3);
  free_running.trigger_range = 0.0;
  const Scenario f = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), free_running);
  EXPECT_TRUE(f.watchers.empty());
  for (const DynamicObstacle& o : f.dynamic_obstacles) EXPECT_TRUE(o.triggers.empty());
}

TEST(OfficeMapTest, CrowdScenarioIsDeterministicInTheSeed) {
  const CrowdOptions options = ExperimentOptions(10, 0.5, 1);
  const CrowdScenario a = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), options);
  const CrowdScenario b = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), options);
  CrowdOptions other = options;
  other.seed = 2;
  const CrowdScenario c = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), other);
  ASSERT_EQ(a.scenario.dynamic_obstacles.size(), b.scenario.dynamic_obstacles.size());
  ASSERT_EQ(a.scenario.dynamic_obstacles.size(), c.scenario.dynamic_obstacles.size());
  EXPECT_EQ(SerializeScenario(a.scenario), SerializeScenario(b.scenario));
  EXPECT_EQ(a.anchor_arc, b.anchor_arc);
  EXPECT_EQ(a.interval, b.interval);
  bool any_difference = false;
  for (std::size_t i = 0; i < a.scenario.dynamic_obstacles.size(); ++i) {
    any_difference |= a.scenario.dynamic_obstacles[i].path != c.scenario.dynamic_obstacles[i].path;
  }
  EXPECT_TRUE(any_difference);
}

TEST(OfficeMapTest, CrowdLegsKeepOutOfTheDoorsOnTheRoute) {
  const std::vector<OfficeDoor> on_route = DoorsOnRoute(
      OfficeDoors(), CrowdRoute(Office(), OfficeStart(), OfficeGoal(), CrowdOptions()));
  ASSERT_EQ(on_route.size(), 3u);
  bool some_leg_near_a_door_without = false;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const CrowdOptions options = ExperimentOptions(20, 0.5, seed);
    ASSERT_EQ(options.keep_out.size(), on_route.size());
    const Scenario s = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
    ASSERT_EQ(s.dynamic_obstacles.size(), 20u);
    for (const DynamicObstacle& o : s.dynamic_obstacles) {
      for (const OfficeDoor& door : on_route) {
        EXPECT_GE(SegmentDistance(o.path[0], o.path[1], door.center),
                  options.keep_out_radius + o.radius - 1e-9)
            << o.name << " near " << door.name << " (seed " << seed << ")";
        // ... so no leg runs through the gap of a door the robot has to pass.
        const Vec2 along(-door.across.y(), door.across.x());
        EXPECT_FALSE(SegmentsIntersect(o.path[0], o.path[1],
                                       door.center - 0.5 * door.width * along,
                                       door.center + 0.5 * door.width * along))
            << o.name << " across " << door.name << " (seed " << seed << ")";
      }
    }
    CrowdOptions free_options = options;
    free_options.keep_out.clear();
    const Scenario f = MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), free_options);
    for (const DynamicObstacle& o : f.dynamic_obstacles) {
      for (const OfficeDoor& door : on_route) {
        some_leg_near_a_door_without |=
            SegmentDistance(o.path[0], o.path[1], door.center) < options.keep_out_radius + o.radius;
      }
    }
  }
  // Without the keep-out the generator does put legs at those doors: the option matters.
  EXPECT_TRUE(some_leg_near_a_door_without);
  CrowdOptions bad;
  bad.keep_out_radius = -1.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("keep_out_radius"), std::string::npos);
}

TEST(OfficeMapTest, CrowdObstaclesAreSpreadAlongTheRoute) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const CrowdOptions options = ExperimentOptions(20, 0.5, seed);
    const CrowdScenario crowd = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), options);
    ASSERT_EQ(crowd.placed, 20);
    ASSERT_EQ(crowd.interval.size(), 20u);
    ASSERT_EQ(crowd.anchor_arc.size(), 20u);
    const double slot = (crowd.span_end - crowd.span_begin) / 20.0;
    EXPECT_GT(crowd.span_end - crowd.span_begin, 25.0);
    std::vector<int> per_interval(20, 0);
    int own = 0;
    for (int k = 0; k < 20; ++k) {
      const int j = crowd.interval[k];
      ASSERT_GE(j, 0);
      ASSERT_LT(j, 20);
      ++per_interval[j];
      own += j == k ? 1 : 0;
      // The anchor lies in the interval it is reported in.
      EXPECT_GE(crowd.anchor_arc[k], crowd.span_begin + slot * j);
      EXPECT_LE(crowd.anchor_arc[k], crowd.span_begin + slot * (j + 1));
    }
    for (int j = 0; j < 20; ++j) EXPECT_LE(per_interval[j], options.max_per_interval) << j;
    EXPECT_EQ(crowd.moved, 20 - own);
    // Only the few intervals at the doors on the route give their obstacle to a neighbour.
    EXPECT_LE(crowd.moved, 5);
    // By region (watchers sit where the legs cross the route): the start room B1 holds a
    // handful, the corridor its share (its ~16 m are about half of the ~30 m span).
    int start_room = 0, corridor = 0;
    for (const Watcher& w : crowd.scenario.watchers) {
      if (w.pos.x() < 7.5 && w.pos.y() < 8.35) ++start_room;
      if (w.pos.y() > 8.35 && w.pos.y() < 11.65) ++corridor;
    }
    EXPECT_LE(start_room, 4);
    EXPECT_GE(corridor, 8);
  }
}

TEST(OfficeMapTest, CrowdReportsObstaclesItCannotPlace) {
  // Legs longer than any room: nothing fits; MakeCrowd says so per obstacle.
  CrowdOptions options = ExperimentOptions(4, 0.5, 1);
  options.min_travel = 40.0;
  options.max_travel = 40.0;
  options.max_attempts = 20;
  const CrowdScenario none = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), options);
  EXPECT_EQ(none.requested, 4);
  EXPECT_EQ(none.placed, 0);
  EXPECT_TRUE(none.scenario.dynamic_obstacles.empty());
  EXPECT_TRUE(none.scenario.watchers.empty());
  EXPECT_EQ(none.failures.size(), 4u);
  try {
    MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), options);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "num_obstacles");
  }
  // Keep-out over the second half of the route and one obstacle per interval: the obstacles
  // of the blocked half find no interval with room; the placed ones are all in the first half.
  options = ExperimentOptions(10, 0.5, 1);
  options.max_per_interval = 1;
  const std::vector<Vec2> route = CrowdRoute(Office(), OfficeStart(), OfficeGoal(), options);
  options.keep_out.assign(route.begin() + static_cast<long>(route.size() / 2), route.end());
  options.keep_out_radius = 0.5;
  const CrowdScenario half = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), options);
  EXPECT_EQ(half.requested, 10);
  EXPECT_GT(half.placed, 0);
  EXPECT_LT(half.placed, 10);
  EXPECT_EQ(half.placed + static_cast<int>(half.failures.size()), 10);
  EXPECT_EQ(static_cast<int>(half.scenario.dynamic_obstacles.size()), half.placed);
  EXPECT_EQ(half.scenario.watchers.size(), half.scenario.dynamic_obstacles.size());
  for (int j : half.interval) EXPECT_LT(j, 6);
}

TEST(OfficeMapTest, CrowdScenarioRejectsBadInput) {
  CrowdOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  const auto expect_bad = [&](CrowdOptions o, const std::string& field) {
    std::string message;
    EXPECT_FALSE(o.IsValid(&message));
    EXPECT_NE(message.find(field), std::string::npos) << message;
    EXPECT_THROW(MakeCrowdScenario(Office(), OfficeStart(), OfficeGoal(), o), InputError);
  };
  CrowdOptions o = options;
  o.speed = 0.0;
  expect_bad(o, "speed");
  o = options;
  o.speed = std::nan("");
  expect_bad(o, "speed");
  o = options;
  o.radius = -0.3;
  expect_bad(o, "radius");
  o = options;
  o.num_obstacles = -1;
  expect_bad(o, "num_obstacles");
  o = options;
  o.max_travel = 1.0;
  expect_bad(o, "max_travel");
  o = options;
  o.clear_of_start = -1.0;
  expect_bad(o, "clear_of_start");
  o = options;
  o.trigger_range = -1.0;
  expect_bad(o, "trigger_range");
  o = options;
  o.max_per_interval = 0;
  expect_bad(o, "max_per_interval");
  o = options;
  o.route_clearance = std::nan("");
  expect_bad(o, "route_clearance");
  // Start in a wall, goal outside the map, goal unreachable.
  EXPECT_THROW(MakeCrowdScenario(Office(), Vec2(0.1, 0.1), OfficeGoal(), options), InputError);
  EXPECT_THROW(MakeCrowdScenario(Office(), OfficeStart(), Vec2(40.0, 5.0), options), InputError);
  OccupancyGrid walled = Office();
  walled.FillPolygon({Vec2(0.0, 8.0), Vec2(30.0, 8.0), Vec2(30.0, 8.6), Vec2(0.0, 8.6)});
  try {
    MakeCrowdScenario(walled, OfficeStart(), OfficeGoal(), options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "goal");
  }
  // Zero obstacles is a valid empty crowd.
  o = options;
  o.num_obstacles = 0;
  const CrowdScenario empty = MakeCrowd(Office(), OfficeStart(), OfficeGoal(), o);
  EXPECT_TRUE(empty.scenario.dynamic_obstacles.empty());
  EXPECT_EQ(empty.placed, 0);
  EXPECT_TRUE(empty.failures.empty());
}

TEST(GridPathTest, ShortestPathOnSmallGrids) {
  OccupancyGrid g(10, 10, 1.0, Vec2(0.0, 0.0));
  // Empty grid: octile distance.
  GridPathResult r = FindGridPath(g, Vec2(0.5, 0.5), Vec2(9.5, 4.5));
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.length, 4.0 * std::sqrt(2.0) + 5.0, 1e-9);  // dx = 9, dy = 4
  EXPECT_EQ(r.cells.front(), Vec2i(0, 0));
  EXPECT_EQ(r.cells.back(), Vec2i(9, 4));
  // A wall with a gap forces a detour; consecutive cells are neighbours and free.
  for (int iy = 0; iy < 9; ++iy) g.set(5, iy, Cell::kOccupied);
  r = FindGridPath(g, Vec2(0.5, 0.5), Vec2(9.5, 0.5));
  ASSERT_TRUE(r.ok());
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    EXPECT_FALSE(g.IsBlocked(r.cells[i].x(), r.cells[i].y()));
    if (i > 0) {
      EXPECT_LE((r.cells[i] - r.cells[i - 1]).cwiseAbs().maxCoeff(), 1);
    }
  }
  EXPECT_GT(r.length, 16.0);
  // No corner cutting through a diagonal gap.
  OccupancyGrid d(2, 2, 1.0, Vec2(0.0, 0.0));
  d.set(1, 0, Cell::kOccupied);
  d.set(0, 1, Cell::kOccupied);
  EXPECT_EQ(FindGridPath(d, Vec2(0.5, 0.5), Vec2(1.5, 1.5)).status, GridPathStatus::kNoPath);
  EXPECT_EQ(FindGridPath(g, Vec2(5.5, 0.5), Vec2(9.5, 0.5)).status, GridPathStatus::kInvalidStart);
  EXPECT_EQ(FindGridPath(g, Vec2(0.5, 0.5), Vec2(-1.0, 0.5)).status, GridPathStatus::kInvalidGoal);
  EXPECT_EQ(FindGridPath(g, Vec2(0.5, 0.5), Vec2(9.5, 0.5), Budget(1e9, 3)).status,
            GridPathStatus::kTimeout);
}

}  // namespace
}  // namespace stwp
