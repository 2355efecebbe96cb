#include "experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "records.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/sim/office_map.hpp"
#include "stwp/sim/scenario.hpp"

namespace stwp::experiments {

bool ExperimentConfig::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "ExperimentConfig::");
  if (generators.empty()) return fail("generators", "[]", "at least one");
  if (episodes < 1) return fail("episodes", episodes, ">= 1");
  if (jobs < 1) return fail("jobs", jobs, ">= 1");
  if (shard_count < 1) return fail("shard_count", shard_count, ">= 1");
  if (shard_index < 1 || shard_index > shard_count) {
    return fail("shard_index", shard_index, "in [1, shard_count = " + std::to_string(shard_count) + "]");
  }
  if (traces_per_cell < 0) return fail("traces_per_cell", traces_per_cell, ">= 0");
  if (!(door_keep_out >= 0.0) || !std::isfinite(door_keep_out)) {
    return fail("door_keep_out", door_keep_out, "finite and >= 0");
  }
  if (!(trigger_range >= 0.0) || !std::isfinite(trigger_range)) {
    return fail("trigger_range", trigger_range, "finite and >= 0");
  }
  if (!(phase_jitter >= 0.0) || !std::isfinite(phase_jitter)) {
    return fail("phase_jitter", phase_jitter, "finite and >= 0");
  }
  if (!suite.empty() && !scenario_files.empty()) {
    return fail("suite", suite, "not together with scenario_files");
  }
  for (double v : scenario_speeds)
    if (!IsPositive(v)) return fail("scenario_speeds", v, "> 0");
  if (scenario_files.empty() && suite.empty()) {
    if (obstacles.empty()) return fail("obstacles", "[]", "non-empty");
    if (speeds.empty()) return fail("speeds", "[]", "non-empty");
    for (int n : obstacles)
      if (n < 0) return fail("obstacles", n, ">= 0");
    for (double v : speeds)
      if (!IsPositive(v)) return fail("speeds", v, "> 0");
  }
  const std::vector<std::string> known = GeneratorNames(), locals = LocalPlannerNames();
  for (const std::string& g : generators)
    if (std::find(known.begin(), known.end(), g) == known.end())
      return fail("generators", g, "one of st-wp, sh-wp, sub-wp, goal-only");
  if (std::find(locals.begin(), locals.end(), local) == locals.end())
    return fail("local", local, "one of cadrl, orca, straight");
  return NestedValid(sim, "ExperimentConfig", "sim", error) &&
         NestedValid(planners, "ExperimentConfig", "planners", error);
}

