#include "records.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "options.hpp"
#include "stwp/core/validation.hpp"
#include "stwp_build_info.hpp"

namespace stwp::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

std::uint64_t Fnv1a64(std::string_view data, std::uint64_t h) {
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Hex64(std::uint64_t x) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(x));
  return buf;
}

namespace {

std::string ReadWholeFile(const fs::path& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::string HashFile(const fs::path& path) {
  bool ok = false;
  const std::string bytes = ReadWholeFile(path, &ok);
  if (!ok) throw InputError(path.string(), "<file>", "", "cannot be read to hash it");
  return Hex64(Fnv1a64(bytes));
}

void WriteFileAtomically(const fs::path& path, const std::string& text) {
  std::ostringstream tmp_name;
  tmp_name << path.filename().string() << ".tmp-" << ::getpid() << "-"
           << std::hash<std::thread::id>()(std::this_thread::get_id());
  const fs::path tmp = path.parent_path() / tmp_name.str();
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::string RecordFileName(const TaskKey& key) {
  return "c" + std::to_string(key.cell) + "_e" + std::to_string(key.episode) + "_" +
         key.generator + ".jsonl";
}

// ---------------------------------------------------------------------------------------
// Episode lines
// ---------------------------------------------------------------------------------------

std::string EpisodeLine(const EpisodeRecord& r) {
  if (!r.episode_line.empty()) return r.episode_line;
  json j = json::parse(EpisodeResultToJson(r.result, /*include_timings=*/false, -1));
  j["cell"] = r.cell;
  j["episode"] = r.episode;
  j["group"] = r.group;
  j["num_obstacles"] = r.num_obstacles;
  j["obstacles_placed"] = r.obstacles_placed;
  j["label"] = r.label;
  j["obstacle_speed"] = r.speed;
  j["obstacle_speeds"] = r.speed_label;
  return j.dump();
}

std::string TimingsLine(const EpisodeRecord& r) {
  if (!r.timings_line.empty()) return r.timings_line;
  const json timed = json::parse(EpisodeResultToJson(r.result, /*include_timings=*/true, -1));
  return json{{"cell", r.cell},
              {"episode", r.episode},
              {"generator", r.generator},
              {"timings", timed["timings"]}}
      .dump();
}

namespace {

/// Typed access to a JSON object's fields, with errors naming the source and the field.
class Fields {
 public:
  Fields(const json& j, std::string source, std::string prefix = "")
      : j_(j), source_(std::move(source)), prefix_(std::move(prefix)) {
    if (!j_.is_object()) throw InputError(source_, prefix_.empty() ? "<json>" : prefix_, j_.dump(), "must be an object");
  }
  const json& At(const std::string& key) const {
    if (!j_.contains(key)) throw InputError(source_, prefix_ + key, "", "missing");
    return j_.at(key);
  }
  template <typename T>
  T Get(const std::string& key) const {
    const json& v = At(key);
    try {
      return v.get<T>();
    } catch (const std::exception&) {
      throw InputError(source_, prefix_ + key, v.dump(), "has the wrong type");
    }
  }
  /// A number, with null read as `null_value` (non-finite values are written as null).
  double Number(const std::string& key, double null_value) const {
    const json& v = At(key);
    if (v.is_null()) return null_value;
    if (!v.is_number()) throw InputError(source_, prefix_ + key, v.dump(), "must be a number");
    return v.get<double>();
  }
  std::optional<double> OptionalNumber(const std::string& key) const {
    const json& v = At(key);
    if (v.is_null()) return std::nullopt;
    return Number(key, 0.0);
  }
  Fields Sub(const std::string& key) const { return Fields(At(key), source_, prefix_ + key + "."); }
  const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string source_, prefix_;
};

Summary SummaryFrom(const Fields& f) {
  Summary s;
  s.count = f.Get<int>("count");
  s.mean = f.Number("mean", 0.0);
  s.p50 = f.Number("p50", 0.0);
  s.p95 = f.Number("p95", 0.0);
  s.max = f.Number("max", 0.0);
  return s;
}

EpisodeStatus StatusFrom(const std::string& text, const std::string& source) {
  EpisodeStatus status;
  if (FromName(text, kEpisodeStatusNames, &status)) return status;
  throw InputError(source, "status", text, "not an episode status");
}

CollisionSource SourceFrom(const std::string& text, const std::string& source) {
  CollisionSource s;
  if (FromName(text, kCollisionSourceNames, &s)) return s;
  throw InputError(source, "collision_events[].source", text, "not a collision source");
}

json ParseLine(const std::string& line, const std::string& source) {
  try {
    return json::parse(line);
  } catch (const std::exception& e) {
    throw InputError(source, "<json>", "", e.what());
  }
}

}  // namespace

EpisodeRecord RecordFromLines(const std::string& episode_line, const std::string& timings_line,
                              const std::string& source) {
  const json ej = ParseLine(episode_line, source);
  const json tj = ParseLine(timings_line, source);
  const Fields e(ej, source);
  EpisodeRecord r;
  r.cell = e.Get<int>("cell");
  r.episode = e.Get<int>("episode");
  r.group = e.Get<std::string>("group");
  r.num_obstacles = e.Get<int>("num_obstacles");
  r.obstacles_placed = e.Get<int>("obstacles_placed");
  r.label = e.Get<std::string>("label");
  r.speed = e.Number("obstacle_speed", 0.0);
  r.speed_label = e.Get<std::string>("obstacle_speeds");
  r.scenario = e.Get<std::string>("scenario");
  EpisodeResult& x = r.result;
  const double inf = std::numeric_limits<double>::infinity();
  x.status = StatusFrom(e.Get<std::string>("status"), source);
  x.message = e.Get<std::string>("message");
  x.scenario = r.scenario;
  x.generator = e.Get<std::string>("generator");  // the generator's own name()
  x.local_planner = e.Get<std::string>("local_planner");
  x.seed = e.Get<std::uint64_t>("seed");
  x.success = e.Get<bool>("success");
  x.success_lt3 = e.Get<bool>("success_lt3");
  x.reached_goal = e.Get<bool>("reached_goal");
  x.collisions = e.Get<int>("collisions");
  x.wall_collisions = e.Get<int>("wall_collisions");
  x.obstacle_collisions = e.Get<int>("obstacle_collisions");
  x.time = e.Number("time", 0.0);
  x.time_to_goal = e.OptionalNumber("time_to_goal");
  x.path_length = e.Number("path_length", 0.0);
  x.min_clearance = e.Number("min_clearance", inf);
  x.min_wall_clearance = e.Number("min_wall_clearance", inf);
  x.min_obstacle_clearance = e.Number("min_obstacle_clearance", inf);
  x.final_distance_to_goal = e.Number("final_distance_to_goal", 0.0);
  x.subgoal_count = e.Get<int>("subgoal_count");
  x.global_replans = e.Get<int>("global_replans");
  x.mid_replans = e.Get<int>("mid_replans");
  x.generator_failures = e.Get<int>("generator_failures");
  x.generator_calls = e.Get<int>("generator_calls");
  x.local_calls = e.Get<int>("local_calls");
  x.physics_steps = e.Get<int>("physics_steps");
  for (const json& c : e.At("collision_events")) {
    const Fields f(c, source, "collision_events[].");
    CollisionEvent ev;
    ev.time = f.Number("time", 0.0);
    ev.position = Vec2(f.Number("x", 0.0), f.Number("y", 0.0));
    ev.source = SourceFrom(f.Get<std::string>("source"), source);
    ev.index = f.Get<int>("index");
    ev.distance = f.Number("distance", 0.0);
    x.collision_events.push_back(ev);
  }
  for (const json& s : e.At("stuck_events")) {
    const Fields f(s, source, "stuck_events[].");
    StuckEvent ev;
    ev.time = f.Number("time", 0.0);
    ev.position = Vec2(f.Number("x", 0.0), f.Number("y", 0.0));
    ev.distance_to_goal = f.Number("distance_to_goal", 0.0);
    ev.since_progress_s = f.Number("since_progress_s", 0.0);
    ev.reaction = f.Get<std::string>("reaction");
    x.stuck_events.push_back(ev);
  }
  x.max_still_s = e.Number("max_still_s", 0.0);
  x.frozen = e.Get<bool>("frozen");
  x.wall_clock_caps = e.Get<int>("wall_clock_caps");
  const json& fallbacks = e.At("fallbacks");
  if (!fallbacks.is_object()) {
    throw InputError(source, "fallbacks", fallbacks.dump().substr(0, 80), "an object {kind: count}");
  }
  for (const auto& item : fallbacks.items()) {
    if (!item.value().is_number_integer() || item.value().get<long long>() < 0 ||
        item.value().get<long long>() > std::numeric_limits<int>::max()) {
      throw InputError(source, "fallbacks." + item.key(), item.value().dump(), "a count >= 0");
    }
    x.fallbacks[item.key()] = item.value().get<int>();
  }
  for (const json& f : e.At("fallback_events")) {
    const Fields g(f, source, "fallback_events[].");
    x.fallback_events.push_back(
        FallbackEvent{g.Number("time", 0.0), g.Get<std::string>("kind"), g.Get<std::string>("reason")});
  }

  // The task's generator name (as in --generators) is on the timings line.
  const Fields t(tj, source);
  r.generator = t.Get<std::string>("generator");
  if (t.Get<int>("cell") != r.cell || t.Get<int>("episode") != r.episode) {
    throw InputError(source, "timings", timings_line.substr(0, 80), "belongs to another episode");
  }
  const Fields timings = t.Sub("timings");
  x.timings.global = SummaryFrom(timings.Sub("global"));
  x.timings.frontend = SummaryFrom(timings.Sub("frontend"));
  x.timings.backend = SummaryFrom(timings.Sub("backend"));
  x.timings.generator = SummaryFrom(timings.Sub("generator"));
  x.timings.local = SummaryFrom(timings.Sub("local"));
  x.timings.generator_reset_time_s = timings.Number("generator_reset_time_s", 0.0);
  x.timings.episode_wall_time_s = timings.Number("episode_wall_time_s", 0.0);
  x.timings.simulator_wall_time_s = timings.Number("simulator_wall_time_s", 0.0);
  r.episode_line = episode_line;
  r.timings_line = timings_line;
  return r;
}

// ---------------------------------------------------------------------------------------
// Record files
// ---------------------------------------------------------------------------------------

namespace {

constexpr const char* kRecordFormat = "stwp-record-1";

std::string Checksum(const std::string& episode_line, const std::string& timings_line) {
  return Hex64(Fnv1a64(episode_line + "\n" + timings_line + "\n"));
}

}  // namespace

std::string RecordFileText(const EpisodeRecord& record, const std::string& identity_hash) {
  const std::string e = EpisodeLine(record), t = TimingsLine(record);
  const json trailer{{"record", kRecordFormat}, {"identity", identity_hash}, {"checksum", Checksum(e, t)}};
  return e + "\n" + t + "\n" + trailer.dump() + "\n";
}

bool ReadRecordFile(const fs::path& path, const std::string& identity_hash, EpisodeRecord* record,
                    std::string* why) {
  bool ok = false;
  const std::string text = ReadWholeFile(path, &ok);
  if (!ok) {
    *why = "cannot be read";
    return false;
  }
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) {
      *why = "incomplete (no final newline)";
      return false;
    }
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  if (lines.size() != 3) {
    *why = "has " + std::to_string(lines.size()) + " lines, not 3";
    return false;
  }
  try {
    const json trailer = json::parse(lines[2]);
    if (trailer.value("record", "") != kRecordFormat) {
      *why = "no " + std::string(kRecordFormat) + " trailer";
      return false;
    }
    if (trailer.value("checksum", "") != Checksum(lines[0], lines[1])) {
      *why = "checksum does not match its contents";
      return false;
    }
    if (trailer.value("identity", "") != identity_hash) {
      *why = "written by a run of another configuration (identity " +
             trailer.value("identity", "?") + ", expected " + identity_hash + ")";
      return false;
    }
    *record = RecordFromLines(lines[0], lines[1], path.string());
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  if (path.filename().string() != RecordFileName({record->cell, record->episode, record->generator})) {
    *why = "holds cell " + std::to_string(record->cell) + " episode " +
           std::to_string(record->episode) + " " + record->generator + ", not what its name says";
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Configuration and manifest
// ---------------------------------------------------------------------------------------

json EffectiveConfigJson(const ExperimentConfig& c) {
  // Written from the table of named options (options.cpp) that --set and --config use.
  return NamedOptionsJson(c);
}

json RunSettingsJson(const ExperimentConfig& c) {
  return json{{"jobs", c.jobs},
              {"out", c.out},
              {"shard", std::to_string(c.shard_index) + "/" + std::to_string(c.shard_count)},
              {"traces_per_cell", c.traces_per_cell}};
}

ExperimentConfig ConfigFromJson(const json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source, "configuration", j.dump(), "must be an object");
  ExperimentConfig c;
  const OptionTable table(&c);
  std::size_t leaves = 0;
  for (const NamedOption& o : table.options()) {
    if (!o.identity && !o.retired) continue;
    const json* node = &j;
    std::size_t begin = 0;
    for (std::size_t dot; node && (dot = o.name.find('.', begin)) != std::string::npos;
         begin = dot + 1) {
      const std::string key = o.name.substr(begin, dot - begin);
      node = node->is_object() && node->contains(key) ? &node->at(key) : nullptr;
    }
    const std::string leaf = o.name.substr(begin);
    const bool present = node && node->is_object() && node->contains(leaf);
    if (!present && o.retired) continue;  // written by older builds only
    if (!present) throw InputError(source, "configuration." + o.name, "", "missing");
    const json& v = node->at(leaf);
    OptionValue value;
    std::string why = "not a value or a list of values";
    if (!ValueFromJson(v, &value) || !o.set(value, &why)) throw InputError(source, "configuration." + o.name, v.dump(), why);
    ++leaves;
  }
  // Every field of the manifest is an option of this build.
  std::size_t given = 0;
  std::function<void(const json&)> count = [&](const json& x) {
    for (const auto& item : x.items()) {
      if (item.value().is_object())
        count(item.value());
      else
        ++given;
    }
  };
  count(j);
  if (given != leaves) {
    throw InputError(
        source, "configuration", std::to_string(given) + " fields",
        "holds options this build does not know (it knows " + std::to_string(leaves) + ")");
  }
  return c;
}

json SweepJson(const ExperimentConfig& config, const std::vector<std::string>& cell_labels) {
  return json{{"cells", cell_labels},
              {"episodes_per_cell", config.episodes},
              {"generators", config.generators},
              {"tasks", cell_labels.size() * static_cast<std::size_t>(config.episodes) *
                            config.generators.size()}};
}

std::vector<TaskKey> SweepTasks(const json& sweep) {
  const Fields f(sweep, "manifest.json", "identity.sweep.");
  const std::size_t cells = f.At("cells").size();
  const int episodes = f.Get<int>("episodes_per_cell");
  const auto generators = f.Get<std::vector<std::string>>("generators");
  std::vector<TaskKey> tasks;
  for (std::size_t c = 0; c < cells; ++c)
    for (int e = 0; e < episodes; ++e)
      for (const std::string& g : generators) tasks.push_back({static_cast<int>(c), e, g});
  return tasks;
}

namespace {

/// The image a map_server YAML names (its `image:` line), relative to the YAML.
fs::path MapImage(const fs::path& yaml) {
  std::ifstream in(yaml);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t k = line.find("image:");
    if (k == std::string::npos || line.find_first_not_of(" \t") != k) continue;
    std::string v = line.substr(k + 6);
    v.erase(0, v.find_first_not_of(" \t\"'"));
    v.erase(v.find_last_not_of(" \t\r\"'") + 1);
    const fs::path image(v);
    return image.is_absolute() ? image : yaml.parent_path() / image;
  }
  return {};
}

void AddInput(json* inputs, const std::string& role, const fs::path& path) {
  inputs->push_back({{"role", role}, {"path", path.string()}, {"fnv1a64", HashFile(path)}});
}

json InputsJson(const ExperimentConfig& c) {
  json inputs = json::array();
  if (!c.suite.empty()) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(c.suite))
      if (entry.is_regular_file()) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) AddInput(&inputs, "suite", p);
  } else if (c.map != "builtin:office") {
    AddInput(&inputs, "map", c.map);
    const fs::path image = MapImage(c.map);
    if (!image.empty() && fs::exists(image)) AddInput(&inputs, "map_image", image);
  }
  for (const std::string& f : c.scenario_files) AddInput(&inputs, "scenario", f);
  if (!c.planners.cadrl_weights.empty() && c.local == "cadrl")
    AddInput(&inputs, "cadrl_weights", c.planners.cadrl_weights);
  return inputs;
}

}  // namespace

