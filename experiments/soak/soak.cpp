#include "soak.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <atomic>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "planners.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/sim/scene_family.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp::experiments {
namespace {

long ProcStatusKb(const std::string& key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.compare(0, key.size(), key) == 0 && line.size() > key.size() &&
        line[key.size()] == ':') {
      return std::atol(line.c_str() + key.size() + 1);
    }
  }
  return 0;
}

// The fault of episode `index`: a random kind for 1-3 s in the first half of the episode.
Fault RandomFault(std::mt19937_64& rng, double time_limit, int obstacles) {
  Fault f;
  const int kinds = obstacles > 0 ? kNumFaultKinds : kNumFaultKinds - 1;  // teleport is last
  f.kind = static_cast<FaultKind>(UniformIndex(rng, static_cast<std::uint64_t>(kinds)));
  f.from_s = std::round(UniformReal(rng, 0.0, 0.5 * time_limit) * 10.0) / 10.0;
  f.until_s = f.from_s + std::round(UniformReal(rng, 1.0, 3.0) * 10.0) / 10.0;
  if (f.kind == FaultKind::kObstacleTeleport) {
    f.obstacle = static_cast<int>(UniformIndex(rng, static_cast<std::uint64_t>(obstacles)));
    f.offset = Vec2(UniformReal(rng, -3.0, 3.0), UniformReal(rng, -3.0, 3.0));
  }
  return f;
}

SoakEpisode RunOne(const SoakOptions& o, int index, std::map<std::string, int>* fallbacks) {
  const Stopwatch watch;
  SoakEpisode e;
  e.index = index;
  std::mt19937_64 rng = MakeRng(o.seed, static_cast<std::uint64_t>(index), "soak");
  const SceneKind kind =
      static_cast<SceneKind>(UniformIndex(rng, static_cast<std::uint64_t>(kNumSceneKinds)));
  e.kind = ToString(kind);
  const std::size_t combos = o.arms.size() * o.locals.size();
  const std::size_t combo = static_cast<std::size_t>(index) % combos;
  e.arm = o.arms[combo % o.arms.size()];
  e.local = o.locals[combo / o.arms.size()];
  e.obstacles = o.min_obstacles + static_cast<int>(UniformIndex(
                                      rng, static_cast<std::uint64_t>(o.max_obstacles -
                                                                      o.min_obstacles + 1)));
  e.speed = UniformReal(rng, o.min_speed, o.max_speed);
  SceneFamilyOptions scene_options;
  scene_options.min_width = o.min_size;
  scene_options.max_width = o.max_size;
  scene_options.min_height = o.min_size;
  scene_options.max_height = o.max_size;
  scene_options.min_route = o.min_route;
  scene_options.max_route = o.max_route;
  scene_options.min_obstacles = scene_options.max_obstacles = e.obstacles;
  scene_options.min_speed = scene_options.max_speed = e.speed;
  SimOptions sim;
  sim.time_limit = o.time_limit;
  sim.catch_planner_exceptions = false;  // an exception is counted here, not hidden
  if (o.faults) {
    sim.faults.faults.push_back(RandomFault(rng, o.time_limit, e.obstacles));
    e.fault = sim.faults.faults.back().Describe();
  }
  try {
    GeneratedScene scene = GenerateScene(kind, DeriveSeed(o.seed, index, "soak_scene"),
                                         scene_options);
    if (!scene.ok()) {
      e.status = "no_layout";
      e.message = scene.message;
    } else {
      PlannerSettings settings;
      auto generator = MakeGenerator(e.arm, settings, EffectiveRobot(scene.scenario, sim));
      auto local = MakeLocalPlanner(e.local, settings);
      const auto map = BuildEpisodeMap(scene.grid, scene.scenario);
      const EpisodeResult r =
          RunEpisode(scene.scenario, map, generator.get(), local.get(), sim,
                     DeriveSeed(o.seed, index, "soak_episode"));
      e.status = ToString(r.status);
      e.message = r.message;
      e.time = r.time;
      e.wall_clock_caps = r.wall_clock_caps;
      for (const auto& [k, n] : r.fallbacks) {
        e.fallbacks += n;
        (*fallbacks)[k] += n;
      }
    }
  } catch (const std::exception& ex) {
    e.status = "exception";
    e.message = ex.what();
  }
  e.wall_time_s = watch.Seconds();
  return e;
}

}  // namespace

bool SoakOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "SoakOptions::");
  if (episodes < 1) return fail("episodes", episodes, ">= 1");
  if (jobs < 1) return fail("jobs", jobs, ">= 1");
  if (arms.empty()) return fail("arms", "empty", "at least one generator");
  if (locals.empty()) return fail("locals", "empty", "at least one local planner");
  if (min_obstacles < 0) return fail("min_obstacles", min_obstacles, ">= 0");
  if (max_obstacles < min_obstacles) {
    return fail("max_obstacles", max_obstacles, ">= min_obstacles = " + std::to_string(min_obstacles));
  }
  if (!IsPositive(min_speed)) return fail("min_speed", min_speed, "finite and > 0");
  if (!(std::isfinite(max_speed) && max_speed >= min_speed)) {
    return fail("max_speed", max_speed, ">= min_speed = " + FormatNumber(min_speed));
  }
  if (!(std::isfinite(min_size) && min_size >= 10.0)) return fail("min_size", min_size, ">= 10");
  if (!(std::isfinite(max_size) && max_size >= min_size && max_size <= 200.0)) {
    return fail("max_size", max_size, ">= min_size and <= 200");
  }
  if (!IsPositive(min_route)) return fail("min_route", min_route, "finite and > 0");
  if (!(std::isfinite(max_route) && max_route >= min_route)) {
    return fail("max_route", max_route, ">= min_route = " + FormatNumber(min_route));
  }
  if (!IsPositive(time_limit)) return fail("time_limit", time_limit, "finite and > 0");
  if (rss_every < 1) return fail("rss_every", rss_every, ">= 1");
  return true;
}

