// The scene family (core/scene_family.hpp): properties of every kind over many seeds,
// measured on the generated grid (not taken from the generator's own numbers), determinism,
// and the written files read back by LoadRosMap + LoadScenario.
#include "stwp/sim/scene_family.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "files.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/sim/scenario.hpp"

namespace stwp {
namespace {

namespace fs = std::filesystem;

using stwp::testing::ReadFile;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("stwp_scene_family_test_" + name);
  fs::remove_all(dir);
  return dir;
}

// Free cells in a straight run through p along the axis direction dir (both ways), in metres;
// 0 when p's cell is blocked.
double FreeRun(const OccupancyGrid& g, const Vec2& p, const Vec2& dir) {
  const Vec2i c = g.WorldToCell(p);
  if (g.IsBlocked(c.x(), c.y())) return 0.0;
  const int dx = static_cast<int>(std::lround(dir.x())),
            dy = static_cast<int>(std::lround(dir.y()));
  int n = 1;
  for (int k = 1; !g.IsBlocked(c.x() + k * dx, c.y() + k * dy); ++k) ++n;
  for (int k = 1; !g.IsBlocked(c.x() - k * dx, c.y() - k * dy); ++k) ++n;
  return n * g.resolution();
}

// Every sample (a quarter cell apart) of the polyline has its cell free on `clear`, the map
// inflated by the disc radius: the disc lies in free space.
// Every point of the path, a quarter cell apart, keeps the obstacle's disc clear of the
// blocked squares (the exact point test; the generator's exact sweep implies it). Legs end
// where the disc touches a wall, so the test allows 1 nm of rounding in their end points.
bool DiscPathFree(const StaticMap& map, std::vector<Vec2> path, double radius, bool closed) {
  if (closed) path.push_back(path.front());
  const double step = 0.25 * map.raw.resolution();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    const int n = std::max(1, static_cast<int>((b - a).norm() / step));
    for (int k = 0; k <= n; ++k) {
      if (!map.DiscClear(a + (b - a) * (static_cast<double>(k) / n), radius - 1e-9)) return false;
    }
  }
  return true;
}

double RouteDistance(const std::vector<Vec2>& route, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& q : route) best = std::min(best, (q - p).norm());
  return best;
}

TEST(SceneFamilyTest, KindNamesRoundTrip) {
  ASSERT_EQ(AllSceneKinds().size(), static_cast<std::size_t>(kNumSceneKinds));
  for (SceneKind k : AllSceneKinds()) EXPECT_EQ(SceneKindFromString(ToString(k)), k);
  EXPECT_FALSE(SceneKindFromString("Office").has_value());
  EXPECT_FALSE(SceneKindFromString("").has_value());
}

TEST(SceneFamilyTest, OptionsAreValidatedWithTheFieldNamed) {
  SceneFamilyOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.resolution = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("SceneFamilyOptions::resolution"), std::string::npos) << error;
  EXPECT_THROW(GenerateScene(SceneKind::kOffice, 1, o), InputError);
  o = SceneFamilyOptions();
  o.min_door = 0.5;  // an obstacle disc (0.6 m) would not fit a door
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("min_door"), std::string::npos) << error;
  o = SceneFamilyOptions();
  o.max_obstacles = 3;  // < min_obstacles
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_obstacles"), std::string::npos) << error;
}