json RunIdentity(const ExperimentConfig& config, const std::vector<std::string>& cell_labels) {
  return json{{"stwp",
               {{"version", STWP_VERSION_STRING},
                {"git_describe", STWP_GIT_DESCRIBE},
                {"git_commit", STWP_GIT_COMMIT},
                {"git_dirty", STWP_GIT_DIRTY != 0}}},
              {"build", {{"compiler", STWP_COMPILER}, {"build_type", STWP_BUILD_TYPE}}},
              {"configuration", EffectiveConfigJson(config)},
              {"seeds", {{"master", config.seed},
                         {"derivation", "DeriveSeed(master, index, component): crowd / phase "
                                        "per (cell, episode), episode per episode"}}},
              {"inputs", InputsJson(config)},
              {"sweep", SweepJson(config, cell_labels)}};
}

std::string IdentityHash(const json& identity) { return Hex64(Fnv1a64(identity.dump())); }

std::string FirstDifference(const json& a, const json& b, const std::string& path) {
  const std::string here = path.empty() ? "<root>" : path;
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string sub = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return sub + ": " + it.value().dump() + " vs (absent)";
      const std::string d = FirstDifference(it.value(), b.at(it.key()), sub);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key()))
        return (path.empty() ? it.key() : path + "." + it.key()) + ": (absent) vs " + it.value().dump();
    }
    return "";
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = FirstDifference(a[i], b[i], path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a == b) return "";
  return here + ": " + a.dump() + " vs " + b.dump();
}

