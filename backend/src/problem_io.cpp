#include "stwp/backend/problem_io.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "stwp/core/map_io.hpp"

namespace stwp::backend {

namespace fs = std::filesystem;
using nlohmann::json;

std::shared_ptr<const StaticMap> StaticMapCache::Get(const std::string& yaml_path,
                                                     double robot_radius) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(yaml_path, ec);
  const std::string key = ec ? yaml_path : canonical.string();
  auto it = maps_.find({key, robot_radius});
  if (it != maps_.end()) return it->second;
  auto map = StaticMap::Build(LoadRosMap(yaml_path), robot_radius);
  maps_[{key, robot_radius}] = map;
  return map;
}

namespace {

constexpr int kMaxJsonDepth = 64;  // a problem file needs 3 levels

std::string Shorten(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

double Number(const json& j, const std::string& src, const std::string& field) {
  if (!j.is_number()) throw InputError(src, field, Shorten(j), "mistyped: expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw InputError(src, field, Shorten(j), "must be finite");
  return x;
}

double PositiveNumber(const json& j, const std::string& src, const std::string& field) {
  const double x = Number(j, src, field);
  if (!(x > 0.0)) throw InputError(src, field, Shorten(j), "must be > 0");
  return x;
}

Vec2 Point(const json& j, const std::string& src, const std::string& field) {
  if (!j.is_array() || j.size() != 2) {
    throw InputError(src, field, Shorten(j), "mistyped: expected [x, y]");
  }
  return Vec2(Number(j[0], src, field + "[0]"), Number(j[1], src, field + "[1]"));
}

}  // namespace

LoadedProblem ParseRefineProblem(const std::string& json_text, const std::string& source,
                                 const std::string& base_dir, StaticMapCache* cache) {
  // Nesting is bounded while parsing: messages print values with the recursive json::dump,
  // which a few hundred thousand nested brackets would take past the end of the stack.
  const json::parser_callback_t depth_guard = [&](int depth, json::parse_event_t, json&) {
    if (depth > kMaxJsonDepth) {
      throw InputError(source, "<json>", std::to_string(depth),
                       "nested too deeply (max " + std::to_string(kMaxJsonDepth) + ")");
    }
    return true;
  };
  json root;
  try {
    root = json::parse(json_text, depth_guard);
  } catch (const json::exception& e) {  // parse errors and number overflows alike
    throw InputError(source, "<json>", "", std::string("malformed JSON: ") + e.what());
  }
  if (!root.is_object()) throw InputError(source, "<root>", Shorten(root), "expected an object");
  auto require = [&](const char* field) -> const json& {
    if (!root.contains(field)) throw InputError(source, field, "", "missing required field");
    return root[field];
  };

  LoadedProblem out;
  RefineProblem& p = out.problem;
  const json& map_field = require("map");
  if (!map_field.is_string() || map_field.get<std::string>().empty()) {
    throw InputError(source, "map", Shorten(map_field), "mistyped: expected a non-empty path");
  }
  const double ts = PositiveNumber(require("ts"), source, "ts");
  const json& cps = require("control_points");
  if (!cps.is_array()) {
    throw InputError(source, "control_points", Shorten(cps), "mistyped: expected an array");
  }
  if (cps.size() < 4) {
    throw InputError(source, "control_points", std::to_string(cps.size()) + " points",
                     "a cubic B-spline needs >= 4 control points");
  }
  Eigen::Matrix2Xd q(2, cps.size());
  for (size_t j = 0; j < cps.size(); ++j) {
    q.col(j) = Point(cps[j], source, "control_points[" + std::to_string(j) + "]");
  }
  double robot_radius = 0.3;
  if (root.contains("robot_radius")) {
    robot_radius = Number(root["robot_radius"], source, "robot_radius");
    if (robot_radius < 0.0) {
      throw InputError(source, "robot_radius", Shorten(root["robot_radius"]), "must be >= 0");
    }
  }
  if (root.contains("obstacles")) {
    const json& obs = root["obstacles"];
    if (!obs.is_array()) {
      throw InputError(source, "obstacles", Shorten(obs), "mistyped: expected an array");
    }
    for (size_t i = 0; i < obs.size(); ++i) {
      const std::string f = "obstacles[" + std::to_string(i) + "]";
      const json& o = obs[i];
      if (!o.is_object()) throw InputError(source, f, Shorten(o), "expected an object");
      if (!o.contains("p")) throw InputError(source, f + ".p", "", "missing required field");
      Obstacle po;
      po.position = Point(o["p"], source, f + ".p");
      if (o.contains("v")) po.velocity = Point(o["v"], source, f + ".v");
      if (o.contains("r")) po.radius = PositiveNumber(o["r"], source, f + ".r");
      p.obstacles.push_back(po);
    }
  }
  if (root.contains("limits")) {
    const json& lim = root["limits"];
    if (!lim.is_object()) {
      throw InputError(source, "limits", Shorten(lim), "mistyped: expected an object");
    }
    if (lim.contains("v_max"))
      p.limits.v_max = PositiveNumber(lim["v_max"], source, "limits.v_max");
    if (lim.contains("a_max"))
      p.limits.a_max = PositiveNumber(lim["a_max"], source, "limits.a_max");
  }
  if (root.contains("clearance")) {
    p.clearance = PositiveNumber(root["clearance"], source, "clearance");
  }

  fs::path map_path = map_field.get<std::string>();
  if (map_path.is_relative()) map_path = fs::path(base_dir) / map_path;
  out.map_path = map_path.lexically_normal().string();
  if (!fs::exists(map_path)) {
    throw InputError(source, "map", map_field.get<std::string>(),
                     "file not found (resolved to " + out.map_path + ")");
  }
  try {
    StaticMapCache local;
    p.map = (cache != nullptr ? cache : &local)->Get(out.map_path, robot_radius);
  } catch (const InputError& e) {
    throw InputError(source, "map", map_field.get<std::string>(),
                     std::string("cannot load the map: ") + e.what());
  }
  p.initial = UniformBspline(q, 3, ts);
  return out;
}

LoadedProblem LoadRefineProblem(const std::string& path, StaticMapCache* cache) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "<file>", "", "cannot open the problem file");
  std::stringstream ss;
  ss << in.rdbuf();
  const fs::path base = fs::path(path).parent_path();
  return ParseRefineProblem(ss.str(), path, base.empty() ? "." : base.string(), cache);
}

