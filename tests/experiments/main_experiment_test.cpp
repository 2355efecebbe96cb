// The main experiment's report: trace pictures are drawn over the map each episode ran on.
#include <gtest/gtest.h>

#include "shared_data.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "experiment.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/sim/scenario.hpp"
#include "stwp/sim/svg.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The map layer of an episode picture (SvgWriter::Map draws it as one crisp-edged group).
std::string MapLayer(const std::string& svg) {
  const std::string open = "<g shape-rendering=\"crispEdges\">";
  const std::size_t begin = svg.find(open);
  if (begin == std::string::npos) return "";
  const std::size_t end = svg.find("</g>", begin);
  return svg.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

int BlockedCells(const OccupancyGrid& grid) {
  int n = 0;
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) n += grid.IsBlocked(x, y) ? 1 : 0;
  return n;
}

const fs::path kArena = fs::path(STWP_SHARED_DATA_DIR) / "arena";
const fs::path kMap1 = kArena / "map1" / "map.yaml";
const fs::path kScenario = kArena / "scenarios" / "obstacle_map1_obs05.json";

bool HaveArenaData() { return fs::exists(kMap1) && fs::exists(kScenario); }

// A short SUB-WP + straight-driver run of the map1 scenario file, `copies` times as separate
// files, writing into a fresh directory named `out` under the test temp dir.
ExperimentConfig ArenaConfig(int copies, int episodes, double time_limit, const std::string& out) {
  ExperimentConfig config;
  config.map = kMap1.string();
  config.scenario_files.assign(copies, kScenario.string());
  config.generators = {"sub-wp"};
  config.local = "straight";
  config.episodes = episodes;
  config.sim.time_limit = time_limit;
  config.out = (fs::path(::testing::TempDir()) / out).string();
  fs::remove_all(config.out);
  return config;
}

TEST(MainExperimentTest, TracePicturesShowTheScenarioStaticObstacles) {
  if (!HaveArenaData()) STWP_REQUIRE_SHARED_DATA(kArena);
  // A short trace is enough.
  const ExperimentConfig config = ArenaConfig(1, 1, 5.0, "stwp_main_experiment_test");

  const ExperimentResult result = RunExperiment(config);
  ASSERT_EQ(result.records.size(), 1u);
  const EpisodeRecord& r = result.records.front();
  ASSERT_NE(r.map, nullptr);
  ASSERT_FALSE(r.result.trace.empty());
  // The record keeps the map the episode ran on: the base map plus the static obstacles.
  const OccupancyGrid base = LoadRosMap(kMap1.string());
  EXPECT_GT(BlockedCells(r.map->raw), BlockedCells(base));

  WriteReport(config, result);
  EXPECT_EQ(TraceFileName(r), "obstacle_map1_obs05_c0_e0_sub-wp.svg");
  const std::string written = ReadFile(fs::path(config.out) / "traces" / TraceFileName(r));
  const std::string layer = MapLayer(written);
  ASSERT_FALSE(layer.empty()) << "no map layer in the trace picture";
  // Compared with == so that a failure does not print two whole map layers.
  EXPECT_TRUE(layer == MapLayer(RenderEpisodeSvg(r.result.trace, r.map->raw)))
      << "the picture's map is not the map the episode ran on";
  EXPECT_FALSE(layer == MapLayer(RenderEpisodeSvg(r.result.trace, base)))
      << "the picture shows the base map without the static obstacles";
  fs::remove_all(config.out);
}

TEST(MainExperimentTest, AdvanceAlongCycleIsATimeShiftOfTheMotion) {
  DynamicObstacle two;
  two.speed = 0.5;
  two.path = {Vec2(1.0, 2.0), Vec2(4.0, 6.0)};  // 5 m leg
  DynamicObstacle bent = two;
  bent.speed = 0.8;
  bent.path = {Vec2(0.0, 0.0), Vec2(2.0, 0.0), Vec2(2.0, 3.0), Vec2(-1.0, 3.0)};
  DynamicObstacle loop = bent;
  loop.mode = MotionMode::kLoop;
  for (const DynamicObstacle* o : {&two, &bent, &loop}) {
    const double cycle = o->CycleLength();
    for (double d : {0.0, 0.7, 2.0, 3.1, 7.25, -2.2, 2.5 * cycle}) {
      SCOPED_TRACE(::testing::Message() << ToString(o->mode) << " " << o->path.size()
                                        << " points, advanced " << d << " m");
      const DynamicObstacle shifted = AdvanceAlongCycle(*o, d);
      EXPECT_EQ(shifted.speed, o->speed);
      EXPECT_EQ(shifted.radius, o->radius);
      EXPECT_NEAR(shifted.CycleLength(), cycle, 1e-9);
      double lead = std::fmod(d, cycle);
      if (lead < 0.0) lead += cycle;
      for (double t = 0.0; t < 3.0 * cycle / o->speed; t += 0.37) {
        const Vec2 expected = o->PositionAt(t + lead / o->speed);
        EXPECT_LT((shifted.PositionAt(t) - expected).norm(), 1e-9) << "t = " << t;
      }
    }
  }
  DynamicObstacle once = bent;
  once.mode = MotionMode::kOnce;
  EXPECT_EQ(AdvanceAlongCycle(once, 1.0).path, once.path);
  EXPECT_EQ(AdvanceAlongCycle(once, 1.0).mode, MotionMode::kOnce);
}