void ThrowOnDifference(const std::string& file, const std::string& prefix, const json& a,
                       const json& b, const std::string& reason) {
  const std::string diff = FirstDifference(a, b);
  if (diff.empty()) return;
  const std::size_t colon = diff.find(": ");
  const std::string where = diff.substr(0, colon);
  throw InputError(file, where == "<root>" ? prefix : prefix + "." + where, diff.substr(colon + 2),
                   "differs (" + reason + ")");
}

std::string NowIso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", &tm);
  return buf;
}

json MakeManifest(const json& identity, const ExperimentConfig& config) {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
  return json{{"format", "stwp-manifest-1"},
              {"identity", identity},
              {"identity_hash", IdentityHash(identity)},
              {"run", RunSettingsJson(config)},
              {"host", host},
              {"start_time", NowIso8601()},
              {"end_time", nullptr}};
}

json ReadManifest(const fs::path& dir) {
  const fs::path path = dir / "manifest.json";
  bool ok = false;
  const std::string text = ReadWholeFile(path, &ok);
  if (!ok) throw InputError(path.string(), "<file>", "", "missing: not a stwp-experiment output directory");
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(path.string(), "<json>", "", e.what());
  }
  if (!j.is_object() || j.value("format", "") != "stwp-manifest-1" || !j.contains("identity") ||
      !j["identity"].contains("sweep") || !j["identity"].contains("configuration")) {
    throw InputError(path.string(), "format", j.is_object() ? j.value("format", "") : "",
                     "not a stwp-manifest-1 with identity.configuration and identity.sweep");
  }
  return j;
}

