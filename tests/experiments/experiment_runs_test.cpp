// What a run of the main experiment promises: the same flags and seed give byte-identical
// episode records whatever the machine's load; --speeds applies to scenario files; a suite
// directory runs every scene on its own map with one table per kind; both success rules and
// the goal-only arm are reported.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "experiment.hpp"
#include "experiment_files.hpp"
#include "rooms.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/sim/office_map.hpp"
#include "stwp/sim/scenario.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;

using testing::FreshDir;
using testing::ReadFile;

/// Keeps every core busy while alive.
class BusyCores {
 public:
  BusyCores() {
    const unsigned n = std::max(2u, 2 * std::thread::hardware_concurrency());
    for (unsigned i = 0; i < n; ++i) {
      threads_.emplace_back([this]() {
        volatile double x = 1.0;
        while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
      });
    }
  }
  ~BusyCores() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST(ExperimentRuns, SameSeedSameEpisodesUnderLoad) {
  ExperimentConfig config;
  config.obstacles = {6};
  config.speeds = {0.5};
  config.episodes = 1;
  config.jobs = 2;
  config.traces_per_cell = 0;
  config.sim.time_limit = 25.0;
  // The work budgets (expansions, iterations) decide; the wall-clock caps are safety nets for
  // a machine that is far slower than expected. A sanitizer build with every core busy is
  // such a machine (a 0.5 s front-end cap fired there), so the caps are raised here: what
  // this test shows is that nothing but a cap depends on the clock.
  config.planners.sub_wp.planning_budget_s = 120.0;
  config.planners.sh_wp.planning_budget_s = 120.0;
  config.planners.st_wp.global_budget_s = 120.0;
  config.planners.st_wp.frontend_budget_s = 120.0;
  config.planners.st_wp.backend_budget_s = 120.0;
  ASSERT_EQ(config.generators.size(), 4u) << "goal-only is one of the default arms";
  config.out = FreshDir("stwp_runs_idle").string();
  const ExperimentResult idle = RunExperiment(config);
  WriteReport(config, idle);
  const std::string idle_records = ReadFile(fs::path(config.out) / "episodes.jsonl");

  config.out = FreshDir("stwp_runs_loaded").string();
  ExperimentResult loaded;
  {
    const BusyCores busy;
    loaded = RunExperiment(config);
  }
  WriteReport(config, loaded);
  const std::string loaded_records = ReadFile(fs::path(config.out) / "episodes.jsonl");
  ASSERT_FALSE(idle_records.empty());
  EXPECT_EQ(std::count(idle_records.begin(), idle_records.end(), '\n'), 4);
  EXPECT_TRUE(idle_records == loaded_records) << "episodes.jsonl differs under load";
  for (const EpisodeRecord& r : loaded.records) EXPECT_EQ(r.result.wall_clock_caps, 0);
  // Timings go to their own file, line for line.
  const std::string timings = ReadFile(fs::path(config.out) / "timings.jsonl");
  EXPECT_EQ(std::count(timings.begin(), timings.end(), '\n'), 4);
  EXPECT_EQ(idle_records.find("episode_wall_time_s"), std::string::npos);

  // The summary carries both success rules, per arm, and the options the run used only.
  const nlohmann::json summary =
      nlohmann::json::parse(ReadFile(fs::path(config.out) / "summary.json"));
  ASSERT_EQ(summary["rows"].size(), 4u);
  for (const auto& row : summary["rows"]) {
    EXPECT_TRUE(row.contains("success_rate"));
    EXPECT_TRUE(row.contains("success_rate_lt3"));
    EXPECT_GE(row["success_rate_lt3"].get<double>(), row["success_rate"].get<double>());
    EXPECT_TRUE(row.contains("frozen_timeouts"));
  }
  EXPECT_EQ(summary["rows"][3]["generator"], "goal-only");
  EXPECT_TRUE(summary["config"].contains("trigger_range"));
  EXPECT_FALSE(summary["config"].contains("phase_jitter")) << "unused for generated crowds";
  const std::string md = ReadFile(fs::path(config.out) / "summary.md");
  EXPECT_NE(md.find("success (< 3 coll.)"), std::string::npos);
  EXPECT_NE(md.find("goal-only"), std::string::npos);
}

Scenario OfficeScene(const std::vector<double>& speeds) {
  Scenario s;
  s.name = "office_file";
  s.start = OfficeStart();
  s.goal = OfficeGoal();
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    DynamicObstacle o;
    o.name = "dyn_" + std::to_string(i);
    o.speed = speeds[i];
    o.path = {OfficeStart() + Vec2(1.0 + i, 0.5), OfficeStart() + Vec2(1.0 + i, 1.5)};
    s.dynamic_obstacles.push_back(o);
  }
  return s;
}

