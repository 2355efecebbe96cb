// The main experiment's report: trace pictures are drawn over the map each episode ran on.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "experiment.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/svg.hpp"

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

TEST(MainExperimentTest, TracePicturesShowTheScenarioStaticObstacles) {
  const fs::path arena = fs::path(STWP_SHARED_DATA_DIR) / "arena";
  const fs::path map = arena / "map1" / "map.yaml";
  const fs::path scenario = arena / "scenarios" / "obstacle_map1_obs05.json";
  if (!fs::exists(map) || !fs::exists(scenario)) GTEST_SKIP() << "shared data absent at " << arena;

  ExperimentConfig config;
  config.map = map.string();
  config.scenario_files = {scenario.string()};
  config.generators = {"sub-wp"};
  config.local = "straight";
  config.episodes = 1;
  config.sim.time_limit = 5.0;  // a short trace is enough
  config.out = (fs::path(::testing::TempDir()) / "stwp_main_experiment_test").string();
  fs::remove_all(config.out);

  const ExperimentResult result = RunExperiment(config);
  ASSERT_EQ(result.records.size(), 1u);
  const EpisodeRecord& r = result.records.front();
  ASSERT_NE(r.map, nullptr);
  ASSERT_FALSE(r.result.trace.empty());
  // The record keeps the map the episode ran on: the base map plus the static obstacles.
  const OccupancyGrid base = LoadRosMap(map.string());
  EXPECT_GT(BlockedCells(r.map->raw), BlockedCells(base));

  WriteReport(config, result);
  const std::string written =
      ReadFile(fs::path(config.out) / "traces" / (r.scenario + "_" + r.generator + ".svg"));
  const std::string layer = MapLayer(written);
  ASSERT_FALSE(layer.empty()) << "no map layer in the trace picture";
  // Compared with == so that a failure does not print two whole map layers.
  EXPECT_TRUE(layer == MapLayer(RenderEpisodeSvg(r.result.trace, r.map->raw)))
      << "the picture's map is not the map the episode ran on";
  EXPECT_FALSE(layer == MapLayer(RenderEpisodeSvg(r.result.trace, base)))
      << "the picture shows the base map without the static obstacles";
  fs::remove_all(config.out);
}

}  // namespace
}  // namespace stwp::experiments