// ---------------------------------------------------------------------------------------
// Loading and merging
// ---------------------------------------------------------------------------------------

std::map<TaskKey, EpisodeRecord> LoadRecords(const fs::path& dir, const std::string& identity_hash,
                                             int* invalid) {
  std::map<TaskKey, EpisodeRecord> out;
  const fs::path records = dir / "records";
  if (!fs::is_directory(records)) return out;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(records))
    if (entry.is_regular_file() && entry.path().extension() == ".jsonl") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& p : files) {
    EpisodeRecord r;
    std::string why;
    if (!ReadRecordFile(p, identity_hash, &r, &why)) {
      std::fprintf(stderr, "stwp-experiment: ignoring %s: %s\n", p.string().c_str(), why.c_str());
      if (invalid) ++*invalid;
      continue;
    }
    out[{r.cell, r.episode, r.generator}] = std::move(r);
  }
  return out;
}

ExperimentResult OrderedResult(const std::map<TaskKey, EpisodeRecord>& records,
                               const std::vector<TaskKey>& order) {
  ExperimentResult result;
  for (const TaskKey& k : order) {
    const auto it = records.find(k);
    if (it == records.end()) continue;
    result.records.push_back(it->second);
    result.wall_time_s += it->second.result.timings.episode_wall_time_s;
  }
  return result;
}