namespace {

/// One scenario the generators are compared on, with the map it runs on.
struct Cell {
  int num_obstacles = 0;
  double speed = 0.0;
  std::string speed_label;
  std::string label;
  std::string group;
  std::shared_ptr<const StaticMap> map;
  /// The scenario of episode e (seeded by the cell's index and e only).
  std::function<Scenario(int e)> scenario;
};

OccupancyGrid LoadBaseMap(const std::string& map) {
  if (map == "builtin:office") return MakeOfficeMap();
  return LoadRosMap(map);
}

std::shared_ptr<const StaticMap> MapFor(const OccupancyGrid& base, const Scenario& scenario) {
  OccupancyGrid grid = base;
  ApplyStaticObstacles(scenario, &grid);
  return StaticMap::Build(std::move(grid), scenario.robot.radius);
}

/// "0.3", or "0.2-0.8" when the scene's obstacles move at different speeds; "-" without any.
void DescribeSpeeds(const Scenario& s, double* mean, std::string* label) {
  if (s.dynamic_obstacles.empty()) {
    *mean = 0.0;
    *label = "-";
    return;
  }
  double lo = s.dynamic_obstacles.front().speed, hi = lo, sum = 0.0;
  for (const DynamicObstacle& o : s.dynamic_obstacles) {
    lo = std::min(lo, o.speed);
    hi = std::max(hi, o.speed);
    sum += o.speed;
  }
  *mean = sum / static_cast<double>(s.dynamic_obstacles.size());
  *label = lo == hi ? FormatNumber(lo) : FormatNumber(lo) + "-" + FormatNumber(hi);
}

/// One scene to run: a scenario file on a base map, in a report group.
struct SceneSource {
  std::string file, label, group;
  std::shared_ptr<const OccupancyGrid> base;
};

/// The scenes of a suite directory: every sub-directory holding scenario.json and map.yaml,
/// in name order; the kind from index.json ("scenes": [{"name", "kind"}, ...]) when present.
std::vector<SceneSource> SuiteScenes(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InputError(dir, "--suite", dir, "not a directory");
  std::map<std::string, std::string> kinds;
  const fs::path index = fs::path(dir) / "index.json";
  if (fs::exists(index)) {
    std::ifstream in(index);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      throw InputError(index.string(), "<json>", "", e.what());
    }
    if (!j.contains("scenes") || !j["scenes"].is_array()) {
      throw InputError(index.string(), "scenes", "", "must be an array of {name, kind}");
    }
    for (const auto& e : j["scenes"]) {
      if (!e.is_object() || !e.contains("name") || !e["name"].is_string() ||
          !e.contains("kind") || !e["kind"].is_string()) {
        throw InputError(index.string(), "scenes[]", e.dump(), "needs string name and kind");
      }
      kinds[e["name"].get<std::string>()] = e["kind"].get<std::string>();
    }
  }
  std::vector<fs::path> subdirs;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory() && fs::exists(entry.path() / "scenario.json") &&
        fs::exists(entry.path() / "map.yaml")) {
      subdirs.push_back(entry.path());
    }
  }
  std::sort(subdirs.begin(), subdirs.end());
  if (subdirs.empty()) {
    throw InputError(dir, "--suite", dir, "no <scene>/scenario.json with <scene>/map.yaml in it");
  }
  std::vector<SceneSource> out;
  for (const fs::path& d : subdirs) {
    SceneSource src;
    src.file = (d / "scenario.json").string();
    src.label = d.filename().string();
    const auto kind = kinds.find(src.label);
    src.group = kind != kinds.end() ? kind->second : "scenes";
    src.base = std::make_shared<const OccupancyGrid>(LoadRosMap((d / "map.yaml").string()));
    out.push_back(std::move(src));
  }
  return out;
}

std::vector<Cell> FileCells(const ExperimentConfig& config, const std::vector<SceneSource>& scenes) {
  std::vector<Cell> cells;
  ScenarioLoadOptions load;
  load.strict = config.strict;
  for (const SceneSource& src : scenes) {
    const Scenario file = LoadScenario(src.file, 0, load);
    auto map = MapFor(*src.base, file);
    ValidateScenario(file, map->raw);
    std::vector<std::optional<double>> speeds;
    if (config.scenario_speeds.empty()) speeds.push_back(std::nullopt);
    for (double v : config.scenario_speeds) speeds.push_back(v);
    for (const std::optional<double>& v : speeds) {
      Scenario s = file;
      if (v) {
        for (DynamicObstacle& o : s.dynamic_obstacles) o.speed = *v;
      }
      Cell cell;
      cell.label = src.label + (v ? "_v" + FormatNumber(*v) : "");
      cell.group = src.group;
      cell.num_obstacles = static_cast<int>(s.dynamic_obstacles.size());
      DescribeSpeeds(s, &cell.speed, &cell.speed_label);
      cell.map = map;
      const std::uint64_t cell_index = cells.size(), seed = config.seed;
      const double jitter = config.phase_jitter;
      cell.scenario = [s, cell_index, seed, jitter](int e) {
        Scenario copy = JitterPhases(s, jitter, DeriveSeed(seed, cell_index * 100000u + e, "phase"));
        copy.seed = DeriveSeed(seed, static_cast<std::uint64_t>(e), "episode");
        return copy;
      };
      cells.push_back(std::move(cell));
    }
  }
  return cells;
}