MemorySample SampleMemory(int episodes_done) {
  MemorySample m;
  m.episodes_done = episodes_done;
  m.vm_rss_kb = ProcStatusKb("VmRSS");
  m.vm_hwm_kb = ProcStatusKb("VmHWM");
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) == 0) m.ru_maxrss_kb = u.ru_maxrss;  // KiB on Linux
  return m;
}

SoakResult RunSoak(const SoakOptions& options, bool progress) {
  ValidateOrThrow(options, "<flags>", "soak options");
  {
    // Unknown names are bad input, before anything runs.
    const PlannerSettings settings;
    for (const std::string& a : options.arms) MakeGenerator(a, settings, RobotParams());
    for (const std::string& l : options.locals) MakeLocalPlanner(l, settings);
  }
  const Stopwatch watch;
  SoakResult result;
  result.episodes.resize(static_cast<std::size_t>(options.episodes));
  result.memory.push_back(SampleMemory(0));
  std::atomic<int> next{0};
  std::mutex mutex;
  int done = 0;
  const auto worker = [&]() {
    std::map<std::string, int> fallbacks;
    for (int i = next++; i < options.episodes; i = next++) {
      SoakEpisode e = RunOne(options, i, &fallbacks);
      const std::lock_guard<std::mutex> lock(mutex);
      result.episodes[static_cast<std::size_t>(i)] = std::move(e);
      ++done;
      if (done % options.rss_every == 0 || done == options.episodes) {
        result.memory.push_back(SampleMemory(done));
      }
      if (progress) {
        std::fprintf(stderr, "\r%d / %d episodes, %.0f s", done, options.episodes,
                     watch.Seconds());
      }
    }
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [k, n] : fallbacks) result.fallbacks[k] += n;
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < options.jobs; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (progress) std::fprintf(stderr, "\n");
  for (const SoakEpisode& e : result.episodes) {
    ++result.outcomes[e.status];
    if (e.status == "exception") ++result.exceptions;
    if (e.status.empty() || e.status == "running") ++result.without_outcome;
    if (e.status == "planner_error" || e.status == "invalid_command") ++result.planner_errors;
  }
  result.wall_time_s = watch.Seconds();
  return result;
}

std::string SoakJson(const SoakOptions& o, const SoakResult& r) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["format"] = "stwp-soak-1";
  j["options"] = {{"episodes", o.episodes},     {"seed", o.seed},
                  {"jobs", o.jobs},             {"arms", o.arms},
                  {"locals", o.locals},         {"min_obstacles", o.min_obstacles},
                  {"max_obstacles", o.max_obstacles}, {"min_speed", o.min_speed},
                  {"max_speed", o.max_speed},   {"min_size", o.min_size},
                  {"max_size", o.max_size},     {"min_route", o.min_route},
                  {"max_route", o.max_route},   {"time_limit", o.time_limit},
                  {"faults", o.faults},         {"rss_every", o.rss_every}};
  j["episodes"] = r.episodes.size();
  int with_outcome = 0;
  for (const SoakEpisode& e : r.episodes) with_outcome += e.status.empty() || e.status == "running" ? 0 : 1;
  j["with_outcome"] = with_outcome;
  j["exceptions"] = r.exceptions;
  j["planner_errors"] = r.planner_errors;
  j["ok"] = r.ok();
  j["outcomes"] = r.outcomes;
  j["fallbacks"] = r.fallbacks;
  ordered_json memory = ordered_json::array();
  long peak = 0;
  for (const MemorySample& m : r.memory) {
    memory.push_back({{"episodes_done", m.episodes_done},
                      {"vm_rss_kb", m.vm_rss_kb},
                      {"vm_hwm_kb", m.vm_hwm_kb},
                      {"ru_maxrss_kb", m.ru_maxrss_kb}});
    peak = std::max({peak, m.vm_hwm_kb, m.ru_maxrss_kb});
  }
  j["memory"] = memory;
  j["peak_rss_kb"] = peak;
  j["wall_time_s"] = r.wall_time_s;
  ordered_json episodes = ordered_json::array();
  for (const SoakEpisode& e : r.episodes) {
    ordered_json x;
    x["index"] = e.index;
    x["kind"] = e.kind;
    x["arm"] = e.arm;
    x["local"] = e.local;
    x["obstacles"] = e.obstacles;
    x["speed"] = e.speed;
    if (!e.fault.empty()) x["fault"] = e.fault;
    x["status"] = e.status;
    x["message"] = e.message;
    x["time"] = e.time;
    x["fallbacks"] = e.fallbacks;
    x["wall_clock_caps"] = e.wall_clock_caps;
    x["wall_time_s"] = e.wall_time_s;
    episodes.push_back(x);
  }
  j["episode_list"] = episodes;
  return j.dump(1);
}

}  // namespace stwp::experiments