namespace {

std::string DescribeMissing(const std::vector<TaskKey>& missing, std::size_t expected) {
  std::ostringstream os;
  os << missing.size() << " of " << expected << " episodes missing (incomplete sweep), e.g.";
  for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 5); ++i)
    os << " " << RecordFileName(missing[i]);
  return os.str();
}

/// The tasks of `sweep` that belong to the shard of `config`.
std::vector<TaskKey> ShardTasks(const json& sweep, const ExperimentConfig& config) {
  std::vector<TaskKey> out;
  const int episodes = sweep.at("episodes_per_cell").get<int>();
  for (const TaskKey& k : SweepTasks(sweep)) {
    const std::size_t pair = static_cast<std::size_t>(k.cell) * episodes + k.episode;
    if (InShard(config, pair)) out.push_back(k);
  }
  return out;
}

}  // namespace

ExperimentResult ReportFromRecords(const ExperimentConfig& config) {
  const json manifest = ReadManifest(config.out);
  const std::vector<TaskKey> tasks = ShardTasks(manifest["identity"]["sweep"], config);
  const auto records = LoadRecords(config.out, manifest.value("identity_hash", ""));
  std::vector<TaskKey> missing;
  for (const TaskKey& k : tasks)
    if (!records.count(k)) missing.push_back(k);
  if (!missing.empty()) {
    throw std::runtime_error(config.out + ": " + DescribeMissing(missing, tasks.size()));
  }
  ExperimentResult result = OrderedResult(records, tasks);
  result.shard_tasks = tasks.size();
  result.sweep_tasks = SweepTasks(manifest["identity"]["sweep"]).size();
  return result;
}

