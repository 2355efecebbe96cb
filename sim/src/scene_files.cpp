// Files of a scene family: arena-rosnav scenario JSON, SVG pictures, the family index.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stwp/core/map_io.hpp"
#include "stwp/sim/scene_family.hpp"
#include "stwp/sim/svg.hpp"

namespace stwp {

namespace {

using Json = nlohmann::ordered_json;  // keys in the order written: obstacle i stays obstacle i

Json Point(const Vec2& p) { return Json::array({p.x(), p.y()}); }

void WriteText(const std::string& text, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path, "<file>", "", "cannot open for writing");
  out << text;
  if (!out) throw InputError(path, "<file>", "", "write failed");
}

}  // namespace

const char* SceneRoleColor(ObstacleRole role) {
  switch (role) {
    case ObstacleRole::kCross:
      return "#e07000";
    case ObstacleRole::kAlong:
      return "#d01c1c";
    case ObstacleRole::kLoop:
      return "#9c27b0";
    case ObstacleRole::kDoor:
      return "#00897b";
    case ObstacleRole::kParked:
      return "#000000";
  }
  return "#808080";
}

std::string ArenaScenarioJson(const Scenario& s) {
  ValidateScenarioStructure(s);
  Json dyn = Json::object();
  for (const DynamicObstacle& d : s.dynamic_obstacles) {
    Json waypoints = Json::array();
    for (std::size_t k = 1; k < d.path.size(); ++k) waypoints.push_back(Point(d.path[k]));
    Json o;
    o["obstacle_radius"] = d.radius;
    o["linear_velocity"] = d.speed;
    o["start_pos"] = Point(d.path.front());
    o["waypoints"] = std::move(waypoints);
    o["is_waypoint_relative"] = false;
    o["mode"] = ToString(d.mode);
    o["triggers"] = d.triggers;
    dyn[d.name] = std::move(o);
  }
  Json watchers = Json::object();
  for (const Watcher& w : s.watchers) {
    Json o;
    o["pos"] = Point(w.pos);
    o["range"] = w.range;
    watchers[w.name] = std::move(o);
  }
  Json robot;
  robot["start_pos"] = Json::array({s.start.x(), s.start.y(), s.start_yaw});
  robot["goal_pos"] = Json::array({s.goal.x(), s.goal.y(), 0.0});
  Json scene;
  scene["scene_name"] = s.name;
  scene["repeats"] = s.repeats;
  scene["robot"] = std::move(robot);
  scene["dynamic_obstacles"] = std::move(dyn);
  scene["static_obstacles"] = Json::object();
  scene["watchers"] = std::move(watchers);
  Json top;
  top["scenarios"] = Json::array({std::move(scene)});
  return top.dump(2) + "\n";
}

std::string SceneSvg(const GeneratedScene& scene, const std::string& title, double width_px,
                     bool legend) {
  const OccupancyGrid& g = scene.grid;
  SvgWriter svg(g.min_corner(), g.max_corner(), width_px, 10.0);
  // Coarse map cells: about 500 across, never finer than the grid.
  const double cell = std::max(g.resolution(), (g.max_corner() - g.min_corner()).x() / 500.0);
  svg.Map(g, cell);
  SvgStyle door_style;
  door_style.stroke = "#2e7d32";
  door_style.stroke_width = 3.0;
  for (const OfficeDoor& d : scene.doors) {
    const Vec2 along(-d.across.y(), d.across.x());
    svg.Line(d.center - 0.5 * d.width * along, d.center + 0.5 * d.width * along, door_style);
  }
  SvgStyle route_style;
  route_style.stroke = "#1e64c8";
  route_style.stroke_width = 2.0;
  route_style.opacity = 0.8;
  svg.Polyline(scene.route, route_style);
  if (scene.blocked_route != scene.route && !scene.blocked_route.empty()) {
    SvgStyle detour = route_style;
    detour.stroke = "#5c6bc0";
    detour.dash = "6 4";
    svg.Polyline(scene.blocked_route, detour);
  }
  const Scenario& sc = scene.scenario;
  for (std::size_t i = 0; i < sc.dynamic_obstacles.size(); ++i) {
    const DynamicObstacle& d = sc.dynamic_obstacles[i];
    const ObstacleRole role = i < scene.roles.size() ? scene.roles[i] : ObstacleRole::kCross;
    SvgStyle path;
    path.stroke = SceneRoleColor(role);
    path.stroke_width = 1.5;
    std::vector<Vec2> pts = d.path;
    if (d.mode == MotionMode::kLoop) pts.push_back(d.path.front());
    svg.Polyline(pts, path);
    SvgStyle disc;
    disc.stroke = "none";
    disc.fill = SceneRoleColor(role);
    disc.opacity = 0.8;
    svg.Circle(d.path.front(), d.radius, disc);
    SvgStyle watch;
    watch.stroke = SceneRoleColor(role);
    watch.dash = "3 3";
    watch.opacity = 0.6;
    for (const std::string& t : d.triggers) {
      for (const Watcher& w : sc.watchers) {
        if (w.name == t) svg.Circle(w.pos, w.range, watch);
      }
    }
  }
  svg.Dot(sc.start, 5.0, "#1b9e3a");
  svg.Dot(sc.goal, 5.0, "#c62828");
  std::vector<SvgLegendEntry> entries;
  entries.push_back({"route", route_style, true});
  for (int r = 0; r < kNumObstacleRoles; ++r) {
    SvgStyle s;
    s.stroke = SceneRoleColor(static_cast<ObstacleRole>(r));
    s.stroke_width = 2.0;
    entries.push_back({ToString(static_cast<ObstacleRole>(r)), s, true});
  }
  entries.push_back({"door", door_style, true});
  if (legend) svg.Legend(entries, 11.0);
  if (!title.empty()) {
    svg.TextPx(Vec2(0.5 * svg.width_px(), svg.height_px() - 14.0), title, 13.0, "#000000",
               "middle");
  }
  return svg.str();
}

