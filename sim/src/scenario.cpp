#include "stwp/sim/scenario.hpp"

#include "stwp/core/validation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace stwp {

namespace {

// ordered_json keeps the file's key order, so obstacle i is the i-th entry of the file.
using Json = nlohmann::ordered_json;

constexpr const char* kFormatTag = "stwp-scenario-1";
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string At(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}
std::string RootName(const std::string& path) { return path.empty() ? "<root>" : path; }

std::string Show(const Json& j) {
  std::string s = j.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

std::string ShowVec(const Vec2& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + "]";
}

std::string SourceName(const std::string& source) { return source.empty() ? "<scenario>" : source; }

// ---------------------------------------------------------------------------------------------
// JSON text -> tree, rejecting duplicate keys (nlohmann silently keeps one of them).
// ---------------------------------------------------------------------------------------------

Json ParseJsonText(const std::string& text, const std::string& file) {
  struct Frame {
    bool array = false;
    std::size_t index = 0;  // arrays: index of the element being parsed
    std::string key;        // objects: key of the member being parsed
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  auto path_of = [&stack]() {
    std::string p;
    for (const Frame& f : stack) p = f.array ? At(p, f.index) : Join(p, f.key);
    return p;
  };
  auto element_done = [&stack]() {
    if (!stack.empty() && stack.back().array) ++stack.back().index;
  };
  Json::parser_callback_t cb = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth > 64) {
      throw InputError(file, path_of(), std::to_string(depth), "nested too deeply (max 64)");
    }
    switch (event) {
      case Json::parse_event_t::object_start:
        stack.push_back(Frame{});
        break;
      case Json::parse_event_t::array_start:
        stack.push_back(Frame{});
        stack.back().array = true;
        break;
      case Json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        Frame& top = stack.back();
        top.key = key;
        if (!top.keys.insert(key).second) {
          throw InputError(file, path_of(), "", "duplicate key (JSON object keys must be unique)");
        }
        break;
      }
      case Json::parse_event_t::value:
        element_done();
        break;
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        element_done();
        break;
    }
    return true;
  };
  try {
    return Json::parse(text, cb);
  } catch (const Json::exception& e) {
    throw InputError(file, "<json>", "", std::string("malformed JSON: ") + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Typed field access with JSON-path error messages.
// ---------------------------------------------------------------------------------------------

// Warnings of one file, each (key) once; in strict mode the first one throws instead.
class Warnings {
 public:
  Warnings(std::string file, bool strict) : file_(std::move(file)), strict_(strict) {}

  void Add(const std::string& key, const std::string& field, const std::string& value,
           const std::string& message) {
    if (strict_) throw InputError(file_, field, value, message + " [strict mode]");
    if (!seen_.insert(key).second) return;
    list_.push_back(ScenarioWarning{file_, field, value, key, message});
  }
  std::vector<ScenarioWarning>& list() { return list_; }

 private:
  std::string file_;
  bool strict_;
  std::set<std::string> seen_;
  std::vector<ScenarioWarning> list_;
};

std::string ListKeys(std::initializer_list<const char*> keys) {
  std::string list;
  for (const char* a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
  return list;
}

class Reader {
 public:
  /// `warnings` null: unknown keys are errors (the stwp format); else they are warnings.
  explicit Reader(std::string file, Warnings* warnings = nullptr)
      : file_(std::move(file)), warnings_(warnings) {}

  /// A warning (an error in strict mode), reported once per `key` and file.
  void Warn(const std::string& key, const std::string& field, const std::string& value,
            const std::string& message) const {
    if (warnings_ == nullptr) Fail(field, value, message);
    warnings_->Add(key, field, value, message);
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& value,
                         const std::string& reason) const {
    throw InputError(file_, field, value, reason);
  }

  void ExpectObject(const Json& j, const std::string& path) const {
    if (!j.is_object()) {
      Fail(RootName(path), Show(j), std::string("must be a JSON object, not ") + j.type_name());
    }
  }
  void ExpectArray(const Json& j, const std::string& path) const {
    if (!j.is_array()) {
      Fail(RootName(path), Show(j), std::string("must be a JSON array, not ") + j.type_name());
    }
  }
  /// Unknown keys of `obj`: errors without a warning sink, else one warning per key of this
  /// `kind` (the path with names left out, e.g. "scenarios[].dynamic_obstacles.*").
  void CheckKeys(const Json& obj, const std::string& path, const std::string& kind,
                 std::initializer_list<const char*> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const bool known =
          std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return it.key() == a; });
      if (known) continue;
      const std::string field = Join(path, it.key());
      if (warnings_ == nullptr) {
        Fail(field, Show(it.value()), "unknown field (expected one of: " + ListKeys(allowed) + ")");
      }
      warnings_->Add(Join(kind, it.key()), field, Show(it.value()),
                     "unknown field, ignored (known here: " + ListKeys(allowed) + ")");
    }
  }
  const Json& Required(const Json& obj, const std::string& path, const char* key) const {
    const auto it = obj.find(key);
    if (it == obj.end()) Fail(Join(path, key), "", "missing required field");
    return *it;
  }
  static const Json* Optional(const Json& obj, const char* key) {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  double Number(const Json& j, const std::string& path) const {
    if (!j.is_number()) {
      Fail(path, Show(j),
           std::string("must be a number, not ") + j.type_name() +
               (j.is_string() ? " (JSON has no NaN or infinity; strings are not numbers)" : ""));
    }
    const double x = j.get<double>();
    if (!std::isfinite(x)) Fail(path, FormatNumber(x), "must be finite");
    return x;
  }
  double Positive(const Json& j, const std::string& path) const {
    const double x = Number(j, path);
    if (x <= 0.0) Fail(path, Show(j), "must be > 0");
    return x;
  }
  /// Any integer literal that fits an int.
  int Int(const Json& j, const std::string& path) const {
    if (!j.is_number_integer()) {
      Fail(path, Show(j), std::string("must be an integer, not ") + j.type_name());
    }
    if (j.is_number_unsigned()) {
      if (j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        Fail(path, Show(j), "too large");
      }
      return static_cast<int>(j.get<std::uint64_t>());
    }
    const auto v = j.get<std::int64_t>();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      Fail(path, Show(j), "out of range");
    }
    return static_cast<int>(v);
  }
  int PositiveInt(const Json& j, const std::string& path) const {
    const int v = Int(j, path);
    if (v < 1) Fail(path, Show(j), "must be >= 1");
    return v;
  }
  std::uint64_t Seed(const Json& j, const std::string& path) const {
    if (j.is_number_unsigned()) return j.get<std::uint64_t>();
    if (j.is_number_integer()) Fail(path, Show(j), "must be >= 0");
    Fail(path, Show(j), std::string("must be a non-negative integer, not ") + j.type_name());
  }
  bool Bool(const Json& j, const std::string& path) const {
    if (!j.is_boolean())
      Fail(path, Show(j), std::string("must be true or false, not ") + j.type_name());
    return j.get<bool>();
  }
  std::string String(const Json& j, const std::string& path) const {
    if (!j.is_string()) Fail(path, Show(j), std::string("must be a string, not ") + j.type_name());
    return j.get<std::string>();
  }
  /// [x, y], or [x, y, third] when `third` is non-null (third then receives it, else 0).
  Vec2 Point(const Json& j, const std::string& path, double* third = nullptr) const {
    ExpectArray(j, path);
    const bool ok = j.size() == 2 || (third != nullptr && j.size() == 3);
    if (!ok) {
      Fail(path, Show(j),
           std::string("must have ") + (third ? "2 or 3" : "2") + " numbers, not " +
               std::to_string(j.size()));
    }
    const double x = Number(j[0], At(path, 0));  // x first: errors name the first bad one
    const Vec2 p(x, Number(j[1], At(path, 1)));
    if (third) *third = j.size() == 3 ? Number(j[2], At(path, 2)) : 0.0;
    return p;
  }

  const std::string& file() const { return file_; }
  bool lenient() const { return warnings_ != nullptr; }

 private:
  std::string file_;
  Warnings* warnings_;
};

double SignedArea(const std::vector<Vec2>& v) {
  double a = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) a += Cross(v[i], v[(i + 1) % v.size()]);
  return 0.5 * a;
}