std::vector<Cell> MakeCells(const ExperimentConfig& config, const OccupancyGrid& base) {
  if (!config.suite.empty()) return FileCells(config, SuiteScenes(config.suite));
  if (!config.scenario_files.empty()) {
    const auto shared_base = std::make_shared<const OccupancyGrid>(base);
    const std::string group =
        config.map == "builtin:office" ? "office" : std::filesystem::path(config.map).stem().string();
    std::vector<SceneSource> scenes;
    for (const std::string& file : config.scenario_files) {
      scenes.push_back({file, std::filesystem::path(file).stem().string(), group, shared_base});
    }
    return FileCells(config, scenes);
  }
  std::vector<Cell> cells;
  const auto shared_map = StaticMap::Build(base, RobotParams().radius);
  const Vec2 start = config.map == "builtin:office" ? OfficeStart() : Vec2::Zero();
  const Vec2 goal = config.map == "builtin:office" ? OfficeGoal() : Vec2::Zero();
  if (config.map != "builtin:office")
    throw InputError(config.map, "--scenario", "",
                     "a map other than builtin:office needs scenario files (start and goal)");
  // Only the doors the route goes through are kept clear (the route does not depend on the
  // crowd's size, speed or seed).
  CrowdOptions defaults;
  defaults.trigger_range = config.trigger_range;
  std::vector<Vec2> keep_out;
  if (config.door_keep_out > 0.0) {
    for (const OfficeDoor& door :
         DoorsOnRoute(OfficeDoors(), CrowdRoute(base, start, goal, defaults)))
      keep_out.push_back(door.center);
  }
  const auto shared_base = std::make_shared<const OccupancyGrid>(base);
  int cell_index = 0;
  for (int n : config.obstacles) {
    for (double v : config.speeds) {
      Cell cell;
      cell.num_obstacles = n;
      cell.speed = v;
      cell.speed_label = FormatNumber(v);
      cell.group = "office";
      cell.label = "office_n" + std::to_string(n) + "_v" + FormatNumber(v);
      cell.map = shared_map;
      CrowdOptions crowd = defaults;
      crowd.num_obstacles = n;
      crowd.speed = v;
      crowd.keep_out = keep_out;
      crowd.keep_out_radius = config.door_keep_out;
      const std::uint64_t seed = config.seed;
      cell.scenario = [crowd, seed, cell_index, shared_base, start, goal,
                       label = cell.label](int e) mutable {
        crowd.seed = DeriveSeed(seed, static_cast<std::uint64_t>(cell_index) * 100000u + e, "crowd");
        CrowdScenario generated = MakeCrowd(*shared_base, start, goal, crowd);
        if (generated.placed < generated.requested) {
          // Recorded per episode (obstacles_placed); said here so that it is not missed.
          std::fprintf(stderr, "stwp-experiment: %s episode %d: placed %d of %d obstacles (%s)\n",
                       label.c_str(), e, generated.placed, generated.requested,
                       generated.failures.front().c_str());
        }
        Scenario s = std::move(generated.scenario);
        s.name = label + "_e" + std::to_string(e);
        s.seed = DeriveSeed(seed, static_cast<std::uint64_t>(e), "episode");
        return s;
      };
      cells.push_back(std::move(cell));
      ++cell_index;
    }
  }
  return cells;
}

/// A record's cell fields for episode e of `cell` (number `index`) on `scenario`, without result.
EpisodeRecord CellRecord(const Cell& cell, int index, int e, const std::string& generator,
                         const Scenario& scenario) {
  EpisodeRecord r;
  r.cell = index;
  r.episode = e;
  r.generator = generator;
  r.num_obstacles = cell.num_obstacles;
  r.obstacles_placed = static_cast<int>(scenario.dynamic_obstacles.size());
  r.speed = cell.speed;
  r.speed_label = cell.speed_label;
  r.group = cell.group;
  r.scenario = scenario.name;
  r.label = cell.label;
  r.map = cell.map;
  return r;
}

