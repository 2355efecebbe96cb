#include "stwp/sim/trace.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace stwp {
namespace {

using Json = nlohmann::ordered_json;
constexpr const char* kFormat = "stwp-trace-1";

Json Points(const std::vector<Vec2>& pts) {
  Json a = Json::array();
  for (const Vec2& p : pts) a.push_back(Json::array({p.x(), p.y()}));
  return a;
}

/// Reads typed fields from a parsed trace, naming the offending field on failure.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  const Json& Get(const Json& obj, const char* key, const std::string& path) const {
    if (!obj.is_object() || !obj.contains(key)) throw Error(path + key, "missing", "required");
    return obj.at(key);
  }
  double Number(const Json& v, const std::string& field) const {
    if (!v.is_number()) throw Error(field, v.dump(), "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) throw Error(field, v.dump(), "expected a finite number");
    return x;
  }
  bool Bool(const Json& v, const std::string& field) const {
    if (!v.is_boolean()) throw Error(field, v.dump(), "expected a boolean");
    return v.get<bool>();
  }
  Vec2 Point(const Json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != 2) throw Error(field, v.dump(), "expected [x, y]");
    return Vec2(Number(v[0], field + "[0]"), Number(v[1], field + "[1]"));
  }
  std::vector<Vec2> Points(const Json& v, const std::string& field) const {
    if (!v.is_array()) throw Error(field, v.dump().substr(0, 40), "expected an array");
    std::vector<Vec2> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      out.push_back(Point(v[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }
  std::vector<double> Numbers(const Json& v, const std::string& field) const {
    if (!v.is_array()) throw Error(field, v.dump().substr(0, 40), "expected an array");
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      out.push_back(Number(v[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }
  InputError Error(const std::string& field, const std::string& value,
                   const std::string& reason) const {
    return InputError(source_, field, value, reason);
  }

 private:
  std::string source_;
};

}  // namespace

std::string TraceToJson(const EpisodeTrace& tr) {
  Json j;
  j["format"] = kFormat;
  j["scenario"] = tr.scenario;
  j["start"] = Json::array({tr.start.x(), tr.start.y()});
  j["goal"] = Json::array({tr.goal.x(), tr.goal.y()});
  j["robot_radius"] = tr.robot_radius;
  j["goal_tolerance"] = tr.goal_tolerance;
  j["sensing_range"] = tr.sensing_range;
  j["obstacle_radius"] = tr.obstacle_radius;
  j["obstacle_is_agent"] = tr.obstacle_is_agent;
  j["watcher_pos"] = Points(tr.watcher_pos);
  j["watcher_range"] = tr.watcher_range;
  j["time"] = tr.time;
  j["robot_xy"] = Points(tr.robot_xy);
  j["robot_yaw"] = tr.robot_yaw;
  j["robot_speed"] = tr.robot_speed;
  j["robot_velocity"] = Points(tr.robot_velocity);
  j["robot_omega"] = tr.robot_omega;
  j["subgoal"] = Points(tr.subgoal);
  j["obstacle_xy"] = Points(tr.obstacle_xy);
  Json subgoals = Json::array();
  for (const SubgoalChange& s : tr.subgoals) {
    subgoals.push_back(
        Json{{"time", s.time}, {"xy", {s.subgoal.x(), s.subgoal.y()}}, {"is_goal", s.is_goal}});
  }
  j["subgoals"] = subgoals;
  Json plans = Json::array();
  for (const PlanSnapshot& p : tr.plans)
    plans.push_back(Json{{"time", p.time}, {"path", Points(p.path)}});
  j["plans"] = plans;
  Json collisions = Json::array();
  for (const CollisionEvent& e : tr.collisions) {
    collisions.push_back(Json{{"time", e.time},
                              {"xy", {e.position.x(), e.position.y()}},
                              {"source", ToString(e.source)},
                              {"index", e.index},
                              {"distance", e.distance}});
  }
  j["collisions"] = collisions;
  j["global_path"] = Points(tr.global_path);
  Json calls = Json::array();
  for (const GeneratorCall& c : tr.generator_calls) {
    calls.push_back(Json{{"time", c.time},
                         {"xy", {c.subgoal.x(), c.subgoal.y()}},
                         {"is_goal", c.subgoal_is_goal},
                         {"ok", c.ok},
                         {"subgoal_changed", c.subgoal_changed},
                         {"global_replanned", c.global_replanned},
                         {"mid_replanned", c.mid_replanned},
                         {"wall_clock_caps", c.wall_clock_caps},
                         {"reason", c.reason}});
  }
  j["generator_calls"] = calls;
  return j.dump();
}

EpisodeTrace TraceFromJson(const std::string& json_text, const std::string& source) {
  const Reader rd(source);
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw rd.Error("<json>", "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw rd.Error("<root>", "", "expected a JSON object");
  const Json& format = rd.Get(j, "format", "");
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    throw rd.Error("format", format.dump(), std::string("expected \"") + kFormat + "\"");
  }
  EpisodeTrace tr;
  const Json& name = rd.Get(j, "scenario", "");
  if (!name.is_string()) throw rd.Error("scenario", name.dump(), "expected a string");
  tr.scenario = name.get<std::string>();
  tr.start = rd.Point(rd.Get(j, "start", ""), "start");
  tr.goal = rd.Point(rd.Get(j, "goal", ""), "goal");
  tr.robot_radius = rd.Number(rd.Get(j, "robot_radius", ""), "robot_radius");
  tr.goal_tolerance = rd.Number(rd.Get(j, "goal_tolerance", ""), "goal_tolerance");
  // Written since the per-call records were added; older traces keep the defaults.
  if (j.contains("sensing_range"))
    tr.sensing_range = rd.Number(j.at("sensing_range"), "sensing_range");
  tr.obstacle_radius = rd.Numbers(rd.Get(j, "obstacle_radius", ""), "obstacle_radius");
  for (double x : rd.Numbers(rd.Get(j, "obstacle_is_agent", ""), "obstacle_is_agent")) {
    tr.obstacle_is_agent.push_back(x != 0.0 ? 1 : 0);
  }
  if (tr.obstacle_is_agent.size() != tr.obstacle_radius.size()) {
    throw rd.Error("obstacle_is_agent", std::to_string(tr.obstacle_is_agent.size()),
                   "must have one entry per obstacle_radius entry");
  }
  tr.watcher_pos = rd.Points(rd.Get(j, "watcher_pos", ""), "watcher_pos");
  tr.watcher_range = rd.Numbers(rd.Get(j, "watcher_range", ""), "watcher_range");
  if (tr.watcher_range.size() != tr.watcher_pos.size()) {
    throw rd.Error("watcher_range", std::to_string(tr.watcher_range.size()),
                   "must have one entry per watcher_pos entry");
  }
  tr.time = rd.Numbers(rd.Get(j, "time", ""), "time");
  tr.robot_xy = rd.Points(rd.Get(j, "robot_xy", ""), "robot_xy");
  tr.robot_yaw = rd.Numbers(rd.Get(j, "robot_yaw", ""), "robot_yaw");
  tr.robot_speed = rd.Numbers(rd.Get(j, "robot_speed", ""), "robot_speed");
  tr.subgoal = rd.Points(rd.Get(j, "subgoal", ""), "subgoal");
  // Optional (traces written before they were recorded); when given, one per frame or none.
  if (j.contains("robot_velocity"))
    tr.robot_velocity = rd.Points(j.at("robot_velocity"), "robot_velocity");
  if (j.contains("robot_omega")) tr.robot_omega = rd.Numbers(j.at("robot_omega"), "robot_omega");
  tr.obstacle_xy = rd.Points(rd.Get(j, "obstacle_xy", ""), "obstacle_xy");
  const std::size_t frames = tr.time.size();
  // Per-frame arrays: one entry per frame; the optional ones may also be empty.
  const struct {
    const char* name;
    std::size_t size;
    bool optional;
  } per_frame[] = {{"robot_xy", tr.robot_xy.size(), false},
                   {"robot_yaw", tr.robot_yaw.size(), false},
                   {"robot_speed", tr.robot_speed.size(), false},
                   {"subgoal", tr.subgoal.size(), false},
                   {"robot_velocity", tr.robot_velocity.size(), true},
                   {"robot_omega", tr.robot_omega.size(), true}};
  for (const auto& f : per_frame) {
    if (f.size != frames && !(f.optional && f.size == 0)) {
      throw rd.Error(f.name, std::to_string(f.size),
                     "must have one entry per frame (" + std::to_string(frames) + ")" +
                         (f.optional ? " or none" : ""));
    }
  }
  if (tr.obstacle_xy.size() != frames * tr.obstacle_radius.size()) {
    throw rd.Error("obstacle_xy", std::to_string(tr.obstacle_xy.size()),
                   "must have frames x obstacles = " +
                       std::to_string(frames * tr.obstacle_radius.size()) + " entries");
  }
  const Json& subgoals = rd.Get(j, "subgoals", "");
  if (!subgoals.is_array()) throw rd.Error("subgoals", "", "expected an array");
  for (std::size_t i = 0; i < subgoals.size(); ++i) {
    const std::string f = "subgoals[" + std::to_string(i) + "].";
    const Json& s = subgoals[i];
    SubgoalChange c;
    c.time = rd.Number(rd.Get(s, "time", f), f + "time");
    c.subgoal = rd.Point(rd.Get(s, "xy", f), f + "xy");
    c.is_goal = rd.Bool(rd.Get(s, "is_goal", f), f + "is_goal");
    tr.subgoals.push_back(c);
  }
  const Json& plans = rd.Get(j, "plans", "");
  if (!plans.is_array()) throw rd.Error("plans", "", "expected an array");
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const std::string f = "plans[" + std::to_string(i) + "].";
    PlanSnapshot p;
    p.time = rd.Number(rd.Get(plans[i], "time", f), f + "time");
    p.path = rd.Points(rd.Get(plans[i], "path", f), f + "path");
    tr.plans.push_back(std::move(p));
  }
  const Json& collisions = rd.Get(j, "collisions", "");
  if (!collisions.is_array()) throw rd.Error("collisions", "", "expected an array");
  for (std::size_t i = 0; i < collisions.size(); ++i) {
    const std::string f = "collisions[" + std::to_string(i) + "].";
    const Json& c = collisions[i];
    CollisionEvent e;
    e.time = rd.Number(rd.Get(c, "time", f), f + "time");
    e.position = rd.Point(rd.Get(c, "xy", f), f + "xy");
    const Json& src = rd.Get(c, "source", f);
    const std::string s = src.is_string() ? src.get<std::string>() : "";
    if (s == "wall") {
      e.source = CollisionSource::kWall;
    } else if (s == "obstacle") {
      e.source = CollisionSource::kObstacle;
    } else if (s == "agent") {
      e.source = CollisionSource::kAgent;
    } else {
      throw rd.Error(f + "source", src.dump(), "expected \"wall\", \"obstacle\" or \"agent\"");
    }
    const Json& idx = rd.Get(c, "index", f);
    if (!idx.is_number_integer()) throw rd.Error(f + "index", idx.dump(), "expected an integer");
    e.index = idx.get<int>();
    e.distance = rd.Number(rd.Get(c, "distance", f), f + "distance");
    tr.collisions.push_back(e);
  }
  tr.global_path = rd.Points(rd.Get(j, "global_path", ""), "global_path");
  if (j.contains("generator_calls")) {
    const Json& calls = j.at("generator_calls");
    if (!calls.is_array()) throw rd.Error("generator_calls", "", "expected an array");
    const auto flag = [&](const Json& obj, const char* key, const std::string& f) {
      return rd.Bool(rd.Get(obj, key, f), f + key);
    };
    for (std::size_t i = 0; i < calls.size(); ++i) {
      const std::string f = "generator_calls[" + std::to_string(i) + "].";
      const Json& c = calls[i];
      GeneratorCall call;
      call.time = rd.Number(rd.Get(c, "time", f), f + "time");
      call.subgoal = rd.Point(rd.Get(c, "xy", f), f + "xy");
      call.subgoal_is_goal = flag(c, "is_goal", f);
      call.ok = flag(c, "ok", f);
      call.subgoal_changed = flag(c, "subgoal_changed", f);
      call.global_replanned = flag(c, "global_replanned", f);
      call.mid_replanned = flag(c, "mid_replanned", f);
      const Json& caps = rd.Get(c, "wall_clock_caps", f);
      if (!caps.is_number_integer())
        throw rd.Error(f + "wall_clock_caps", caps.dump(), "expected an integer");
      call.wall_clock_caps = caps.get<int>();
      const Json& reason = rd.Get(c, "reason", f);
      if (!reason.is_string()) throw rd.Error(f + "reason", reason.dump(), "expected a string");
      call.reason = reason.get<std::string>();
      tr.generator_calls.push_back(std::move(call));
    }
  }
  return tr;
}

void SaveTrace(const EpisodeTrace& trace, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "<file>", path, "cannot open for writing");
  out << TraceToJson(trace) << '\n';
  if (!out) throw InputError(path, "<file>", path, "write failed");
}

EpisodeTrace LoadTrace(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "<file>", path, "cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  return TraceFromJson(ss.str(), path);
}

}  // namespace stwp