bool MergeOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "MergeOptions::");
  if (dirs.empty()) return fail("dirs", "[]", "at least one run directory");
  if (out.empty()) return fail("out", "\"\"", "an output directory");
  for (const std::string& d : dirs) {
    if (fs::exists(out) && fs::exists(d) && fs::equivalent(out, d))
      return fail("out", out, "not one of the merged directories");
  }
  return true;
}

MergeResult MergeRuns(const MergeOptions& options) {
  ValidateOrThrow(options, "<flags>", "merge");
  MergeResult merged;
  json identity;
  std::string identity_hash, first_dir;
  std::map<TaskKey, EpisodeRecord> records;
  json shards = json::array();
  for (const std::string& dir : options.dirs) {
    const json manifest = ReadManifest(dir);
    if (first_dir.empty()) {
      identity = manifest["identity"];
      identity_hash = manifest.value("identity_hash", "");
      first_dir = dir;
      merged.config = ConfigFromJson(identity["configuration"], (fs::path(dir) / "manifest.json").string());
    } else {
      ThrowOnDifference((fs::path(dir) / "manifest.json").string(), "identity", identity,
                        manifest["identity"],
                        first_dir + " vs this: not the same run; refusing to merge");
    }
    shards.push_back({{"dir", dir}, {"run", manifest.value("run", json())},
                      {"host", manifest.value("host", "")},
                      {"start_time", manifest.value("start_time", json())},
                      {"end_time", manifest.value("end_time", json())}});
    for (auto& [key, r] : LoadRecords(dir, identity_hash)) {
      const auto it = records.find(key);
      if (it != records.end() && it->second.episode_line != r.episode_line) {
        throw InputError(dir, RecordFileName(key), "",
                         "the same episode with a different result than in another directory");
      }
      records[key] = std::move(r);
    }
  }
  const std::vector<TaskKey> tasks = SweepTasks(identity["sweep"]);
  merged.expected = tasks.size();
  for (const TaskKey& k : tasks)
    if (!records.count(k)) merged.missing.push_back(k);
  if (!merged.missing.empty()) {
    const std::string what = DescribeMissing(merged.missing, tasks.size());
    if (!options.allow_partial) throw std::runtime_error(what + "; --allow-partial writes the report anyway");
    std::fprintf(stderr, "stwp-experiment merge: %s; writing a partial report\n", what.c_str());
  }
  merged.result = OrderedResult(records, tasks);
  merged.result.sweep_tasks = tasks.size();
  merged.result.shard_tasks = tasks.size();
  merged.config.out = options.out;
  merged.config.traces_per_cell = 0;
  fs::create_directories(fs::path(options.out) / "records");
  for (const EpisodeRecord& r : merged.result.records) {
    WriteFileAtomically(fs::path(options.out) / "records" /
                            RecordFileName({r.cell, r.episode, r.generator}),
                        RecordFileText(r, identity_hash));
  }
  // The shards' trace pictures and overlays (drawn while they ran, over the episodes' maps).
  for (const std::string& dir : options.dirs) {
    for (const char* sub : {"traces", "overlays"}) {
      const fs::path from = fs::path(dir) / sub;
      if (!fs::is_directory(from)) continue;
      fs::create_directories(fs::path(options.out) / sub);
      for (const auto& entry : fs::directory_iterator(from)) {
        if (!entry.is_regular_file() ||
            entry.path().filename().string().find(".tmp-") != std::string::npos)
          continue;
        fs::copy_file(entry.path(), fs::path(options.out) / sub / entry.path().filename(),
                      fs::copy_options::overwrite_existing);
      }
    }
  }
  WriteReport(merged.config, merged.result);
  json manifest = MakeManifest(identity, merged.config);
  manifest["run"]["merged_from"] = shards;
  manifest["complete"] = merged.missing.empty();
  manifest["episodes"] = merged.result.records.size();
  manifest["end_time"] = NowIso8601();
  WriteFileAtomically(fs::path(options.out) / "manifest.json", manifest.dump(2) + "\n");
  return merged;
}

}  // namespace stwp::experiments
