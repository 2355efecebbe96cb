// Options by name (experiments/main/options.cpp): every option of the manifest can be set
// with --set and the manifest then shows the value (and nothing else changed); a config file
// equals the same --set's; unknown names and bad values fail naming them; the binary exits
// with 2 on them and applies defaults < config file < flags < --set.
#include "options.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "experiment_files.hpp"
#include "records.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::FreshDir;

/// The manifest's value of a dotted name.
const json& At(const json& j, const std::string& name) {
  const json* node = &j;
  std::size_t begin = 0;
  for (std::size_t dot; (dot = name.find('.', begin)) != std::string::npos; begin = dot + 1)
    node = &node->at(name.substr(begin, dot - begin));
  return node->at(name.substr(begin));
}

/// Every leaf name of a nested object.
void Leaves(const json& j, const std::string& prefix, std::vector<std::string>* out) {
  for (const auto& item : j.items()) {
    if (item.value().is_object()) {
      Leaves(item.value(), prefix + item.key() + ".", out);
    } else {
      out->push_back(prefix + item.key());
    }
  }
}

std::string Text(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// Values other than the default, with the JSON the manifest should then show, tried in
/// order until IsValid accepts one.
std::vector<std::pair<std::string, json>> Candidates(const NamedOption& o, const json& d) {
  std::vector<std::pair<std::string, json>> c;
  if (o.type == "bool") {
    c.push_back({d.get<bool>() ? "false" : "true", !d.get<bool>()});
  } else if (o.type == "double" || o.type == "double or null") {
    const double x = d.is_number() ? d.get<double>() : (d.is_null() ? 1.0 : 3.0);
    for (double y : {x * 1.5, x + 0.5, x * 0.5, x + 1.0, x - 0.5, 0.15, 0.75, 2.5})
      if (!(d.is_number() && y == x)) c.push_back({Text(y), y});
  } else if (o.type == "int" || o.type == "int64" || o.type == "uint64") {
    const long long x = d.get<long long>();
    for (long long y : {x + 1, x + 2, x * 2, x - 1, 1LL, 3LL})
      if (y != x && (o.type != "uint64" || y >= 0)) c.push_back({std::to_string(y), y});
  } else if (o.type == "bool or null") {
    c.push_back({"true", true});
    c.push_back({"false", false});
  } else if (o.type == "string") {
    for (const char* s : {"probe.yaml", "ipopt", "dense_qr", "orca", "eigen_sparse"})
      if (d != s) c.push_back({s, s});
  } else if (o.type.rfind("enum: ", 0) == 0) {
    std::stringstream names(o.type.substr(6));
    std::string n;
    while (std::getline(names, n, '|'))
      if (d != n) c.push_back({n, n});
  } else if (o.type == "list of double") {
    c.push_back({"0.7", json::array({0.7})});
    c.push_back({"0.5,1.5", json::array({0.5, 1.5})});
  } else if (o.type == "list of point (x:y)") {
    c.push_back({"1:0,-1:3.5", json::array({json::array({1.0, 0.0}), json::array({-1.0, 3.5})})});
  } else if (o.type == "list of int") {
    c.push_back({"3,4", json::array({3, 4})});
  } else if (o.type == "list of string") {
    c.push_back({"sh-wp", json::array({"sh-wp"})});
  }
  return c;
}

TEST(NamedOptions, EveryManifestOptionCanBeSetAndShowsInTheManifest) {
  ExperimentConfig defaults;
  const json base = EffectiveConfigJson(defaults);
  std::vector<std::string> manifest_names;
  Leaves(base, "", &manifest_names);
  ExperimentConfig probe;
  const OptionTable table(&probe);
  std::size_t identity = 0;
  for (const NamedOption& o : table.options()) identity += o.identity ? 1 : 0;
  EXPECT_EQ(identity, manifest_names.size()) << "the manifest is written from the table";
  EXPECT_GT(manifest_names.size(), 300u) << "every module's options";
  std::vector<std::string> unset;
  for (const std::string& name : manifest_names) {
    const NamedOption* o = table.Find(name);
    ASSERT_NE(o, nullptr) << name;
    bool accepted = false;
    for (const auto& [text, expected] : Candidates(*o, At(base, name))) {
      ExperimentConfig c;
      try {
        ApplySets({name + "=" + text}, &c);
      } catch (const OptionError&) {
        continue;  // IsValid rejects this one; try the next
      }
      accepted = true;
      const json after = EffectiveConfigJson(c);
      EXPECT_EQ(At(after, name), expected) << name << " = " << text;
      std::vector<std::string> changed;
      for (const std::string& other : manifest_names)
        if (At(after, other) != At(base, other)) changed.push_back(other);
      EXPECT_EQ(changed, std::vector<std::string>{name}) << "--set " << name << "=" << text;
      // The manifest reads back to the same configuration.
      EXPECT_EQ(EffectiveConfigJson(ConfigFromJson(after, "test")), after) << name;
      break;
    }
    if (!accepted) unset.push_back(name);
  }
  EXPECT_TRUE(unset.empty()) << "no valid value found for " << ::testing::PrintToString(unset);
}

TEST(NamedOptions, ConfigFileEqualsTheSameSets) {
  const fs::path dir = FreshDir("stwp_named_options");
  const std::vector<std::string> sets = {"episodes=7",
                                         "speeds=0.3,0.8",
                                         "generators=st-wp,sh-wp",
                                         "sim.time_limit=60",
                                         "sim.holonomic=true",
                                         "planners.st_wp.ceres.max_iterations=30",
                                         "planners.st_wp.global.search.start_policy=nearest_free",
                                         "planners.orca.orca.time_horizon=4"};
  ExperimentConfig by_set;
  ApplySets(sets, &by_set);
  {
    std::ofstream yaml(dir / "run.yaml");
    yaml << "# nested keys\nepisodes: 7\nspeeds: [0.3, 0.8]\ngenerators:\n  - st-wp\n  - sh-wp\n"
            "sim:\n  time_limit: 60\n  holonomic: true\nplanners:\n  st_wp:\n    ceres:\n"
            "      max_iterations: 30\n    global.search.start_policy: nearest_free\n"
            "  orca.orca.time_horizon: 4\n";
  }
  {
    std::ofstream j(dir / "run.json");
    j << R"({"episodes": 7, "speeds": [0.3, 0.8], "generators": ["st-wp", "sh-wp"],
             "sim.time_limit": 60, "sim": {"holonomic": true},
             "planners.st_wp.ceres.max_iterations": 30,
             "planners": {"st_wp": {"global": {"search": {"start_policy": "nearest_free"}}},
                          "orca": {"orca": {"time_horizon": 4}}}})";
  }
  for (const char* file : {"run.yaml", "run.json"}) {
    ExperimentConfig by_file;
    ApplyConfigFile((dir / file).string(), &by_file);
    EXPECT_EQ(EffectiveConfigJson(by_file), EffectiveConfigJson(by_set)) << file;
  }
  EXPECT_NE(EffectiveConfigJson(by_set), EffectiveConfigJson(ExperimentConfig()));
  // A manifest's configuration is a config file of its own.
  {
    std::ofstream j(dir / "manifest_configuration.json");
    j << EffectiveConfigJson(by_set).dump(2);
  }
  ExperimentConfig again;
  ApplyConfigFile((dir / "manifest_configuration.json").string(), &again);
  EXPECT_EQ(EffectiveConfigJson(again), EffectiveConfigJson(by_set));
}