bool InsidePolygon(const std::vector<Vec2>& v, const Vec2& p) {
  bool inside = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > p.y()) != (v[j].y() > p.y())) {
      const double x =
          v[j].x() + (p.y() - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

// ---------------------------------------------------------------------------------------------
// One scenario object. Arena-rosnav's keys; `stwp` additionally allows stwp's own keys.
// ---------------------------------------------------------------------------------------------

void ParseRobot(const Reader& r, const Json& j, const std::string& path, bool stwp, Scenario* s) {
  r.ExpectObject(j, path);
  if (stwp) {
    r.CheckKeys(j, path, "robot",
                {"start_pos", "goal_pos", "radius", "v_max", "a_max", "omega_max", "alpha_max",
                 "sensing_range", "holonomic"});
  } else {
    r.CheckKeys(j, path, "scenarios[].robot", {"start_pos", "goal_pos"});
  }
  s->start = r.Point(r.Required(j, path, "start_pos"), Join(path, "start_pos"), &s->start_yaw);
  double goal_yaw = 0.0;  // read and checked, unused: the task is to reach a position
  s->goal = r.Point(r.Required(j, path, "goal_pos"), Join(path, "goal_pos"), &goal_yaw);
  if (!stwp) return;
  const struct {
    const char* key;
    double* value;
  } numbers[] = {{"radius", &s->robot.radius},       {"v_max", &s->robot.v_max},
                 {"a_max", &s->robot.a_max},         {"omega_max", &s->robot.omega_max},
                 {"alpha_max", &s->robot.alpha_max}, {"sensing_range", &s->robot.sensing_range}};
  for (const auto& f : numbers) {
    if (const Json* v = Reader::Optional(j, f.key)) *f.value = r.Positive(*v, Join(path, f.key));
  }
  if (const Json* v = Reader::Optional(j, "holonomic")) {
    s->robot.holonomic = r.Bool(*v, Join(path, "holonomic"));
  }
}

void ParseWatchers(const Reader& r, const Json& j, const std::string& path, Scenario* s) {
  r.ExpectObject(j, path);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string p = Join(path, it.key());
    if (it.key().empty()) r.Fail(p, "\"\"", "watcher name must be non-empty");
    r.ExpectObject(it.value(), p);
    r.CheckKeys(it.value(), p, "scenarios[].watchers.*", {"pos", "range"});
    Watcher w;
    w.name = it.key();
    w.pos = r.Point(r.Required(it.value(), p, "pos"), Join(p, "pos"));
    w.range = r.Positive(r.Required(it.value(), p, "range"), Join(p, "range"));
    s->watchers.push_back(std::move(w));
  }
}

void ParseStatic(const Reader& r, const Json& j, const std::string& path, Scenario* s) {
  r.ExpectObject(j, path);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string p = Join(path, it.key());
    const Json& o = it.value();
    if (it.key().empty()) r.Fail(p, "\"\"", "static obstacle name must be non-empty");
    r.ExpectObject(o, p);
    const std::string shape = r.String(r.Required(o, p, "shape"), Join(p, "shape"));
    if (shape == "circle") {
      r.CheckKeys(o, p, "scenarios[].static_obstacles.*(circle)", {"shape", "x", "y", "radius"});
      StaticCircle c;
      c.name = it.key();
      c.center = Vec2(r.Number(r.Required(o, p, "x"), Join(p, "x")),
                      r.Number(r.Required(o, p, "y"), Join(p, "y")));
      c.radius = r.Positive(r.Required(o, p, "radius"), Join(p, "radius"));
      s->static_circles.push_back(std::move(c));
    } else if (shape == "polygon") {
      r.CheckKeys(o, p, "scenarios[].static_obstacles.*(polygon)", {"shape", "vertices"});
      const std::string vp = Join(p, "vertices");
      const Json& v = r.Required(o, p, "vertices");
      r.ExpectArray(v, vp);
      if (v.size() < 3) r.Fail(vp, Show(v), "a polygon needs at least 3 vertices");
      StaticPolygon poly;
      poly.name = it.key();
      for (std::size_t i = 0; i < v.size(); ++i) poly.vertices.push_back(r.Point(v[i], At(vp, i)));
      if (std::abs(SignedArea(poly.vertices)) <= 1e-12) {
        r.Fail(vp, Show(v), "polygon has zero area");
      }
      s->static_polygons.push_back(std::move(poly));
    } else {
      r.Fail(Join(p, "shape"), Show(o["shape"]), "unknown shape (expected circle or polygon)");
    }
  }
}