std::vector<Cell> ConfiguredCells(const ExperimentConfig& config) {
  ValidateOrThrow(config, "<flags>", "config");
  const OccupancyGrid base = config.suite.empty() ? LoadBaseMap(config.map) : OccupancyGrid();
  return MakeCells(config, base);
}

}  // namespace

std::vector<std::string> SweepCellLabels(const ExperimentConfig& config) {
  std::vector<std::string> labels;
  for (const Cell& c : ConfiguredCells(config)) labels.push_back(c.label);
  return labels;
}

EpisodeRecord SweepEpisode(const ExperimentConfig& config, int cell, int episode,
                           const std::string& generator, Scenario* scenario) {
  MakeGenerator(generator, config.planners, RobotParams());  // throws for an unknown name
  const std::vector<Cell> cells = ConfiguredCells(config);
  if (cell < 0 || cell >= static_cast<int>(cells.size())) {
    throw InputError("<flags>", "cell", std::to_string(cell),
                     "the sweep has cells 0.." + std::to_string(cells.size() - 1));
  }
  if (episode < 0 || episode >= config.episodes) {
    throw InputError("<flags>", "episode", std::to_string(episode),
                     "the sweep has episodes 0.." + std::to_string(config.episodes - 1));
  }
  *scenario = cells[cell].scenario(episode);
  return CellRecord(cells[cell], cell, episode, generator, *scenario);
}

DynamicObstacle AdvanceAlongCycle(const DynamicObstacle& obstacle, double distance) {
  if (obstacle.mode == MotionMode::kOnce || obstacle.path.size() < 2 || !std::isfinite(distance))
    return obstacle;
  // The cycle as a closed polygon: yoyo p0..pn..p1 (closing back to p0), loop p0..pn.
  std::vector<Vec2> q = obstacle.path;
  if (obstacle.mode == MotionMode::kYoyo) {
    for (std::size_t i = obstacle.path.size() - 1; i-- > 1;) q.push_back(obstacle.path[i]);
  }
  const std::size_t m = q.size();
  double cycle = 0.0;
  for (std::size_t i = 0; i < m; ++i) cycle += (q[(i + 1) % m] - q[i]).norm();
  if (!(cycle > 0.0)) return obstacle;
  double d = std::fmod(distance, cycle);
  if (d < 0.0) d += cycle;
  // Segment q[k] -> q[k + 1] holding arc length d, and the point on it.
  std::size_t k = 0;
  Vec2 at = q[0];
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 a = q[i], b = q[(i + 1) % m];
    const double len = (b - a).norm();
    if (len <= 0.0) continue;
    if (d < len || i + 1 == m) {
      k = i;
      at = a + std::min(d, len) / len * (b - a);
      break;
    }
    d -= len;
  }
  DynamicObstacle out = obstacle;
  out.mode = MotionMode::kLoop;
  out.path = {at};
  for (std::size_t j = 1; j <= m; ++j) out.path.push_back(q[(k + j) % m]);
  // The loop closes from q[k] straight back to `at`, which lies on q[k] -> q[k + 1].
  return out;
}

Scenario JitterPhases(const Scenario& scenario, double max_seconds, std::uint64_t seed) {
  Scenario out = scenario;
  if (!(max_seconds > 0.0)) return out;
  for (std::size_t i = 0; i < out.dynamic_obstacles.size(); ++i) {
    std::mt19937_64 rng = MakeRng(seed, i, "phase_jitter");
    const double dt = UniformReal(rng, -max_seconds, max_seconds);
    DynamicObstacle& o = out.dynamic_obstacles[i];
    o = AdvanceAlongCycle(o, o.speed * dt);
  }
  return out;
}