std::string ErrorOf(const std::vector<std::string>& sets) {
  ExperimentConfig c;
  try {
    ApplySets(sets, &c);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(NamedOptions, RetiredLimitKeysStillLoadWithTheirOldValueOnly) {
  // The global planner's limits moved to the robot: the old keys are read, accept the value
  // every older manifest holds (1) and name themselves for any other value.
  for (const char* key : {"planners.st_wp.global.search.v_max", "planners.sub_wp.planner.search.a_max",
                          "planners.sh_wp.planner.smoothing.v_max",
                          "planners.st_wp.global.smoothing.a_max"}) {
    EXPECT_EQ(ErrorOf({std::string(key) + "=1"}), "") << key;
    const std::string error = ErrorOf({std::string(key) + "=0.5"});
    EXPECT_NE(error.find(key), std::string::npos) << error;
    EXPECT_NE(error.find("retired"), std::string::npos) << error;
    EXPECT_NE(error.find("robot.v_max / robot.a_max in the scenario"), std::string::npos) << error;
  }
  // A manifest configuration written before the move (with the old keys) reads back to the
  // same configuration; the new manifest does not hold them.
  const json now = EffectiveConfigJson(ExperimentConfig());
  EXPECT_FALSE(now["planners"]["st_wp"]["global"]["search"].contains("v_max"));
  json old = now;
  for (json* planner : {&old["planners"]["st_wp"]["global"], &old["planners"]["sub_wp"]["planner"],
                        &old["planners"]["sh_wp"]["planner"]}) {
    for (const char* part : {"search", "smoothing"}) {
      (*planner)[part]["v_max"] = 1.0;
      (*planner)[part]["a_max"] = 1.0;
    }
  }
  EXPECT_EQ(EffectiveConfigJson(ConfigFromJson(old, "old manifest")), now);
  old["planners"]["st_wp"]["global"]["search"]["v_max"] = 2.0;
  try {
    ConfigFromJson(old, "old manifest");
    ADD_FAILURE() << "a changed retired key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("planners.st_wp.global.search.v_max"), std::string::npos)
        << e.what();
  }
}

TEST(NamedOptions, UnknownNamesAndBadValuesAreNamed) {
  const std::string unknown = ErrorOf({"planners.st_wp.ceres.max_iteration=30"});
  EXPECT_NE(unknown.find("unknown option \"planners.st_wp.ceres.max_iteration\""),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("nearest known: planners.st_wp.ceres.max_iterations"), std::string::npos)
      << unknown;
  const std::string wrong_group = ErrorOf({"sim.tau=1"});
  EXPECT_NE(wrong_group.find("search.tau"), std::string::npos) << wrong_group;
  const std::string malformed = ErrorOf({"sim.physics_dt=fast"});
  EXPECT_NE(malformed.find("sim.physics_dt"), std::string::npos) << malformed;
  EXPECT_NE(malformed.find("\"fast\": not a number"), std::string::npos) << malformed;
  const std::string rejected = ErrorOf({"episodes=3", "sim.physics_dt=0.5"});
  EXPECT_NE(rejected.find("--set sim.physics_dt=0.5: rejected"), std::string::npos) << rejected;
  EXPECT_NE(rejected.find("physics_dt = 0.5"), std::string::npos) << rejected;
  EXPECT_NE(ErrorOf({"planners.backend=gurobi"}).find("gurobi"), std::string::npos);
  EXPECT_NE(ErrorOf({"generators=st-wp,dwa"}).find("dwa"), std::string::npos);
  EXPECT_NE(ErrorOf({"episodes"}).find("NAME=VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf({"episodes=1.5"}).find("not a whole number"), std::string::npos);
  EXPECT_NE(ErrorOf({"sim.occlusion=maybe"}).find("not a bool"), std::string::npos);
  EXPECT_NE(ErrorOf({"planners.st_wp.ceres.block_layout=rows"}).find("not one of"),
            std::string::npos);
  EXPECT_EQ(ErrorOf({"sim.time_limit=null"}), "");
  const std::string point = ErrorOf({"planners.st_wp.frontend.graph.frame_points=1:0,2"});
  EXPECT_NE(point.find("item \"2\": not a point x:y"), std::string::npos) << point;
  EXPECT_NE(ErrorOf({"planners.st_wp.frontend.graph.frame_points=1:nan"}).find("frame_points"),
            std::string::npos)
      << "IsValid names the non-finite point";

  const fs::path dir = FreshDir("stwp_named_options_errors");
  std::ofstream(dir / "bad.yaml") << "sim:\n  physics_dtt: 0.01\n";
  std::ofstream(dir / "list.json") << R"({"episodes": [1, 2]})";
  std::ofstream(dir / "broken.json") << "{\"episodes\": ";
  std::ofstream(dir / "run.toml") << "episodes = 2\n";
  std::ofstream(dir / "points.yaml")
      << "planners:\n  st_wp:\n    frontend:\n      graph:\n        frame_points: [[2, 0], [0, 4]]\n";
  auto file_error = [&](const char* name) {
    ExperimentConfig c;
    try {
      ApplyConfigFile((dir / name).string(), &c);
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string bad = file_error("bad.yaml");
  EXPECT_NE(bad.find("bad.yaml"), std::string::npos) << bad;
  EXPECT_NE(bad.find("\"sim.physics_dtt\"; nearest known: sim.physics_dt"), std::string::npos)
      << bad;
  EXPECT_NE(file_error("list.json").find("option episodes = [1,2]"), std::string::npos);
  EXPECT_NE(file_error("broken.json").find("malformed"), std::string::npos);
  EXPECT_NE(file_error("run.toml").find("not .json, .yaml or .yml"), std::string::npos);
  EXPECT_NE(file_error("missing.yaml").find("cannot be read"), std::string::npos);
  ExperimentConfig points;
  ApplyConfigFile((dir / "points.yaml").string(), &points);
  const std::vector<Vec2>& f = points.planners.st_wp.frontend.graph.frame_points;
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0], Vec2(2.0, 0.0));
  EXPECT_EQ(f[1], Vec2(0.0, 4.0));
}

/// Runs the binary with `args`; returns its exit code, stdout in *out and stderr in *err.
int RunBinary(const std::string& args, std::string* out, std::string* err) {
  const fs::path dir = FreshDir("stwp_named_options_run");
  const std::string cmd = std::string(std::getenv("STWP_EXPERIMENT")) + " " + args + " > " +
                          (dir / "out").string() + " 2> " + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  *out = testing::ReadFile(dir / "out");
  *err = testing::ReadFile(dir / "err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(NamedOptions, BinaryPrecedenceAndExitCodes) {
  if (std::getenv("STWP_EXPERIMENT") == nullptr) {
    GTEST_SKIP() << "STWP_EXPERIMENT (the stwp-experiment binary) not set; ctest sets it";
  }
  const fs::path dir = FreshDir("stwp_named_options_binary");
  std::ofstream(dir / "run.yaml") << "episodes: 2\nseed: 9\nsim:\n  physics_dt: 0.025\n";
  std::string out, err;
  // File < flag < --set: episodes from the flag, seed from --set, physics_dt from the file.
  ASSERT_EQ(RunBinary("--config " + (dir / "run.yaml").string() +
                          " --episodes 3 --seed 4 --set seed=5 --list-options",
                      &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("episodes (int) = 3\n"), std::string::npos) << out;
  EXPECT_NE(out.find("seed (uint64) = 5\n"), std::string::npos);
  EXPECT_NE(out.find("sim.physics_dt (double) = 0.025\n"), std::string::npos);
  EXPECT_EQ(RunBinary("--set sim.physics_dtt=0.01", &out, &err), 2);
  EXPECT_NE(err.find("nearest known: sim.physics_dt"), std::string::npos) << err;
  EXPECT_EQ(RunBinary("--set planners.st_wp.ceres.max_iterations=-3", &out, &err), 2);
  EXPECT_NE(err.find("max_iterations = -3"), std::string::npos) << err;
  EXPECT_EQ(RunBinary("--config " + (dir / "nope.yaml").string(), &out, &err), 2);
  EXPECT_NE(err.find("nope.yaml: cannot be read"), std::string::npos) << err;
}

}  // namespace
}  // namespace stwp::experiments