void ParseDynamic(const Reader& r, const Json& j, const std::string& path, Scenario* s) {
  r.ExpectObject(j, path);
  std::set<std::string> watcher_names;
  for (const Watcher& w : s->watchers) watcher_names.insert(w.name);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string p = Join(path, it.key());
    const Json& o = it.value();
    if (it.key().empty()) r.Fail(p, "\"\"", "obstacle name must be non-empty");
    r.ExpectObject(o, p);
    if (r.lenient()) {
      r.CheckKeys(o, p, "scenarios[].dynamic_obstacles.*",
                  {"obstacle_radius", "linear_velocity", "type", "start_pos", "waypoints",
                   "is_waypoint_relative", "mode", "triggers"});
    } else {  // stwp's own format has no body type
      r.CheckKeys(o, p, "",
                  {"obstacle_radius", "linear_velocity", "start_pos", "waypoints",
                   "is_waypoint_relative", "mode", "triggers"});
    }
    DynamicObstacle d;
    d.name = it.key();
    if (const Json* t = Reader::Optional(o, "type")) {
      // arena-rosnav's body type; its loader only builds circles (a disc of obstacle_radius).
      const std::string type = r.String(*t, Join(p, "type"));
      if (type != "circle") {
        r.Warn("scenarios[].dynamic_obstacles.*.type=" + type, Join(p, "type"), Show(*t),
               "body type is not supported (only \"circle\"); approximated by a disc of "
               "obstacle_radius");
      }
    }
    d.radius = r.Positive(r.Required(o, p, "obstacle_radius"), Join(p, "obstacle_radius"));
    d.speed = r.Positive(r.Required(o, p, "linear_velocity"), Join(p, "linear_velocity"));
    double z = 0.0;  // arena-rosnav writes [x, y, z]; z is ignored in 2-D
    const Vec2 start = r.Point(r.Required(o, p, "start_pos"), Join(p, "start_pos"), &z);
    const std::string wp = Join(p, "waypoints");
    const Json& w = r.Required(o, p, "waypoints");
    r.ExpectArray(w, wp);
    if (w.empty()) r.Fail(wp, Show(w), "needs at least one waypoint");
    const bool relative =
        r.Bool(r.Required(o, p, "is_waypoint_relative"), Join(p, "is_waypoint_relative"));
    d.path.push_back(start);
    for (std::size_t i = 0; i < w.size(); ++i) {
      // Relative waypoints are offsets from start_pos (each one, not from its predecessor).
      const Vec2 q = r.Point(w[i], At(wp, i), &z);
      const Vec2 abs = relative ? Vec2(start + q) : q;
      if (!abs.allFinite()) {
        r.Fail(At(wp, i), Show(w[i]), "start_pos + this relative waypoint is not a finite point");
      }
      d.path.push_back(abs);
    }
    const std::string mode = r.String(r.Required(o, p, "mode"), Join(p, "mode"));
    const auto m = MotionModeFromString(mode);
    if (!m) r.Fail(Join(p, "mode"), Show(o["mode"]), "unknown mode (expected yoyo, loop or once)");
    d.mode = *m;
    if (const Json* t = Reader::Optional(o, "triggers")) {
      const std::string tp = Join(p, "triggers");
      r.ExpectArray(*t, tp);
      for (std::size_t i = 0; i < t->size(); ++i) {
        const std::string name = r.String((*t)[i], At(tp, i));
        if (!watcher_names.count(name)) {
          r.Fail(At(tp, i), Show((*t)[i]), "names no watcher of this scenario");
        }
        d.triggers.push_back(name);
      }
    }
    s->dynamic_obstacles.push_back(std::move(d));
  }
}

Scenario ParseScenarioObject(const Reader& r, const Json& j, const std::string& path, bool stwp) {
  r.ExpectObject(j, path);
  if (stwp) {
    r.CheckKeys(j, path, "",
                {"format", "scene_name", "map", "seed", "repeats", "time_limit", "goal_tolerance",
                 "robot", "dynamic_obstacles", "static_obstacles", "watchers"});
  } else {
    r.CheckKeys(j, path, "scenarios[]",
                {"scene_name", "repeats", "lin_v", "robot", "dynamic_obstacles",
                 "static_obstacles", "watchers"});
  }
  Scenario s;
  s.source = r.file();
  s.name = r.String(r.Required(j, path, "scene_name"), Join(path, "scene_name"));
  if (const Json* v = Reader::Optional(j, "repeats")) {
    // arena-rosnav runs a scenario with repeats <= 0 zero times; the caller drops it (0 here).
    s.repeats = stwp ? r.PositiveInt(*v, Join(path, "repeats"))
                     : std::max(0, r.Int(*v, Join(path, "repeats")));
  }
  if (const Json* v = Reader::Optional(j, "lin_v")) r.Number(*v, Join(path, "lin_v"));
  ParseRobot(r, r.Required(j, path, "robot"), Join(path, "robot"), stwp, &s);
  // Watchers first: triggers refer to them wherever they appear in the file.
  if (const Json* v = Reader::Optional(j, "watchers")) {
    ParseWatchers(r, *v, Join(path, "watchers"), &s);
  }
  if (const Json* v = Reader::Optional(j, "static_obstacles")) {
    ParseStatic(r, *v, Join(path, "static_obstacles"), &s);
  }
  ParseDynamic(r, r.Required(j, path, "dynamic_obstacles"), Join(path, "dynamic_obstacles"), &s);
  if (stwp) {
    if (const Json* v = Reader::Optional(j, "map")) s.map = r.String(*v, Join(path, "map"));
    if (const Json* v = Reader::Optional(j, "seed")) s.seed = r.Seed(*v, Join(path, "seed"));
    if (const Json* v = Reader::Optional(j, "time_limit")) {
      s.time_limit = r.Positive(*v, Join(path, "time_limit"));
    }
    if (const Json* v = Reader::Optional(j, "goal_tolerance")) {
      s.goal_tolerance = r.Positive(*v, Join(path, "goal_tolerance"));
    }
  }
  return s;
}


// ---------------------------------------------------------------------------------------------
// The newer Arena-Rosnav formats: the task generator's ("obstacles", "robots") and the
// arena-tools editor's ("pedsim_agents", "robot_position", "robot_goal"). Both describe one
// scene with pedsim agents and model-based obstacles.
// ---------------------------------------------------------------------------------------------

// Pedsim's social behaviour: read by the pedestrian simulator, not representable here.
constexpr std::initializer_list<const char*> kPedsimBehaviourKeys = {
    "start_up_mode", "wait_time", "trigger_zone_radius",
    "chatting_probability", "tell_story_probability", "group_talking_probability",
    "talking_and_walking_probability", "requesting_service_probability",
    "requesting_guide_probability", "requesting_follower_probability", "max_talking_distance",
    "max_servicing_radius", "talking_base_time", "tell_story_base_time", "group_talking_base_time",
    "talking_and_walking_base_time", "receiving_service_base_time", "requesting_service_base_time",
    "force_factor_desired", "force_factor_obstacle", "force_factor_social", "force_factor_robot"};

bool IsOneOf(const std::string& key, std::initializer_list<const char*> keys) {
  return std::any_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; });
}

