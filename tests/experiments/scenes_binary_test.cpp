// Smoke test of the stwp-scenes binary: a tiny family, its layout on disk, the files read
// back by the loaders, the same bytes for the same seed, and a clear error for a bad kind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "files.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/sim/scenario.hpp"

namespace {

namespace fs = std::filesystem;

using stwp::testing::ReadFile;

int RunScenes(const std::string& args) {
  const std::string cmd = std::string(STWP_BINARY_DIR) + "/bin/stwp-scenes " + args;
  const int rc = std::system(cmd.c_str());
  return rc == -1 ? -1 : WEXITSTATUS(rc);
}

TEST(ScenesBinaryTest, WritesATinyFamilyThatLoadsBack) {
  const fs::path base = fs::temp_directory_path() / "stwp_scenes_binary_test";
  fs::remove_all(base);
  const fs::path a = base / "a", b = base / "b";
  const std::string flags = " --count 3 --seed 5 --kinds maze,office,campus > /dev/null";
  ASSERT_EQ(RunScenes("--out " + a.string() + flags), 0);
  ASSERT_EQ(RunScenes("--out " + b.string() + flags), 0);
  const nlohmann::json index = nlohmann::json::parse(ReadFile(a / "index.json"));
  ASSERT_EQ(index.at("scenes").size(), 3u);
  const char* kinds[] = {"maze", "office", "campus"};
  for (std::size_t i = 0; i < 3; ++i) {
    const nlohmann::json& e = index.at("scenes")[i];
    const std::string name = e.at("name");
    SCOPED_TRACE(name);
    EXPECT_EQ(e.at("kind"), kinds[i]);
    const stwp::OccupancyGrid map = stwp::LoadRosMap((a / e.at("map").get<std::string>()).string());
    const stwp::Scenario s = stwp::LoadScenario((a / e.at("scenario").get<std::string>()).string());
    EXPECT_EQ(s.name, name);
    EXPECT_NO_THROW(stwp::ValidateScenario(s, map));
    EXPECT_EQ(static_cast<int>(s.dynamic_obstacles.size()), e.at("obstacles").get<int>());
    EXPECT_TRUE(fs::exists(a / name / "scene.svg"));
    for (const char* f : {"map.yaml", "map.pgm", "scenario.json", "scene.svg"}) {
      EXPECT_EQ(ReadFile(a / name / f), ReadFile(b / name / f)) << f;
    }
  }
  EXPECT_EQ(ReadFile(a / "index.json"), ReadFile(b / "index.json"));
  EXPECT_EQ(
      RunScenes("--out " + (base / "bad").string() + " --count 1 --kinds office,moon 2> /dev/null"),
      2);
  fs::remove_all(base);
}

}  // namespace