void SaveRefineProblem(const RefineProblem& problem, const std::string& map_field,
                       const std::string& path, const std::map<std::string, std::string>& extra) {
  json root;
  for (const auto& [k, v] : extra) root[k] = v;
  root["map"] = map_field;
  root["ts"] = problem.initial.ts();
  json cps = json::array();
  const Eigen::Matrix2Xd& q = problem.initial.control_points();
  for (int j = 0; j < q.cols(); ++j) cps.push_back({q(0, j), q(1, j)});
  root["control_points"] = cps;
  json obs = json::array();
  for (const Obstacle& o : problem.obstacles) {
    obs.push_back({{"p", {o.position.x(), o.position.y()}},
                   {"v", {o.velocity.x(), o.velocity.y()}},
                   {"r", o.radius}});
  }
  root["obstacles"] = obs;
  root["limits"] = {{"v_max", problem.limits.v_max}, {"a_max", problem.limits.a_max}};
  root["clearance"] = problem.clearance;
  if (problem.map != nullptr) root["robot_radius"] = problem.map->robot_radius;
  std::ofstream out(path);
  if (!out) throw InputError(path, "<file>", "", "cannot write the problem file");
  out << std::setprecision(17) << root.dump(1) << "\n";
}

}  // namespace stwp::backend