// Agent name: a string or an integer (both occur); empty or missing -> "agent_<i>".
std::string AgentName(const Reader& r, const Json& o, const std::string& p, std::size_t i) {
  const Json* n = Reader::Optional(o, "name");
  if (n == nullptr) return "agent_" + std::to_string(i);
  if (n->is_number_integer()) return n->dump();
  const std::string name = r.String(*n, Join(p, "name"));
  return name.empty() ? "agent_" + std::to_string(i) : name;
}

DynamicObstacle ParseAgent(const Reader& r, const Json& o, const std::string& p,
                           const std::string& kind, std::size_t i,
                           const ScenarioLoadOptions& opt) {
  r.ExpectObject(o, p);
  for (auto it = o.begin(); it != o.end(); ++it) {
    const std::string& k = it.key();
    if (IsOneOf(k, {"name", "pos", "waypoints", "vmax", "waypoint_mode", "number_of_peds"})) {
      continue;
    }
    if (IsOneOf(k, {"id", "type", "model", "yaml_file"})) continue;  // identity and looks
    if (IsOneOf(k, kPedsimBehaviourKeys)) {
      r.Warn(kind + ".<pedsim behaviour>", Join(p, k), Show(it.value()),
             "pedsim social-force / interaction parameters are ignored: the agent follows its "
             "waypoints at constant speed and does not react to the robot or to other agents");
      continue;
    }
    r.Warn(Join(kind, k), Join(p, k), Show(it.value()), "unknown field, ignored");
  }
  DynamicObstacle d;
  d.name = AgentName(r, o, p, i);
  d.radius = opt.agent_radius;
  r.Warn(kind + ".<radius>", p, "",
         "the format gives agents no size; each is a disc of radius " +
             FormatNumber(opt.agent_radius) + " m (ScenarioLoadOptions::agent_radius)");
  if (const Json* v = Reader::Optional(o, "vmax")) {
    d.speed = r.Positive(*v, Join(p, "vmax"));
  } else {
    d.speed = opt.agent_speed;
    r.Warn(kind + ".<vmax>", Join(p, "vmax"), "",
           "missing; the agent moves at " + FormatNumber(opt.agent_speed) +
               " m/s (ScenarioLoadOptions::agent_speed)");
  }
  if (const Json* n = Reader::Optional(o, "number_of_peds")) {
    if (r.PositiveInt(*n, Join(p, "number_of_peds")) > 1) {
      r.Warn(kind + ".number_of_peds", Join(p, "number_of_peds"), Show(*n),
             "a group of pedestrians is loaded as one agent");
    }
  }
  double third = 0.0;  // the orientation of pos, the reach radius of a waypoint: unused
  if (const Json* pos = Reader::Optional(o, "pos")) {
    d.path.push_back(r.Point(*pos, Join(p, "pos"), &third));
  } else {  // the task generator places such an agent at the origin
    r.Warn(kind + ".<no pos>", Join(p, "pos"), "", "missing; the agent starts at (0, 0)");
    d.path.push_back(Vec2::Zero());
  }
  const std::string wp = Join(p, "waypoints");
  const Json* w = Reader::Optional(o, "waypoints");
  if (w != nullptr) {
    r.ExpectArray(*w, wp);
    for (std::size_t k = 0; k < w->size(); ++k) d.path.push_back(r.Point((*w)[k], At(wp, k), &third));
  }
  if (d.path.size() < 2) {
    r.Warn(kind + ".<no waypoints>", wp, w ? Show(*w) : "",
           "an agent without waypoints stands still at pos");
    d.path.push_back(d.path.front());
  }
  // Pedsim: 0 visits the waypoints in order and starts over; 1 picks them at random.
  d.mode = MotionMode::kLoop;
  if (const Json* m = Reader::Optional(o, "waypoint_mode")) {
    const int mode = r.Int(*m, Join(p, "waypoint_mode"));
    if (mode != 0) {
      r.Warn(kind + ".waypoint_mode=" + std::to_string(mode), Join(p, "waypoint_mode"), Show(*m),
             mode == 1 ? "random waypoint order is not supported; replayed in file order (loop)"
                       : "unknown pedsim waypoint mode (0 = loop, 1 = random); replayed as loop");
    }
  }
  return d;
}

// Model-based obstacles ("model", "yaml_path", "model_path"): their shape lives in model files
// that the scenario does not contain, so they are checked and reported, not loaded.
void SkipModelObstacles(const Reader& r, const Json& list, const std::string& path,
                        const std::string& kind) {
  r.ExpectArray(list, path);
  std::set<std::string> models;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = At(path, i);
    const Json& o = list[i];
    r.ExpectObject(o, p);
    r.CheckKeys(o, p, kind, {"name", "pos", "model", "yaml_path", "model_path", "angle"});
    double yaw = 0.0;
    if (const Json* v = Reader::Optional(o, "pos")) r.Point(*v, Join(p, "pos"), &yaw);
    if (const Json* v = Reader::Optional(o, "angle")) r.Number(*v, Join(p, "angle"));
    for (const char* key : {"model", "yaml_path", "model_path"}) {
      if (const Json* v = Reader::Optional(o, key)) models.insert(r.String(*v, Join(p, key)));
    }
  }
  if (list.empty()) return;
  std::string names;
  for (const std::string& m : models) names += (names.empty() ? "" : ", ") + m;
  r.Warn(kind + ".<model>", path, "",
         std::to_string(list.size()) + " obstacle(s) given by model (" + names +
             ") not loaded: the file holds no geometry for them; draw them into the map or use "
             "the classic format's circle / polygon static obstacles");
}

void ParseArenaRobot(const Reader& r, const Json& start, const std::string& start_path,
                     const Json& goal, const std::string& goal_path, Scenario* s) {
  s->start = r.Point(start, start_path, &s->start_yaw);
  double goal_yaw = 0.0;  // checked, unused
  s->goal = r.Point(goal, goal_path, &goal_yaw);
}

void ParseArenaMapAndResets(const Reader& r, const Json& root, const char* map_key, Scenario* s) {
  if (const Json* m = Reader::Optional(root, map_key)) {
    r.Warn(map_key, map_key, Show(*m),
           std::string(map_key) == "map"
               ? "names an Arena-Rosnav world (arena_simulation_setup/worlds/<map>); not loaded, "
                 "the caller supplies the map"
               : "a path on the machine that wrote the file; not loaded, the caller supplies the "
                 "map");
    r.String(*m, map_key);
  }
  if (const Json* v = Reader::Optional(root, "resets")) {
    const int resets = r.Int(*v, "resets");
    if (resets >= 1) {
      s->repeats = resets;
    } else {
      r.Warn("resets<=0", "resets", Show(*v),
             "means the task generator's default number of resets; repeats = 1");
    }
  }
}