// The family's rules (docs/scenes.md), for every kind and many seeds.
TEST(SceneFamilyTest, EveryKindKeepsTheRulesOverManySeeds) {
  const SceneFamilyOptions o;
  const double tol = o.resolution + 1e-6;
  std::array<int, kNumObstacleRoles> role_total{};
  int scenes = 0;
  for (SceneKind kind : AllSceneKinds()) {
    for (int i = 0; i < 8; ++i) {
      const std::uint64_t seed = SceneSeed(7, i);
      const GeneratedScene s = GenerateScene(kind, seed, o);
      SCOPED_TRACE(std::string(ToString(kind)) + " seed " + std::to_string(seed));
      ASSERT_TRUE(s.ok()) << s.message;
      ++scenes;
      const OccupancyGrid& g = s.grid;
      const double w = g.width() * g.resolution(), h = g.height() * g.resolution();
      EXPECT_GE(w, o.min_width - tol);
      EXPECT_LE(w, o.max_width + tol);
      EXPECT_GE(h, o.min_height - tol);
      EXPECT_LE(h, o.max_height + tol);
      EXPECT_DOUBLE_EQ(g.resolution(), o.resolution);

      // Start and goal free, route of the stated length on the inflated map.
      const Scenario& sc = s.scenario;
      EXPECT_NO_THROW(ValidateScenario(sc, g));
      const OccupancyGrid inflated = g.Inflated(o.robot_radius);
      EXPECT_FALSE(inflated.IsBlockedWorld(sc.start));
      EXPECT_FALSE(inflated.IsBlockedWorld(sc.goal));
      const GridPathResult route = FindGridPath(inflated, sc.start, sc.goal);
      ASSERT_TRUE(route.ok()) << route.message;
      EXPECT_GE(route.length, o.min_route);
      EXPECT_LE(route.length, o.max_route);
      EXPECT_NEAR(route.length, s.route_length, 1e-9);

      // Doors: the free run through the gap's middle along the wall.
      for (const OfficeDoor& d : s.doors) {
        const double run = FreeRun(g, d.center, Vec2(-d.across.y(), d.across.x()));
        EXPECT_GE(run, o.min_door - tol) << d.name;
        EXPECT_LE(run, o.max_door + tol) << d.name;
        EXPECT_NEAR(run, d.width, tol) << d.name;
      }
      // Corridors: the free run across the axis; the narrowest tenth of the samples (where
      // walls are on both sides, not at a door) is the width, nothing is narrower.
      for (const SceneCorridor& c : s.corridors) {
        const Vec2 axis = (c.b - c.a).norm() > 0 ? Vec2((c.b - c.a).normalized()) : Vec2::UnitX();
        const Vec2 across(-axis.y(), axis.x());
        std::vector<double> runs;
        const int n = std::max(1, static_cast<int>((c.b - c.a).norm() / 0.25));
        for (int k = 0; k < n; ++k) {  // midpoints of n pieces: never on a wall's edge
          runs.push_back(FreeRun(g, c.a + (c.b - c.a) * ((k + 0.5) / n), across));
        }
        std::sort(runs.begin(), runs.end());
        const double narrow = runs[runs.size() / 10];
        EXPECT_GE(runs.front(), o.min_corridor - tol) << c.name;
        EXPECT_GE(narrow, o.min_corridor - tol) << c.name;
        EXPECT_LE(narrow, o.max_corridor + tol) << c.name;
        EXPECT_NEAR(narrow, c.width, tol) << c.name;
      }
      if (kind == SceneKind::kOffice || kind == SceneKind::kCampus) {
        EXPECT_FALSE(s.doors.empty());
      }
      if (kind == SceneKind::kOffice || kind == SceneKind::kWarehouse || kind == SceneKind::kMaze) {
        EXPECT_FALSE(s.corridors.empty());
      }

      // Obstacles: counts, speeds, radii; paths in free space; nothing dropped silently.
      const int count = static_cast<int>(sc.dynamic_obstacles.size());
      EXPECT_GE(count, o.min_obstacles);
      EXPECT_LE(count, o.max_obstacles);
      ASSERT_EQ(s.roles.size(), sc.dynamic_obstacles.size());
      EXPECT_EQ(s.summary.placed_total(), count);
      EXPECT_EQ(s.summary.planned_total(), s.summary.requested);
      int cross_failures = 0;
      for (const std::string& f : s.summary.failures) cross_failures += f.rfind("cross", 0) == 0;
      EXPECT_EQ(count + cross_failures, s.summary.requested) << s.summary.Brief();
      const auto exact = StaticMap::Build(g, o.obstacle_radius);
      for (std::size_t k = 0; k < sc.dynamic_obstacles.size(); ++k) {
        const DynamicObstacle& d = sc.dynamic_obstacles[k];
        EXPECT_GE(d.speed, o.min_speed) << d.name;
        EXPECT_LE(d.speed, o.max_speed) << d.name;
        EXPECT_DOUBLE_EQ(d.radius, o.obstacle_radius) << d.name;
        EXPECT_EQ(d.name.rfind(ToString(s.roles[k]), 0), 0u) << d.name;
        EXPECT_TRUE(DiscPathFree(*exact, d.path, d.radius, d.mode == MotionMode::kLoop)) << d.name;
        EXPECT_EQ(d.mode == MotionMode::kLoop, s.roles[k] == ObstacleRole::kLoop) << d.name;
        if (s.roles[k] == ObstacleRole::kDoor || s.roles[k] == ObstacleRole::kParked) {
          EXPECT_EQ(d.triggers.size(), 1u) << d.name;
        }
        ++role_total[static_cast<int>(s.roles[k])];
      }

      // Never-triggered obstacles as static discs: the scene keeps a route, within range, and
      // a robot on that route never comes within range of their watchers.
      OccupancyGrid blocked = g;
      for (const StaticCircle& c : NeverTriggeredDiscs(s)) blocked.FillCircle(c.center, c.radius);
      const GridPathResult detour =
          FindGridPath(blocked.Inflated(o.robot_radius), sc.start, sc.goal);
      ASSERT_TRUE(detour.ok()) << detour.message;
      EXPECT_LE(detour.length, o.max_route);
      EXPECT_LE(detour.length, s.blocked_route_length + 0.2);  // a coarse route when detoured
      for (std::size_t k = 0; k < sc.dynamic_obstacles.size(); ++k) {
        if (s.roles[k] != ObstacleRole::kParked) continue;
        for (const Watcher& watcher : sc.watchers) {
          if (watcher.name != sc.dynamic_obstacles[k].triggers.front()) continue;
          EXPECT_GT(RouteDistance(detour.points, watcher.pos), watcher.range) << watcher.name;
          EXPECT_GT(RouteDistance(route.points, watcher.pos), watcher.range) << watcher.name;
        }
      }
    }
  }
  // Every role occurs in the family.
  for (int r = 0; r < kNumObstacleRoles; ++r) {
    EXPECT_GT(role_total[r], 0) << ToString(static_cast<ObstacleRole>(r)) << " over " << scenes
                                << " scenes";
  }
}