TEST(ExperimentRuns, SpeedsApplyToEveryObstacleOfAScenarioFile) {
  const fs::path dir = FreshDir("stwp_runs_speeds");
  const fs::path file = dir / "two.json";
  SaveScenario(OfficeScene({0.3, 0.6}), file.string());
  ExperimentConfig config;
  config.scenario_files = {file.string()};
  config.generators = {"goal-only"};
  config.local = "straight";
  config.episodes = 1;
  config.traces_per_cell = 0;
  config.phase_jitter = 0.0;
  config.sim.time_limit = 1.0;
  config.out = (dir / "out").string();
  // As in the file: one cell, the speeds as they are.
  ExperimentResult as_is = RunExperiment(config);
  ASSERT_EQ(as_is.records.size(), 1u);
  EXPECT_EQ(as_is.records[0].speed_label, "0.3-0.6");
  EXPECT_NEAR(as_is.records[0].speed, 0.45, 1e-12);
  // --speeds 0.5,1: one cell per speed, every obstacle at it.
  config.scenario_speeds = {0.5, 1.0};
  ExperimentResult swept = RunExperiment(config);
  ASSERT_EQ(swept.records.size(), 2u);
  EXPECT_EQ(swept.records[0].speed_label, "0.5");
  EXPECT_EQ(swept.records[1].speed_label, "1");
  EXPECT_EQ(swept.records[0].label, "two_v0.5");
  EXPECT_EQ(swept.records[1].label, "two_v1");
  EXPECT_EQ(swept.records[0].group, "office");
  config.scenario_speeds = {0.0};
  EXPECT_THROW(RunExperiment(config), InputError);
}

/// A w x h m room with a border wall, at 0.1 m; `split` adds a wall with no door at x = w/2.
OccupancyGrid SmallRoom(double w, double h, bool split) {
  OccupancyGrid g = stwp::testing::WalledRoom(w, h, 0.1);
  if (split)
    for (int y = 0; y < g.height(); ++y) g.set(g.width() / 2, y, Cell::kOccupied);
  return g;
}

void WriteScene(const fs::path& dir, const OccupancyGrid& grid, const Vec2& start,
                const Vec2& goal) {
  fs::create_directories(dir);
  SaveRosMap(grid, (dir / "map.yaml").string());
  Scenario s;
  s.name = dir.filename().string();
  s.start = start;
  s.goal = goal;
  SaveScenario(s, (dir / "scenario.json").string());
}

TEST(ExperimentRuns, ASuiteRunsEverySceneOnItsOwnMapWithATablePerKind) {
  const fs::path suite = FreshDir("stwp_runs_suite");
  WriteScene(suite / "a_room", SmallRoom(8, 6, false), Vec2(1.5, 3.0), Vec2(6.5, 3.0));
  WriteScene(suite / "b_hall", SmallRoom(12, 5, false), Vec2(1.5, 2.5), Vec2(10.0, 2.5));
  WriteScene(suite / "c_closed", SmallRoom(8, 6, true), Vec2(1.5, 3.0), Vec2(6.5, 3.0));
  std::ofstream(suite / "index.json")
      << R"({"scenes": [{"name": "a_room", "kind": "office"}, {"name": "b_hall", "kind": "field"},
                       {"name": "c_closed", "kind": "office"}]})";
  ExperimentConfig config;
  config.suite = suite.string();
  config.generators = {"goal-only", "sh-wp"};
  config.local = "straight";
  config.episodes = 1;
  config.traces_per_cell = 0;
  config.sim.time_limit = 30.0;
  config.out = (suite / "out").string();
  const ExperimentResult result = RunExperiment(config);
  ASSERT_EQ(result.records.size(), 6u);
  for (const EpisodeRecord& r : result.records) {
    if (r.label == "c_closed") {
      EXPECT_EQ(r.result.status, EpisodeStatus::kUnreachable) << r.result.message;
      EXPECT_EQ(r.result.time, 0.0);
    } else {
      EXPECT_TRUE(r.result.success) << r.label << " " << r.generator << ": " << r.result.message;
    }
    EXPECT_EQ(r.group, r.label == "b_hall" ? "field" : "office");
    EXPECT_EQ(r.map->raw.resolution(), 0.1) << "each scene runs on its own map";
  }
  WriteReport(config, result);
  const std::string md = ReadFile(fs::path(config.out) / "summary.md");
  EXPECT_NE(md.find("### office"), std::string::npos) << md;
  EXPECT_NE(md.find("### field"), std::string::npos) << md;
  EXPECT_NE(md.find("### all kinds"), std::string::npos) << md;
  const nlohmann::json summary =
      nlohmann::json::parse(ReadFile(fs::path(config.out) / "summary.json"));
  EXPECT_EQ(summary["overall"].size(), 2u);
  EXPECT_EQ(summary["groups"].size(), 4u);  // two kinds x two arms
  // A suite and scenario files together, or a directory without scenes, are input errors.
  config.scenario_files = {"x.json"};
  EXPECT_THROW(RunExperiment(config), InputError);
  config.scenario_files.clear();
  config.suite = (suite / "a_room").string();
  EXPECT_THROW(RunExperiment(config), InputError);
}

}  // namespace
}  // namespace stwp::experiments