std::string StemName(const std::string& source) {
  const std::string stem = std::filesystem::path(source).stem().string();
  return stem.empty() ? "scenario" : stem;
}

// Newer agents have no unique names guaranteed: a repeated name gets a "#<n>" suffix.
void MakeNamesUnique(const Reader& r, const std::string& path, Scenario* s) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < s->dynamic_obstacles.size(); ++i) {
    DynamicObstacle& d = s->dynamic_obstacles[i];
    if (seen.insert(d.name).second) continue;
    const std::string old = d.name;
    for (int n = 2; !seen.insert(d.name = old + "#" + std::to_string(n)).second; ++n) {
    }
    r.Warn(path + "[].name(duplicate)", Join(At(path, i), "name"), "\"" + old + "\"",
           "duplicate agent name; renamed " + d.name);
  }
}

Scenario ParseArenaTasks(const Reader& r, const Json& root, const ScenarioLoadOptions& opt) {
  r.CheckKeys(root, "", "", {"format", "obstacles", "robots", "map", "resets"});
  Scenario s;
  s.source = r.file();
  s.name = StemName(r.file());
  const Json& robots = r.Required(root, "", "robots");
  r.ExpectArray(robots, "robots");
  if (robots.empty()) r.Fail("robots", "[]", "needs at least one robot");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string p = At("robots", i);
    r.ExpectObject(robots[i], p);
    r.CheckKeys(robots[i], p, "robots[]", {"start", "goal"});
    if (i > 0) continue;
    ParseArenaRobot(r, r.Required(robots[i], p, "start"), Join(p, "start"),
                    r.Required(robots[i], p, "goal"), Join(p, "goal"), &s);
  }
  if (robots.size() > 1) {
    r.Warn("robots", "robots", std::to_string(robots.size()) + " robots",
           "multi-robot scenes are not supported; robots[0] is the robot, the others are "
           "ignored");
  }
  if (const Json* obs = Reader::Optional(root, "obstacles")) {
    r.ExpectObject(*obs, "obstacles");
    r.CheckKeys(*obs, "obstacles", "obstacles", {"dynamic", "static", "interactive"});
    if (const Json* dyn = Reader::Optional(*obs, "dynamic")) {
      r.ExpectArray(*dyn, "obstacles.dynamic");
      for (std::size_t i = 0; i < dyn->size(); ++i) {
        s.dynamic_obstacles.push_back(ParseAgent(r, (*dyn)[i], At("obstacles.dynamic", i),
                                                 "obstacles.dynamic[]", i, opt));
      }
    }
    for (const char* group : {"static", "interactive"}) {
      if (const Json* v = Reader::Optional(*obs, group)) {
        const std::string p = Join("obstacles", group);
        SkipModelObstacles(r, *v, p, p + "[]");
      }
    }
  }
  ParseArenaMapAndResets(r, root, "map", &s);
  MakeNamesUnique(r, "obstacles.dynamic", &s);
  return s;
}