std::string TraceFileName(const EpisodeRecord& record) {
  return record.label + "_c" + std::to_string(record.cell) + "_e" +
         std::to_string(record.episode) + "_" + record.generator + ".svg";
}

void ParseShard(const std::string& text, ExperimentConfig* config) {
  const std::size_t slash = text.find('/');
  auto whole = [](const std::string& part, long* value) {
    if (part.empty() || part.size() > 9 ||
        part.find_first_not_of("0123456789") != std::string::npos)
      return false;
    *value = std::stol(part);
    return true;
  };
  long k = 0, n = 0;
  if (slash == std::string::npos || !whole(text.substr(0, slash), &k) ||
      !whole(text.substr(slash + 1), &n) || n < 1 || k < 1 || k > n) {
    throw InputError("<flags>", "--shard", text, "must be K/N with whole numbers 1 <= K <= N");
  }
  config->shard_index = static_cast<int>(k);
  config->shard_count = static_cast<int>(n);
}

bool InShard(const ExperimentConfig& config, std::size_t pair) {
  return pair % static_cast<std::size_t>(config.shard_count) ==
         static_cast<std::size_t>(config.shard_index - 1);
}

ExperimentResult RunExperiment(const ExperimentConfig& config) {
  ValidateOrThrow(config, "<flags>", "config");
  // Fail early on unknown names, before any episode runs.
  for (const auto& g : config.generators) MakeGenerator(g, config.planners, RobotParams());
  MakeLocalPlanner(config.local, config.planners);

  const Stopwatch wall;
  const std::vector<Cell> cells = ConfiguredCells(config);
  std::vector<std::vector<Scenario>> scenarios(cells.size());
  for (std::size_t c = 0; c < cells.size(); ++c)
    for (int e = 0; e < config.episodes; ++e) scenarios[c].push_back(cells[c].scenario(e));

  struct Task {
    int cell, episode;
    std::string generator;
  };
  // The sweep's tasks in canonical order; the shard keeps whole (cell, episode) pairs.
  std::vector<Task> tasks;
  std::size_t pair = 0, sweep_tasks = 0;
  for (int c = 0; c < static_cast<int>(cells.size()); ++c)
    for (int e = 0; e < static_cast<int>(scenarios[c].size()); ++e, ++pair)
      for (const auto& g : config.generators) {
        ++sweep_tasks;
        if (InShard(config, pair)) tasks.push_back({c, e, g});
      }

  ExperimentResult result;
  result.sweep_tasks = sweep_tasks;
  result.shard_tasks = tasks.size();

  // Records: refuse a directory of another run, drop the temporaries a killed run left, and
  // skip the tasks whose record is complete.
  namespace fs = std::filesystem;
  const fs::path out(config.out), records_dir = out / "records";
  std::string identity_hash;
  nlohmann::json manifest;
  if (config.write_records) {
    std::vector<std::string> labels;
    for (const Cell& c : cells) labels.push_back(c.label);
    const nlohmann::json identity = RunIdentity(config, labels);
    identity_hash = IdentityHash(identity);
    const fs::path manifest_path = out / "manifest.json";
    if (fs::exists(manifest_path)) {
      const nlohmann::json old = ReadManifest(out);
      ThrowOnDifference(manifest_path.string(), "identity", old["identity"], identity,
                        "stored vs this run: refusing to resume into a run of another "
                        "configuration; use another --out");
      const nlohmann::json run = RunSettingsJson(config);
      ThrowOnDifference(manifest_path.string(), "run.shard", old["run"].value("shard", nlohmann::json()),
                        run["shard"], "stored vs this run: another shard's directory");
    } else if (fs::is_directory(records_dir) && !fs::is_empty(records_dir)) {
      throw InputError(records_dir.string(), "manifest.json", "",
                       "records without a manifest: cannot tell which run wrote them");
    }
    fs::create_directories(records_dir);
    for (const fs::path& dir : {out, records_dir, out / "traces"}) {
      if (!fs::is_directory(dir)) continue;
      for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().filename().string().find(".tmp-") != std::string::npos)
          fs::remove(entry.path());
      }
    }
    manifest = MakeManifest(identity, config);
    WriteFileAtomically(manifest_path, manifest.dump(2) + "\n");
    std::vector<Task> todo;
    for (const Task& t : tasks) {
      const fs::path path = records_dir / RecordFileName({t.cell, t.episode, t.generator});
      if (fs::exists(path)) {
        EpisodeRecord done;
        std::string why;
        if (ReadRecordFile(path, identity_hash, &done, &why)) {
          ++result.skipped;
          continue;
        }
        std::fprintf(stderr, "stwp-experiment: re-running %s: %s\n", path.string().c_str(),
                     why.c_str());
      }
      todo.push_back(t);
    }
    tasks = std::move(todo);
  }
  std::size_t to_run = tasks.size();
  if (config.max_episodes_this_run > 0)
    to_run = std::min(to_run, static_cast<std::size_t>(config.max_episodes_this_run));
  result.complete = to_run == tasks.size();

  result.records.resize(to_run);
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex, progress_mutex;
  std::string first_error;
  std::size_t finished = 0;
  const Stopwatch run_clock;
  auto report_progress = [&]() {
    if (!config.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++finished;
    const double elapsed = run_clock.Seconds();
    const double rate = elapsed > 0.0 ? static_cast<double>(finished) / elapsed : 0.0;
    const std::size_t done = result.skipped + finished;
    const double eta = rate > 0.0 ? static_cast<double>(result.shard_tasks - done) / rate : 0.0;
    std::fprintf(stderr, "\r%s", ProgressLine(done, result.shard_tasks, rate, eta).c_str());
    std::fflush(stderr);
  };
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= to_run) return;
      const Task& t = tasks[i];
      const Cell& cell = cells[t.cell];
      try {
        SimOptions sim = config.sim;
        sim.record_trace = t.episode < config.traces_per_cell;
        const Scenario& scenario = scenarios[t.cell][t.episode];
        auto generator =
            MakeGenerator(t.generator, config.planners, EffectiveRobot(scenario, sim));
        auto local = MakeLocalPlanner(config.local, config.planners);
        EpisodeRecord& r = result.records[i];
        r = CellRecord(cell, t.cell, t.episode, t.generator, scenario);
        r.result = RunEpisode(scenario, cell.map, generator.get(), local.get(), sim, scenario.seed);
        if (config.write_records) {
          // The trace first: a record on disk means everything of its episode is there.
          WriteTrace(config, r);
          WriteFileAtomically(records_dir / RecordFileName({t.cell, t.episode, t.generator}),
                              RecordFileText(r, identity_hash));
        }
        report_progress();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (first_error.empty()) first_error = e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < config.jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& th : threads) th.join();
  if (config.progress && finished > 0) std::fprintf(stderr, "\n");
  if (!first_error.empty()) throw std::runtime_error(first_error);
  result.wall_time_s = wall.Seconds();
  if (config.write_records) {
    manifest["end_time"] = NowIso8601();
    manifest["complete"] = result.complete;
    manifest["episodes"] = {{"in_shard", result.shard_tasks},
                            {"resumed", result.skipped},
                            {"run", result.records.size()}};
    manifest["wall_time_s"] = result.wall_time_s;
    WriteFileAtomically(out / "manifest.json", manifest.dump(2) + "\n");
  }
  return result;
}

std::string ProgressLine(std::size_t done, std::size_t total, double rate, double eta_seconds) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "stwp-experiment: %zu/%zu episodes, %.2f/s, ETA %.0f s   ",
                done, total, rate, eta_seconds);
  return buf;
}

}  // namespace stwp::experiments