TEST(SceneFamilyTest, AnotherResolutionKeepsTheRoute) {
  SceneFamilyOptions o;
  o.resolution = 0.1;
  for (SceneKind kind : AllSceneKinds()) {
    const GeneratedScene s = GenerateScene(kind, 11, o);
    SCOPED_TRACE(ToString(kind));
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_DOUBLE_EQ(s.grid.resolution(), 0.1);
    const GridPathResult route =
        FindGridPath(s.grid.Inflated(o.robot_radius), s.scenario.start, s.scenario.goal);
    ASSERT_TRUE(route.ok());
    EXPECT_GE(route.length, o.min_route);
    EXPECT_LE(route.length, o.max_route);
    for (const OfficeDoor& d : s.doors) {
      EXPECT_NEAR(FreeRun(s.grid, d.center, Vec2(-d.across.y(), d.across.x())), d.width,
                  o.resolution + 1e-6);
    }
  }
}

TEST(SceneFamilyTest, SameSeedGivesIdenticalFilesOtherSeedsDiffer) {
  const fs::path a = TempDir("same_a"), b = TempDir("same_b"), c = TempDir("same_c");
  for (SceneKind kind : AllSceneKinds()) {
    SCOPED_TRACE(ToString(kind));
    const GeneratedScene s1 = GenerateScene(kind, 42), s2 = GenerateScene(kind, 42);
    const GeneratedScene s3 = GenerateScene(kind, 43);
    ASSERT_TRUE(s1.ok() && s2.ok() && s3.ok());
    WriteScene(s1, (a / ToString(kind)).string());
    WriteScene(s2, (b / ToString(kind)).string());
    WriteScene(s3, (c / ToString(kind)).string());
    for (const char* f : {"map.yaml", "map.pgm", "scenario.json", "scene.svg"}) {
      const std::string x = ReadFile(a / ToString(kind) / f), y = ReadFile(b / ToString(kind) / f);
      EXPECT_FALSE(x.empty()) << f;
      EXPECT_EQ(x, y) << f;
    }
    EXPECT_NE(ReadFile(a / ToString(kind) / "scenario.json"),
              ReadFile(c / ToString(kind) / "scenario.json"));
    EXPECT_NE(ReadFile(a / ToString(kind) / "map.pgm"), ReadFile(c / ToString(kind) / "map.pgm"));
  }
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}