Scenario ParseArenaTools(const Reader& r, const Json& root, const ScenarioLoadOptions& opt) {
  r.CheckKeys(root, "", "",
              {"format", "map_path", "resets", "robot_position", "robot_goal", "pedsim_agents",
               "static_obstacles"});
  Scenario s;
  s.source = r.file();
  s.name = StemName(r.file());
  ParseArenaRobot(r, r.Required(root, "", "robot_position"), "robot_position",
                  r.Required(root, "", "robot_goal"), "robot_goal", &s);
  if (const Json* dyn = Reader::Optional(root, "pedsim_agents")) {
    r.ExpectArray(*dyn, "pedsim_agents");
    for (std::size_t i = 0; i < dyn->size(); ++i) {
      s.dynamic_obstacles.push_back(
          ParseAgent(r, (*dyn)[i], At("pedsim_agents", i), "pedsim_agents[]", i, opt));
    }
  }
  if (const Json* v = Reader::Optional(root, "static_obstacles")) {
    SkipModelObstacles(r, *v, "static_obstacles", "static_obstacles[]");
  }
  ParseArenaMapAndResets(r, root, "map_path", &s);
  MakeNamesUnique(r, "pedsim_agents", &s);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Structural validation of an in-memory scenario (also guards SaveScenario).
// ---------------------------------------------------------------------------------------------

void CheckStructure(const Scenario& s, const std::string& file) {
  auto fail = [&](const std::string& field, const std::string& value, const std::string& why) {
    throw InputError(file, field, value, why);
  };
  auto positive = [&](double x, const std::string& field) {
    if (!std::isfinite(x) || x <= 0.0) fail(field, FormatNumber(x), "must be finite and > 0");
  };
  auto finite_point = [&](const Vec2& p, const std::string& field) {
    if (!p.allFinite()) fail(field, ShowVec(p), "must be finite");
  };
  auto entry = [](const char* group, const std::string& name, std::size_t i) {
    return name.empty() ? At(group, i) : Join(group, name);
  };
  finite_point(s.start, "robot.start_pos");
  if (!std::isfinite(s.start_yaw))
    fail("robot.start_pos[2]", FormatNumber(s.start_yaw), "must be finite");
  finite_point(s.goal, "robot.goal_pos");
  if (s.repeats < 1) fail("repeats", std::to_string(s.repeats), "must be >= 1");
  positive(s.time_limit, "time_limit");
  positive(s.goal_tolerance, "goal_tolerance");
  std::string why;
  if (!s.robot.IsValid(&why)) fail("robot", "", why);

  std::set<std::string> watcher_names;
  for (std::size_t j = 0; j < s.watchers.size(); ++j) {
    const Watcher& w = s.watchers[j];
    const std::string p = entry("watchers", w.name, j);
    if (w.name.empty()) fail(p + ".name", "\"\"", "must be non-empty");
    if (!watcher_names.insert(w.name).second) fail(p, w.name, "duplicate watcher name");
    finite_point(w.pos, p + ".pos");
    positive(w.range, p + ".range");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.dynamic_obstacles.size(); ++i) {
    const DynamicObstacle& d = s.dynamic_obstacles[i];
    const std::string p = entry("dynamic_obstacles", d.name, i);
    if (d.name.empty()) fail(p + ".name", "\"\"", "must be non-empty");
    if (!names.insert(d.name).second) fail(p, d.name, "duplicate obstacle name");
    positive(d.radius, p + ".obstacle_radius");
    positive(d.speed, p + ".linear_velocity");
    if (d.path.size() < 2) {
      fail(p + ".waypoints", std::to_string(d.path.size()) + " points",
           "a path needs the start and at least one waypoint");
    }
    for (std::size_t k = 0; k < d.path.size(); ++k) finite_point(d.path[k], At(p + ".path", k));
    for (std::size_t k = 0; k < d.triggers.size(); ++k) {
      if (!watcher_names.count(d.triggers[k])) {
        fail(At(p + ".triggers", k), d.triggers[k], "names no watcher of this scenario");
      }
    }
  }
  std::set<std::string> static_names;
  for (std::size_t i = 0; i < s.static_circles.size(); ++i) {
    const StaticCircle& c = s.static_circles[i];
    const std::string p = entry("static_obstacles", c.name, i);
    if (c.name.empty()) fail(p + ".name", "\"\"", "must be non-empty");
    if (!static_names.insert(c.name).second) fail(p, c.name, "duplicate static obstacle name");
    finite_point(c.center, p + ".center");
    positive(c.radius, p + ".radius");
  }
  for (std::size_t i = 0; i < s.static_polygons.size(); ++i) {
    const StaticPolygon& poly = s.static_polygons[i];
    const std::string p = entry("static_obstacles", poly.name, s.static_circles.size() + i);
    if (poly.name.empty()) fail(p + ".name", "\"\"", "must be non-empty");
    if (!static_names.insert(poly.name).second)
      fail(p, poly.name, "duplicate static obstacle name");
    if (poly.vertices.size() < 3) {
      fail(p + ".vertices", std::to_string(poly.vertices.size()), "needs at least 3 vertices");
    }
    for (std::size_t k = 0; k < poly.vertices.size(); ++k) {
      finite_point(poly.vertices[k], At(p + ".vertices", k));
    }
    if (std::abs(SignedArea(poly.vertices)) <= 1e-12) fail(p + ".vertices", "", "zero area");
  }
}

Json PointJson(const Vec2& p) { return Json::array({p.x(), p.y()}); }

Json ToJson(const Scenario& s) {
  Json j;
  j["format"] = kFormatTag;
  j["scene_name"] = s.name;
  j["map"] = s.map;
  j["seed"] = s.seed;
  j["repeats"] = s.repeats;
  j["time_limit"] = s.time_limit;
  j["goal_tolerance"] = s.goal_tolerance;
  Json robot;
  robot["start_pos"] = Json::array({s.start.x(), s.start.y(), s.start_yaw});
  robot["goal_pos"] = PointJson(s.goal);
  robot["radius"] = s.robot.radius;
  robot["v_max"] = s.robot.v_max;
  robot["a_max"] = s.robot.a_max;
  robot["omega_max"] = s.robot.omega_max;
  robot["alpha_max"] = s.robot.alpha_max;
  robot["sensing_range"] = s.robot.sensing_range;
  robot["holonomic"] = s.robot.holonomic;
  j["robot"] = std::move(robot);
  Json dyn = Json::object();
  for (const DynamicObstacle& d : s.dynamic_obstacles) {
    Json o;
    o["obstacle_radius"] = d.radius;
    o["linear_velocity"] = d.speed;
    o["start_pos"] = PointJson(d.path.front());
    Json w = Json::array();
    for (std::size_t k = 1; k < d.path.size(); ++k) w.push_back(PointJson(d.path[k]));
    o["waypoints"] = std::move(w);
    o["is_waypoint_relative"] = false;
    o["mode"] = ToString(d.mode);
    o["triggers"] = d.triggers;
    dyn[d.name] = std::move(o);
  }
  j["dynamic_obstacles"] = std::move(dyn);
  Json stat = Json::object();
  for (const StaticCircle& c : s.static_circles) {
    stat[c.name] =
        Json{{"shape", "circle"}, {"x", c.center.x()}, {"y", c.center.y()}, {"radius", c.radius}};
  }
  for (const StaticPolygon& p : s.static_polygons) {
    Json v = Json::array();
    for (const Vec2& q : p.vertices) v.push_back(PointJson(q));
    stat[p.name] = Json{{"shape", "polygon"}, {"vertices", std::move(v)}};
  }
  j["static_obstacles"] = std::move(stat);
  Json wat = Json::object();
  for (const Watcher& w : s.watchers) {
    wat[w.name] = Json{{"pos", PointJson(w.pos)}, {"range", w.range}};
  }
  j["watchers"] = std::move(wat);
  return j;
}

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "<file>", "", "does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path, "<file>", "", "is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "<file>", "", "cannot be opened for reading");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw InputError(path, "<file>", "", "read error");
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// Motion along a polyline.
// ---------------------------------------------------------------------------------------------

double PolylineLength(const std::vector<Vec2>& p) {
  double L = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) L += (p[i + 1] - p[i]).norm();
  return L;
}

// Point at arc length d in [0, total) along the n-1 segments of point(0..n-1), and the unit
// direction of the segment it lies on (right-continuous at vertices; zero-length segments are
// skipped). d beyond the end gives the last point and the last non-degenerate direction.
template <typename PointFn>
void WalkPolyline(PointFn point, std::size_t n, double d, Vec2* pos, Vec2* dir) {
  Vec2 last_dir = Vec2::Zero();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec2 a = point(i), b = point(i + 1);
    const double len = (b - a).norm();
    if (len <= 0.0) continue;
    last_dir = (b - a) / len;
    if (d < len) {
      *pos = a + d * last_dir;
      *dir = last_dir;
      return;
    }
    d -= len;
  }
  *pos = point(n - 1);
  *dir = last_dir;
}