void WriteScene(const GeneratedScene& scene, const std::string& dir, bool svg) {
  if (!scene.ok()) {
    throw InputError(dir, "scene", ToString(scene.status),
                     "cannot write a failed scene: " + scene.message);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, "<file>", "", "cannot create directory: " + ec.message());
  const std::filesystem::path d(dir);
  SaveRosMap(scene.grid, (d / "map.yaml").string());
  WriteText(ArenaScenarioJson(scene.scenario), (d / "scenario.json").string());
  if (svg) {
    char size[64];
    std::snprintf(size, sizeof(size), "%.0f x %.0f m", scene.grid.width() * scene.grid.resolution(),
                  scene.grid.height() * scene.grid.resolution());
    char route[64];
    std::snprintf(route, sizeof(route), "route %.1f m", scene.route_length);
    const std::string title =
        scene.scenario.name + " (" + ToString(scene.kind) + ", " + size + ", " + route + ", " +
        std::to_string(scene.scenario.dynamic_obstacles.size()) + " obstacles)";
    WriteText(SceneSvg(scene, title), (d / "scene.svg").string());
  }
}

SceneIndexEntry MakeIndexEntry(const GeneratedScene& scene, const std::string& name) {
  SceneIndexEntry e;
  e.name = name;
  e.kind = scene.kind;
  e.seed = scene.seed;
  e.resolution = scene.grid.resolution();
  e.width = scene.grid.width() * e.resolution;
  e.height = scene.grid.height() * e.resolution;
  e.route_length = scene.route_length;
  e.blocked_route_length = scene.blocked_route_length;
  e.obstacles = static_cast<int>(scene.scenario.dynamic_obstacles.size());
  for (const DynamicObstacle& d : scene.scenario.dynamic_obstacles) {
    e.min_speed = e.min_speed == 0.0 ? d.speed : std::min(e.min_speed, d.speed);
    e.max_speed = std::max(e.max_speed, d.speed);
  }
  e.roles = scene.summary.placed;
  e.failures = scene.summary.failures;
  return e;
}

std::string SceneIndexJson(const std::vector<SceneIndexEntry>& entries, std::uint64_t family_seed) {
  Json scenes = Json::array();
  for (const SceneIndexEntry& e : entries) {
    Json roles;
    for (int r = 0; r < kNumObstacleRoles; ++r) {
      roles[ToString(static_cast<ObstacleRole>(r))] = e.roles[r];
    }
    Json j;
    j["name"] = e.name;
    j["kind"] = ToString(e.kind);
    j["seed"] = e.seed;
    j["map"] = e.name + "/map.yaml";
    j["scenario"] = e.name + "/scenario.json";
    j["width"] = e.width;
    j["height"] = e.height;
    j["resolution"] = e.resolution;
    j["route_length"] = e.route_length;
    j["blocked_route_length"] = e.blocked_route_length;
    j["obstacles"] = e.obstacles;
    j["min_speed"] = e.min_speed;
    j["max_speed"] = e.max_speed;
    j["roles"] = std::move(roles);
    j["not_placed"] = e.failures;
    scenes.push_back(std::move(j));
  }
  Json top;
  top["format"] = "stwp-scenes-1";
  top["family_seed"] = family_seed;
  top["scenes"] = std::move(scenes);
  return top.dump(2) + "\n";
}

}  // namespace stwp
