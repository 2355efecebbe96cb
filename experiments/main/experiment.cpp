#include "experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "stwp/core/budget.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/office_map.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/scenario.hpp"
#include "stwp/core/validation.hpp"

namespace stwp::experiments {

bool ExperimentConfig::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "ExperimentConfig::");
  if (generators.empty()) return fail("generators", "[]", "at least one");
  if (episodes < 1) return fail("episodes", episodes, ">= 1");
  if (jobs < 1) return fail("jobs", jobs, ">= 1");
  if (traces_per_cell < 0) return fail("traces_per_cell", traces_per_cell, ">= 0");
  if (scenario_files.empty()) {
    if (obstacles.empty()) return fail("obstacles", "[]", "non-empty");
    if (speeds.empty()) return fail("speeds", "[]", "non-empty");
    for (int n : obstacles)
      if (n < 0) return fail("obstacles", n, ">= 0");
    for (double v : speeds)
      if (!IsPositive(v)) return fail("speeds", v, "> 0");
  }
  std::string sim_error;
  if (!sim.IsValid(&sim_error)) {
    if (error) *error = "ExperimentConfig::sim: " + sim_error;
    return false;
  }
  return true;
}

namespace {

/// One scenario the generators are compared on, with the map it runs on.
struct Cell {
  int num_obstacles = 0;
  double speed = 0.0;
  std::vector<Scenario> scenarios;  ///< one per episode
  std::vector<std::shared_ptr<const StaticMap>> maps;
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

std::vector<Cell> MakeCells(const ExperimentConfig& config, const OccupancyGrid& base) {
  std::vector<Cell> cells;
  if (!config.scenario_files.empty()) {
    for (const std::string& file : config.scenario_files) {
      Scenario s = LoadScenario(file);
      Cell cell;
      cell.num_obstacles = static_cast<int>(s.dynamic_obstacles.size());
      cell.speed = s.dynamic_obstacles.empty() ? 0.0 : s.dynamic_obstacles.front().speed;
      auto map = MapFor(base, s);
      ValidateScenario(s, map->raw);
      for (int e = 0; e < config.episodes; ++e) {
        Scenario copy = s;
        copy.seed = DeriveSeed(config.seed, static_cast<std::uint64_t>(e), "episode");
        cell.scenarios.push_back(copy);
        cell.maps.push_back(map);
      }
      cells.push_back(std::move(cell));
    }
    return cells;
  }
  const auto shared_map = StaticMap::Build(base, RobotParams().radius);
  const Vec2 start = config.map == "builtin:office" ? OfficeStart() : Vec2::Zero();
  const Vec2 goal = config.map == "builtin:office" ? OfficeGoal() : Vec2::Zero();
  if (config.map != "builtin:office")
    throw InputError(config.map, "--scenario", "",
                     "a map other than builtin:office needs scenario files (start and goal)");
  int cell_index = 0;
  for (int n : config.obstacles) {
    for (double v : config.speeds) {
      Cell cell;
      cell.num_obstacles = n;
      cell.speed = v;
      for (int e = 0; e < config.episodes; ++e) {
        CrowdOptions crowd;
        crowd.num_obstacles = n;
        crowd.speed = v;
        if (config.door_keep_out > 0.0) {
          for (const OfficeDoor& door : OfficeDoors()) crowd.keep_out.push_back(door.center);
          crowd.keep_out_radius = config.door_keep_out;
        }
        crowd.seed = DeriveSeed(config.seed,
                                static_cast<std::uint64_t>(cell_index) * 100000u + e, "crowd");
        Scenario s = MakeCrowdScenario(base, start, goal, crowd);
        s.name = "office_n" + std::to_string(n) + "_v" + FormatNumber(v) + "_e" + std::to_string(e);
        s.seed = DeriveSeed(config.seed, static_cast<std::uint64_t>(e), "episode");
        cell.scenarios.push_back(std::move(s));
        cell.maps.push_back(shared_map);
      }
      cells.push_back(std::move(cell));
      ++cell_index;
    }
  }
  return cells;
}

}  // namespace

ExperimentResult RunExperiment(const ExperimentConfig& config) {
  ValidateOrThrow(config, "<flags>", "config");
  // Fail early on unknown names, before any episode runs.
  for (const auto& g : config.generators) MakeGenerator(g, config.planners);
  MakeLocalPlanner(config.local, config.planners);

  const Stopwatch wall;
  const OccupancyGrid base = LoadBaseMap(config.map);
  const std::vector<Cell> cells = MakeCells(config, base);

  struct Task {
    int cell, episode;
    std::string generator;
  };
  std::vector<Task> tasks;
  for (int c = 0; c < static_cast<int>(cells.size()); ++c)
    for (int e = 0; e < static_cast<int>(cells[c].scenarios.size()); ++e)
      for (const auto& g : config.generators) tasks.push_back({c, e, g});

  ExperimentResult result;
  result.records.resize(tasks.size());
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::string first_error;
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= tasks.size()) return;
      const Task& t = tasks[i];
      const Cell& cell = cells[t.cell];
      try {
        auto generator = MakeGenerator(t.generator, config.planners);
        auto local = MakeLocalPlanner(config.local, config.planners);
        SimOptions sim = config.sim;
        sim.record_trace = t.episode < config.traces_per_cell;
        EpisodeRecord& r = result.records[i];
        r.cell = t.cell;
        r.episode = t.episode;
        r.generator = t.generator;
        r.num_obstacles = cell.num_obstacles;
        r.speed = cell.speed;
        r.scenario = cell.scenarios[t.episode].name;
        r.map = cell.maps[t.episode];
        r.result = RunEpisode(cell.scenarios[t.episode], cell.maps[t.episode], generator.get(),
                              local.get(), sim, cell.scenarios[t.episode].seed);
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
  if (!first_error.empty()) throw std::runtime_error(first_error);
  result.wall_seconds = wall.Seconds();
  return result;
}

}  // namespace stwp::experiments