// Position and unit direction of motion (zero when stopped) s seconds after activation.
void Locate(const DynamicObstacle& o, double s, Vec2* pos, Vec2* dir) {
  // Programming errors of the caller (a loaded scenario never has them), not input:
  // std::invalid_argument, not InputError.
  if (o.path.empty()) throw std::invalid_argument("DynamicObstacle '" + o.name + "': empty path");
  if (std::isnan(s)) throw std::invalid_argument("DynamicObstacle '" + o.name + "': NaN time");
  const std::vector<Vec2>& p = o.path;
  const std::size_t n = p.size();
  *pos = p[0];
  *dir = Vec2::Zero();
  if (s < 0.0 || n < 2) return;
  const double L = PolylineLength(p);
  const double d = o.speed * s;
  auto forward = [&p](std::size_t i) { return p[i]; };
  switch (o.mode) {
    case MotionMode::kOnce:
      if (L <= 0.0) return;
      if (d >= L) {
        *pos = p[n - 1];
        return;  // stopped
      }
      WalkPolyline(forward, n, d, pos, dir);
      return;
    case MotionMode::kLoop: {
      const double closed = L + (p[n - 1] - p[0]).norm();
      if (closed <= 0.0) return;
      auto closed_point = [&p, n](std::size_t i) { return i == n ? p[0] : p[i]; };
      WalkPolyline(closed_point, n + 1, std::fmod(d, closed), pos, dir);
      return;
    }
    case MotionMode::kYoyo: {
      if (L <= 0.0) return;
      const double phase = std::fmod(d, 2.0 * L);
      if (phase < L) {
        WalkPolyline(forward, n, phase, pos, dir);
      } else {
        auto backward = [&p, n](std::size_t i) { return p[n - 1 - i]; };
        WalkPolyline(backward, n, phase - L, pos, dir);
      }
      return;
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API
// ---------------------------------------------------------------------------------------------

std::optional<MotionMode> MotionModeFromString(const std::string& s) {
  MotionMode mode;
  if (FromName(s, kMotionModeNames, &mode)) return mode;
  return std::nullopt;
}

Vec2 DynamicObstacle::PositionAt(double s) const {
  Vec2 pos, dir;
  Locate(*this, s, &pos, &dir);
  return pos;
}

Vec2 DynamicObstacle::VelocityAt(double s) const {
  Vec2 pos, dir;
  Locate(*this, s, &pos, &dir);
  return speed * dir;
}

double DynamicObstacle::CycleLength() const {
  const double L = PolylineLength(path);
  switch (mode) {
    case MotionMode::kOnce:
      return L;
    case MotionMode::kYoyo:
      return 2.0 * L;
    case MotionMode::kLoop:
      return path.empty() ? 0.0 : L + (path.back() - path.front()).norm();
  }
  return L;
}

std::string ScenarioWarning::ToString() const {
  return InputError(file, field, value, message).what();  // the same "file: field ..." layout
}

bool ScenarioLoadOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "ScenarioLoadOptions::");
  if (!IsPositive(agent_radius)) return fail("agent_radius", agent_radius, "finite and > 0");
  if (!IsPositive(agent_speed)) return fail("agent_speed", agent_speed, "finite and > 0");
  return true;
}

namespace {
// Parses and collects the warnings (nobody is told of them yet).
ScenarioFile ParseCollect(const std::string& json_text, const std::string& source,
                          const ScenarioLoadOptions& options) {
  const std::string file = SourceName(source);
  ValidateOrThrow(options, file, "<options>");
  const Json root = ParseJsonText(json_text, file);
  Warnings warnings(file, options.strict);
  const Reader strict(file);
  const Reader r(file, &warnings);
  strict.ExpectObject(root, "");
  ScenarioFile out;
  // "arena-tools" is the tag of files written by Arena-Rosnav's scenario editor.
  const bool stwp_tag = root.contains("format") && !(root["format"].is_string() &&
                                                     root["format"] == "arena-tools");
  const char* list_key = root.contains("scenarios") ? "scenarios" : "scenerios";
  if (stwp_tag) {
    const std::string tag = strict.String(root["format"], "format");
    if (tag != kFormatTag) {
      strict.Fail("format", Show(root["format"]),
                  std::string("unknown format (this reader knows ") + kFormatTag +
                      " and arena-tools)");
    }
    out.format = ScenarioFormat::kStwp;
    out.scenarios.push_back(ParseScenarioObject(strict, root, "", true));
  } else if (root.contains(list_key)) {
    out.format = ScenarioFormat::kArenaClassic;
    if (std::string(list_key) == "scenerios") {
      r.Warn("scenerios", "scenerios", "", "read as \"scenarios\" (a misspelling that arena-rosnav's "
             "example generator writes)");
    }
    r.CheckKeys(root, "", "", {list_key});
    const Json& list = root[list_key];
    r.ExpectArray(list, list_key);
    if (list.empty()) r.Fail(list_key, "[]", "the file holds no scenario");
    for (std::size_t i = 0; i < list.size(); ++i) {
      Scenario s = ParseScenarioObject(r, list[i], At(list_key, i), false);
      if (s.repeats == 0) {
        r.Warn(At(list_key, i) + ".repeats<=0", Join(At(list_key, i), "repeats"),
               Show(list[i]["repeats"]), "repeats <= 0 disables the scenario; it is skipped");
        continue;
      }
      out.scenarios.push_back(std::move(s));
    }
    if (out.scenarios.empty()) {  // list[0] has repeats <= 0
      const std::string field = Join(At(list_key, 0), "repeats");
      r.Fail(field, Show(list[0]["repeats"]),
             "every scenario of the file is disabled (repeats <= 0)");
    }
  } else if (root.contains("obstacles") || root.contains("robots")) {
    out.format = ScenarioFormat::kArenaTasks;
    out.scenarios.push_back(ParseArenaTasks(r, root, options));
  } else if (root.contains("pedsim_agents") || root.contains("robot_position")) {
    out.format = ScenarioFormat::kArenaTools;
    out.scenarios.push_back(ParseArenaTools(r, root, options));
  } else {
    strict.Fail("<root>", Show(root),
                std::string("not a scenario: expected an stwp scenario (\"format\": \"") +
                    kFormatTag +
                    "\"), an arena-rosnav file (top-level \"scenarios\"), an Arena-Rosnav task "
                    "scenario (\"obstacles\" / \"robots\") or an arena-tools one "
                    "(\"pedsim_agents\" / \"robot_position\")");
  }
  for (Scenario& s : out.scenarios) {
    s.source = source;
    CheckStructure(s, file);  // the parser already enforced all of it; a safety net
  }
  out.warnings = std::move(warnings.list());
  return out;
}

// Hands the collected warnings to options.on_warning, or prints them to stderr.
std::vector<Scenario> Deliver(ScenarioFile f, const ScenarioLoadOptions& options) {
  for (const ScenarioWarning& w : f.warnings) {
    if (options.on_warning) {
      options.on_warning(w);
    } else {
      std::cerr << "warning: " << w.ToString() << "\n";
    }
  }
  return std::move(f.scenarios);
}
}  // namespace

ScenarioFile ParseScenarioFile(const std::string& json_text, const std::string& source,
                               const ScenarioLoadOptions& options) {
  ScenarioFile f = ParseCollect(json_text, source, options);
  if (options.on_warning) {
    for (const ScenarioWarning& w : f.warnings) options.on_warning(w);
  }
  return f;
}

std::vector<Scenario> ParseScenarios(const std::string& json_text, const std::string& source,
                                     const ScenarioLoadOptions& options) {
  return Deliver(ParseCollect(json_text, source, options), options);
}

ScenarioFile LoadScenarioFile(const std::string& path, const ScenarioLoadOptions& options) {
  return ParseScenarioFile(ReadFile(path), path, options);
}

std::vector<Scenario> LoadScenarios(const std::string& path, const ScenarioLoadOptions& options) {
  return Deliver(ParseCollect(ReadFile(path), path, options), options);
}

Scenario LoadScenario(const std::string& path, int index, const ScenarioLoadOptions& options) {
  std::vector<Scenario> all = LoadScenarios(path, options);
  if (index < 0 || index >= static_cast<int>(all.size())) {
    throw InputError(
        path, "scenarios", std::to_string(index),
        "index out of range (the file holds " + std::to_string(all.size()) + " scenario(s))");
  }
  return std::move(all[static_cast<std::size_t>(index)]);
}

std::string SerializeScenario(const Scenario& scenario) {
  CheckStructure(scenario, SourceName(scenario.source));
  return ToJson(scenario).dump(2) + "\n";
}

void SaveScenario(const Scenario& scenario, const std::string& path) {
  CheckStructure(scenario, path);
  const std::string text = ToJson(scenario).dump(2) + "\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, "<file>", "", "cannot be opened for writing");
  out << text;
  out.close();
  if (!out) throw InputError(path, "<file>", "", "write error");
}

std::string ResolveMapPath(const Scenario& scenario) {
  const std::string& m = scenario.map;
  if (m.empty() || m.rfind("builtin:", 0) == 0) return m;
  const std::filesystem::path p(m);
  if (p.is_absolute()) return m;
  return (std::filesystem::path(scenario.source).parent_path() / p).lexically_normal().string();
}

void ValidateScenarioStructure(const Scenario& scenario) {
  CheckStructure(scenario, SourceName(scenario.source));
}

void ValidateScenario(const Scenario& scenario, const OccupancyGrid& map) {
  const std::string file = SourceName(scenario.source);
  CheckStructure(scenario, file);
  if (map.empty()) throw InputError(file, "map", "empty", "the map has no cells");
  const struct {
    const char* field;
    Vec2 p;
  } ends[] = {{"robot.start_pos", scenario.start}, {"robot.goal_pos", scenario.goal}};
  for (const auto& e : ends) {
    if (!map.InBoundsWorld(e.p)) {
      const Vec2 lo = map.min_corner(), hi = map.max_corner();
      throw InputError(file, e.field, ShowVec(e.p),
                       "outside the map [" + FormatNumber(lo.x()) + ", " + FormatNumber(hi.x()) +
                           "] x [" + FormatNumber(lo.y()) + ", " + FormatNumber(hi.y()) + "]");
    }
    if (map.IsBlockedWorld(e.p)) {
      const Vec2i c = map.WorldToCell(e.p);
      throw InputError(file, e.field, ShowVec(e.p),
                       "lies in a blocked (occupied or unknown) map cell (" +
                           std::to_string(c.x()) + ", " + std::to_string(c.y()) + ")");
    }
    for (const StaticCircle& c : scenario.static_circles) {
      if ((e.p - c.center).norm() <= c.radius) {
        throw InputError(file, e.field, ShowVec(e.p), "lies inside static obstacle " + c.name);
      }
    }
    for (const StaticPolygon& poly : scenario.static_polygons) {
      if (InsidePolygon(poly.vertices, e.p)) {
        throw InputError(file, e.field, ShowVec(e.p), "lies inside static obstacle " + poly.name);
      }
    }
  }
}

void ApplyStaticObstacles(const Scenario& scenario, OccupancyGrid* grid) {
  // Programming errors of the caller (a loaded scenario never has them), not input:
  // std::invalid_argument, not InputError.
  if (grid == nullptr) throw std::invalid_argument("ApplyStaticObstacles: null grid");
  for (const StaticCircle& c : scenario.static_circles) grid->FillCircle(c.center, c.radius);
  for (const StaticPolygon& p : scenario.static_polygons) grid->FillPolygon(p.vertices);
}

// ---------------------------------------------------------------------------------------------
// ScenarioClock
// ---------------------------------------------------------------------------------------------

ScenarioClock::ScenarioClock(const Scenario& scenario)
    : obstacles_(scenario.dynamic_obstacles), watchers_(scenario.watchers) {
  CheckStructure(scenario, SourceName(scenario.source));
  latch_time_.assign(watchers_.size(), kInf);
  trigger_index_.resize(obstacles_.size());
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    for (const std::string& name : obstacles_[i].triggers) {
      for (std::size_t j = 0; j < watchers_.size(); ++j) {
        if (watchers_[j].name == name) trigger_index_[i].push_back(static_cast<int>(j));
      }
    }
  }
}