TEST(SceneFamilyTest, WrittenFilesLoadBackToTheSameScene) {
  const fs::path dir = TempDir("roundtrip");
  for (SceneKind kind : AllSceneKinds()) {
    SCOPED_TRACE(ToString(kind));
    GeneratedScene s = GenerateScene(kind, SceneSeed(3, static_cast<int>(kind)));
    ASSERT_TRUE(s.ok());
    s.scenario.name = SceneName(kind, 0);
    const fs::path d = dir / s.scenario.name;
    WriteScene(s, d.string());
    const OccupancyGrid map = LoadRosMap((d / "map.yaml").string());
    EXPECT_EQ(map.width(), s.grid.width());
    EXPECT_EQ(map.height(), s.grid.height());
    EXPECT_DOUBLE_EQ(map.resolution(), s.grid.resolution());
    EXPECT_TRUE(map.origin().isApprox(s.grid.origin()));
    EXPECT_TRUE(map.cells() == s.grid.cells());

    const Scenario back = LoadScenario((d / "scenario.json").string());
    EXPECT_TRUE(back.static_circles.empty() && back.static_polygons.empty());
    // The arena format carries no map, seed or robot parameters; everything else must come
    // back exactly (stwp's own serialisation prints every double exactly).
    Scenario same = back;
    same.map = s.scenario.map;
    same.seed = s.scenario.seed;
    same.robot = s.scenario.robot;
    EXPECT_EQ(SerializeScenario(same), SerializeScenario(s.scenario));
    EXPECT_FALSE(back.dynamic_obstacles.empty());
    EXPECT_FALSE(back.watchers.empty());
    EXPECT_NO_THROW(ValidateScenario(back, map));
    // Only arena-rosnav keys (LoadScenario rejects others): no stwp "format" tag.
    EXPECT_EQ(ReadFile(d / "scenario.json").find("\"format\""), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(SceneFamilyTest, BlockingOptionMakesScenesWithoutAWayRound) {
  // Deliberately bad scenes: with allow_blocking a never-triggered obstacle may close the only
  // door on the route. Without it (the default, tested above) every scene keeps a route.
  SceneFamilyOptions bad;
  bad.allow_blocking = true;
  int closed = 0;
  for (int i = 0; i < 10; ++i) {
    const GeneratedScene s = GenerateScene(SceneKind::kOffice, SceneSeed(5, i), bad);
    ASSERT_TRUE(s.ok());
    OccupancyGrid blocked = s.grid;
    for (const StaticCircle& c : NeverTriggeredDiscs(s)) blocked.FillCircle(c.center, c.radius);
    closed += !FindGridPath(blocked.Inflated(bad.robot_radius), s.scenario.start, s.scenario.goal)
                   .ok();
  }
  EXPECT_GT(closed, 0);
}

TEST(SceneFamilyTest, IndexListsTheScenes) {
  std::vector<SceneIndexEntry> entries;
  std::vector<GeneratedScene> scenes;
  for (int i = 0; i < 3; ++i) {
    const SceneKind kind = AllSceneKinds()[static_cast<std::size_t>(i)];
    GeneratedScene s = GenerateScene(kind, SceneSeed(9, i));
    ASSERT_TRUE(s.ok());
    entries.push_back(MakeIndexEntry(s, SceneName(kind, i)));
    scenes.push_back(std::move(s));
  }
  const nlohmann::json j = nlohmann::json::parse(SceneIndexJson(entries, 9));
  EXPECT_EQ(j.at("format"), "stwp-scenes-1");
  EXPECT_EQ(j.at("family_seed").get<std::uint64_t>(), 9u);
  ASSERT_EQ(j.at("scenes").size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const nlohmann::json& e = j.at("scenes")[i];
    const GeneratedScene& s = scenes[i];
    EXPECT_EQ(e.at("name"), SceneName(s.kind, static_cast<int>(i)));
    EXPECT_EQ(e.at("kind"), ToString(s.kind));
    EXPECT_EQ(e.at("seed").get<std::uint64_t>(), s.seed);
    EXPECT_EQ(e.at("map"), e.at("name").get<std::string>() + "/map.yaml");
    EXPECT_EQ(e.at("scenario"), e.at("name").get<std::string>() + "/scenario.json");
    EXPECT_EQ(e.at("obstacles").get<int>(), static_cast<int>(s.scenario.dynamic_obstacles.size()));
    EXPECT_EQ(e.at("route_length").get<double>(), s.route_length);
    double lo = 1e9, hi = 0.0;
    for (const DynamicObstacle& d : s.scenario.dynamic_obstacles) {
      lo = std::min(lo, d.speed);
      hi = std::max(hi, d.speed);
    }
    EXPECT_EQ(e.at("min_speed").get<double>(), lo);
    EXPECT_EQ(e.at("max_speed").get<double>(), hi);
    EXPECT_DOUBLE_EQ(e.at("width").get<double>(), s.grid.width() * s.grid.resolution());
  }
}

}  // namespace
}  // namespace stwp
