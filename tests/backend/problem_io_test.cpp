// Problem files: every malformed field is reported with file, field and value; a saved
// problem loads back identically; stwp-refine exits non-zero with that message.
#include "stwp/backend/problem_io.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenes.hpp"
#include "stwp/backend/initial_path.hpp"
#include "stwp/backend/problem_generator.hpp"
#include "stwp/core/map_io.hpp"

namespace stwp::backend {
namespace {

namespace fs = std::filesystem;

// Equal sizes and equal values (Eigen's == requires equal sizes: with assertions on it aborts
// instead of answering false).
bool SameMatrix(const Eigen::Matrix2Xd& a, const Eigen::Matrix2Xd& b) {
  return a.cols() == b.cols() && a == b;
}

class ProblemFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("stwp_backend_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "maps");
    SaveRosMap(testing::MakeRoom(6.0, 4.0, {{Vec2(2.5, 1.5), Vec2(3.5, 2.5)}})->raw,
               (dir_ / "maps" / "room.yaml").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // A valid problem with `field` replaced by `value` (raw JSON), or removed when empty.
  std::string Problem(const std::string& field = "", const std::string& value = "") {
    // A feasible problem: a rest-to-rest line below the box, an obstacle far off.
    const UniformBspline line = RestToRestLine(Vec2(1.0, 0.9), Vec2(5.0, 0.9), 0.4, 0.8);
    std::ostringstream cps;
    cps.precision(17);
    cps << "[";
    for (int j = 0; j < line.num_control_points(); ++j) {
      cps << (j ? ", [" : "[") << line.control_points()(0, j) << ", " << line.control_points()(1, j)
          << "]";
    }
    cps << "]";
    std::ostringstream ts;
    ts.precision(17);
    ts << line.ts();
    std::map<std::string, std::string> f = {
        {"map", "\"maps/room.yaml\""},
        {"ts", ts.str()},
        {"control_points", cps.str()},
        {"obstacles", "[{\"p\": [5.3, 3.3], \"v\": [0, -0.05], \"r\": 0.3}]"},
        {"limits", "{\"v_max\": 1.0, \"a_max\": 1.0}"},
        {"clearance", "0.5"}};
    if (!field.empty()) {
      if (value.empty()) {
        f.erase(field);
      } else {
        f[field] = value;
      }
    }
    std::string out = "{";
    for (const auto& [k, v] : f) out += (out.size() > 1 ? ", \"" : "\"") + k + "\": " + v;
    return out + "}";
  }
  void ExpectError(const std::string& text, const std::string& field, const std::string& value) {
    const std::string path = Write("bad.json", text);
    StaticMapCache cache;
    try {
      LoadRefineProblem(path, &cache);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
};

TEST_F(ProblemFiles, ValidFileLoadsWithTheMapRelativeToIt) {
  StaticMapCache cache;
  const LoadedProblem p = LoadRefineProblem(Write("ok.json", Problem()), &cache);
  const UniformBspline line = RestToRestLine(Vec2(1.0, 0.9), Vec2(5.0, 0.9), 0.4, 0.8);
  EXPECT_EQ(p.problem.initial.num_control_points(), line.num_control_points());
  EXPECT_DOUBLE_EQ(p.problem.initial.ts(), line.ts());
  EXPECT_TRUE(p.problem.initial.control_points().isApprox(line.control_points(), 1e-14));
  ASSERT_EQ(p.problem.obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(p.problem.obstacles[0].velocity.y(), -0.05);
  EXPECT_DOUBLE_EQ(p.problem.map->robot_radius, 0.3);
  std::string error;
  EXPECT_TRUE(p.problem.IsValid(&error)) << error;
  // The same map is loaded once.
  const LoadedProblem q = LoadRefineProblem(Write("ok2.json", Problem()), &cache);
  EXPECT_EQ(p.problem.map.get(), q.problem.map.get());
  // An absolute map path works too.
  const std::string abs = "\"" + (dir_ / "maps" / "room.yaml").string() + "\"";
  EXPECT_NO_THROW(LoadRefineProblem(Write("abs.json", Problem("map", abs)), &cache));
  // Optional fields default.
  const LoadedProblem d =
      LoadRefineProblem(Write("min.json",
                              "{\"map\": \"maps/room.yaml\", \"ts\": 0.4, \"control_points\": "
                              "[[1,2],[2,2],[3,2],[4,2]]}"),
                        &cache);
  EXPECT_TRUE(d.problem.obstacles.empty());
  EXPECT_DOUBLE_EQ(d.problem.clearance, 0.5);
  EXPECT_DOUBLE_EQ(d.problem.limits.v_max, 1.0);
}

TEST_F(ProblemFiles, BadFieldsNameFileFieldAndValue) {
  ExpectError("{not json", "<json>", "malformed");
  ExpectError("[1, 2]", "<root>", "[1,2]");
  ExpectError(Problem("map", ""), "map", "missing");
  ExpectError(Problem("map", "\"maps/none.yaml\""), "map", "maps/none.yaml");
  ExpectError(Problem("map", "3"), "map", "3");
  ExpectError(Problem("ts", ""), "ts", "missing");
  ExpectError(Problem("ts", "-0.1"), "ts", "-0.1");
  ExpectError(Problem("ts", "\"fast\""), "ts", "fast");
  ExpectError(Problem("control_points", "[[1,2],[2,2],[3,2]]"), "control_points", "3 points");
  ExpectError(Problem("control_points", "[[1,2],[2,2],[3,2],[4]]"), "control_points[3]", "[4]");
  ExpectError(Problem("control_points", "[[1,2],[2,2],[3,\"x\"],[4,2]]"), "control_points[2][1]",
              "x");
  ExpectError(Problem("control_points", "{\"a\": 1}"), "control_points", "{");
  ExpectError(Problem("obstacles", "[{\"v\": [0, 0]}]"), "obstacles[0].p", "missing");
  ExpectError(Problem("obstacles", "[{\"p\": [1, 1], \"r\": 0}]"), "obstacles[0].r", "0");
  ExpectError(Problem("obstacles", "[{\"p\": [1, 1], \"v\": [1]}]"), "obstacles[0].v", "[1]");
  ExpectError(Problem("obstacles", "3"), "obstacles", "3");
  ExpectError(Problem("limits", "{\"v_max\": 0}"), "limits.v_max", "0");
  ExpectError(Problem("limits", "{\"a_max\": -2}"), "limits.a_max", "-2");
  ExpectError(Problem("clearance", "0"), "clearance", "0");
  ExpectError(Problem("clearance", "1e999"), "<json>", "malformed");
  // Deep nesting is rejected while parsing (200 000 brackets used to crash the reader: the
  // message's json::dump recursed past the end of the stack).
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  ExpectError(Problem("ts", deep), "<json>", "nested too deeply (max 64)");
  ExpectError(Problem("ts", "[[[[[[[[[[1]]]]]]]]]]"), "ts", "[[[[[[[[[[1]]]]]]]]]]");
  StaticMapCache cache;
  EXPECT_THROW(LoadRefineProblem((dir_ / "missing.json").string(), &cache), InputError);
}

TEST_F(ProblemFiles, SaveThenLoadGivesTheSameProblem) {
  StaticMapCache cache;
  const auto map = cache.Get((dir_ / "maps" / "room.yaml").string(), 0.3);
  LineProblemOptions o;
  o.min_length = 2.5;
  o.max_length = 3.5;
  o.obstacles = 2;
  const RefineProblem p = GenerateLineProblem(map, o, 3, 0);
  const std::string path = (dir_ / "saved.json").string();
  SaveRefineProblem(p, "maps/room.yaml", path, {{"note", "test"}});
  const LoadedProblem q = LoadRefineProblem(path, &cache);
  EXPECT_TRUE(SameMatrix(q.problem.initial.control_points(), p.initial.control_points()));
  EXPECT_EQ(q.problem.initial.ts(), p.initial.ts());
  ASSERT_EQ(q.problem.obstacles.size(), p.obstacles.size());
  for (size_t i = 0; i < p.obstacles.size(); ++i) {
    EXPECT_TRUE(q.problem.obstacles[i].position == p.obstacles[i].position);
    EXPECT_TRUE(q.problem.obstacles[i].velocity == p.obstacles[i].velocity);
  }
  EXPECT_EQ(q.problem.map.get(), map.get());
}

TEST(ProblemGenerator, SameSeedSameProblemAndTheLineHitsAnObstacle) {
  auto map = testing::MakeRoom(12.0, 8.0, {{Vec2(5.0, 2.0), Vec2(7.0, 6.0)}});
  LineProblemOptions o;
  o.obstacles = 3;
  for (int i = 0; i < 5; ++i) {
    const RefineProblem a = GenerateLineProblem(map, o, 11, i);
    const RefineProblem b = GenerateLineProblem(map, o, 11, i);
    EXPECT_TRUE(SameMatrix(a.initial.control_points(), b.initial.control_points()));
    const Vec2 s = a.initial.Evaluate(0.0), g = a.initial.Evaluate(a.initial.duration());
    EXPECT_GE((g - s).norm(), o.min_length - 1e-6);
    EXPECT_LE((g - s).norm(), o.max_length + 1e-6);
    EXPECT_TRUE(map->IsFree(s, o.end_clearance) && map->IsFree(g, o.end_clearance));
    bool hits = false;
    for (double u = 0.0; u <= 1.0; u += 0.005)
      hits |= map->inflated.IsBlockedWorld(s + u * (g - s));
    EXPECT_TRUE(hits);
    EXPECT_EQ(a.obstacles.size(), 3u);
  }
  EXPECT_FALSE(SameMatrix(GenerateLineProblem(map, o, 11, 0).initial.control_points(),
                          GenerateLineProblem(map, o, 12, 0).initial.control_points()));
}

TEST(ProblemGenerator, ControlPointSpacingSetsTheKnotSpan) {
  auto map = testing::MakeRoom(14.0, 8.0, {{Vec2(6.0, 2.0), Vec2(8.0, 6.0)}});
  for (bool rest_to_rest : {true, false}) {
    LineProblemOptions o;
    o.rest_to_rest = rest_to_rest;
    o.min_length = 5.0;
    o.max_length = 7.0;
    for (double spacing : {0.2, 0.4}) {
      o.control_point_spacing = spacing;
      const RefineProblem p = GenerateLineProblem(map, o, 5, 0);
      const Eigen::Matrix2Xd& q = p.initial.control_points();
      double length = 0.0;
      for (int j = 0; j + 1 < q.cols(); ++j) length += (q.col(j + 1) - q.col(j)).norm();
      const double mean = length / (q.cols() - 1);
      // Whole segments round the spacing down a little, and the fixed end points of a
      // rest-to-rest start add three short gaps at each end.
      EXPECT_LE(mean, spacing + 1e-9) << "rest_to_rest " << rest_to_rest;
      EXPECT_GE(mean, (rest_to_rest ? 0.6 : 0.85) * spacing) << "rest_to_rest " << rest_to_rest;
    }
    // Spacing 0: the knot span as given (up to whole segments).
    o.control_point_spacing = 0.0;
    o.ts = 0.3;
    const RefineProblem p = GenerateLineProblem(map, o, 5, 0);
    EXPECT_LE(p.initial.ts(), 0.3 + 1e-12);
    EXPECT_GT(p.initial.ts(), 0.25);
  }
  LineProblemOptions bad;
  bad.control_point_spacing = -0.1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("control_point_spacing"), std::string::npos) << error;
}

// The stwp-refine binary, when it has been built in this build tree.
std::string RefineBinary() { return std::string(STWP_BINARY_DIR) + "/bin/stwp-refine"; }

int RunRefine(const std::string& args, std::string* output) {
  const std::string out_file = (fs::temp_directory_path() / "stwp_refine_test_out.txt").string();
  const int rc = std::system((RefineBinary() + " " + args + " > " + out_file + " 2>&1").c_str());
  std::ifstream in(out_file);
  std::stringstream ss;
  ss << in.rdbuf();
  *output = ss.str();
  fs::remove(out_file);
  return rc;
}

TEST_F(ProblemFiles, StwpRefineRejectsBadInputAndSolvesGoodInput) {
  if (!fs::exists(RefineBinary())) GTEST_SKIP() << "stwp-refine not built at " << RefineBinary();
  std::string out;
  EXPECT_NE(RunRefine("--problem " + Write("bad.json", Problem("ts", "-1")), &out), 0);
  EXPECT_NE(out.find("ts"), std::string::npos) << out;
  EXPECT_NE(out.find("-1"), std::string::npos) << out;
  EXPECT_NE(RunRefine("--problem " + (dir_ / "none.json").string(), &out), 0);
  EXPECT_NE(RunRefine("--problem " + Write("ok.json", Problem()) + " --backend magic", &out), 0);
  EXPECT_NE(out.find("--backend"), std::string::npos) << out;
  EXPECT_NE(RunRefine("--problem " + Write("ok.json", Problem()) + " --solver magic", &out), 0);
  EXPECT_NE(out.find("--solver"), std::string::npos) << out;
  for (const char* backend : {"ceres", "ipopt"}) {
    EXPECT_EQ(RunRefine("--problem " + Write("ok.json", Problem()) + " --backend " + backend +
                            " --repeat 2",
                        &out),
              0)
        << out;
    EXPECT_NE(out.find("\"status\":\"success\""), std::string::npos) << out;
    EXPECT_NE(out.find("\"control_points\""), std::string::npos) << out;
  }
  // A directory with one bad file: every file gets a line, then the summary; exit non-zero.
  fs::create_directories(dir_ / "batch");
  std::ofstream((dir_ / "batch" / "a.json").string()) << Problem("map", "\"../maps/room.yaml\"");
  std::ofstream((dir_ / "batch" / "b.json").string()) << Problem("clearance", "-3");
  EXPECT_NE(RunRefine("--problem " + (dir_ / "batch").string() + " --no-points", &out), 0);
  EXPECT_NE(out.find("\"summary\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"errors\":1"), std::string::npos) << out;
  EXPECT_NE(out.find("clearance"), std::string::npos) << out;
}

}  // namespace
}  // namespace stwp::backend