void ScenarioClock::Update(double t, const Vec2& robot) {
  // The simulator's own clock calls this: a bad time is a programming error, not an input.
  if (!std::isfinite(t) || !robot.allFinite()) {
    throw std::invalid_argument("ScenarioClock::Update: non-finite time or robot position");
  }
  if (t < last_update_) {
    throw std::invalid_argument("ScenarioClock::Update: time went backwards (" + FormatNumber(t) +
                                " < " + FormatNumber(last_update_) + ")");
  }
  last_update_ = t;
  for (std::size_t j = 0; j < watchers_.size(); ++j) {
    if (latch_time_[j] == kInf && (robot - watchers_[j].pos).norm() <= watchers_[j].range) {
      latch_time_[j] = t;
    }
  }
}

double ScenarioClock::LatchTime(const std::string& watcher) const {
  for (std::size_t j = 0; j < watchers_.size(); ++j) {
    if (watchers_[j].name == watcher) return latch_time_[j];
  }
  throw std::out_of_range("ScenarioClock: no watcher named '" + watcher + "'");
}

bool ScenarioClock::IsTriggered(const std::string& watcher) const {
  return LatchTime(watcher) < kInf;
}

double ScenarioClock::ActivationTime(int i) const {
  if (i < 0 || i >= num_obstacles()) {
    throw std::out_of_range("ScenarioClock: no obstacle " + std::to_string(i));
  }
  const std::vector<int>& trig = trigger_index_[static_cast<std::size_t>(i)];
  if (trig.empty()) return 0.0;
  double t = kInf;
  for (int j : trig) t = std::min(t, latch_time_[static_cast<std::size_t>(j)]);
  return t;
}

Vec2 ScenarioClock::Position(int i, double t) const {
  const double a = ActivationTime(i);
  const DynamicObstacle& o = obstacles_[static_cast<std::size_t>(i)];
  if (a == kInf) return o.path.front();
  return o.PositionAt(t - a);
}

Vec2 ScenarioClock::Velocity(int i, double t) const {
  const double a = ActivationTime(i);
  const DynamicObstacle& o = obstacles_[static_cast<std::size_t>(i)];
  if (a == kInf) return Vec2::Zero();
  return o.VelocityAt(t - a);
}

}  // namespace stwp