TEST(MainExperimentTest, PhaseJitterIsSeededAndBounded) {
  const fs::path file =
      fs::path(STWP_SHARED_DATA_DIR) / "arena" / "scenarios" / "obstacle_map1_obs20.json";
  if (!fs::exists(file)) STWP_REQUIRE_SHARED_DATA(file);
  const Scenario s = LoadScenario(file.string());
  ASSERT_FALSE(s.dynamic_obstacles.empty());
  EXPECT_EQ(SerializeScenario(JitterPhases(s, 0.0, 1)), SerializeScenario(s));
  const Scenario a = JitterPhases(s, 2.0, 1), b = JitterPhases(s, 2.0, 1),
                 c = JitterPhases(s, 2.0, 2);
  EXPECT_EQ(SerializeScenario(a), SerializeScenario(b));
  EXPECT_NE(SerializeScenario(a), SerializeScenario(c));
  ValidateScenarioStructure(a);
  ASSERT_EQ(a.dynamic_obstacles.size(), s.dynamic_obstacles.size());
  for (std::size_t i = 0; i < s.dynamic_obstacles.size(); ++i) {
    const DynamicObstacle& o = s.dynamic_obstacles[i];
    const DynamicObstacle& j = a.dynamic_obstacles[i];
    // Same obstacle, same watchers; it starts at most speed x 2 s from where it did.
    EXPECT_EQ(j.name, o.name);
    EXPECT_EQ(j.triggers, o.triggers);
    EXPECT_LE((j.path[0] - o.path[0]).norm(), o.speed * 2.0 + 1e-9) << o.name;
  }
}

TEST(MainExperimentTest, FileScenarioEpisodesDifferAndTracesDoNotOverwriteEachOther) {
  if (!HaveArenaData()) STWP_REQUIRE_SHARED_DATA(kArena);
  // The same scene name twice.
  ExperimentConfig config = ArenaConfig(2, 2, 2.0, "stwp_main_experiment_jitter");
  config.traces_per_cell = 2;

  const ExperimentResult jittered = RunExperiment(config);
  ASSERT_EQ(jittered.records.size(), 4u);
  const auto first_obstacles = [](const EpisodeRecord& r) {
    std::vector<Vec2> xy;
    for (int i = 0; i < r.result.trace.num_obstacles(); ++i)
      xy.push_back(r.result.trace.ObstacleAt(0, i));
    return xy;
  };
  for (const EpisodeRecord& r : jittered.records) {
    EXPECT_EQ(r.obstacles_placed, 5);
    ASSERT_FALSE(r.result.trace.empty());
  }
  // Episodes 0 and 1 of a file start with the obstacles elsewhere.
  EXPECT_NE(first_obstacles(jittered.records[0]), first_obstacles(jittered.records[1]));
  WriteReport(config, jittered);
  std::set<std::string> names;
  for (const EpisodeRecord& r : jittered.records) {
    names.insert(TraceFileName(r));
    EXPECT_TRUE(fs::exists(fs::path(config.out) / "traces" / TraceFileName(r))) << TraceFileName(r);
  }
  EXPECT_EQ(names.size(), 4u);  // two files x two episodes, none overwritten

  // Without the jitter every episode runs the file as written: identical.
  config.phase_jitter = 0.0;
  const ExperimentResult plain = RunExperiment(config);
  ASSERT_EQ(plain.records.size(), 4u);
  EXPECT_EQ(first_obstacles(plain.records[0]), first_obstacles(plain.records[1]));
  EXPECT_EQ(plain.records[0].result.trace.robot_xy, plain.records[1].result.trace.robot_xy);
  fs::remove_all(config.out);
}

}  // namespace
}  // namespace stwp::experiments
