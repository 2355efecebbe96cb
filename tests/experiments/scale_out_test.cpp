// Sweeps at scale: shards run separately and merged equal the unsharded run byte for byte; a
// run stopped at any point (in-process, and once with a real SIGKILL) and restarted equals the
// uninterrupted run; corrupt or partial record files are re-run; resume and merge refuse runs
// of another configuration and name the field.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "experiment.hpp"
#include "experiment_files.hpp"
#include "records.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;

using testing::FreshDir;
using testing::ReadFile;

std::size_t Lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/// 2 cells (2 obstacles at 0.5 and 1 m/s) x 2 episodes x {goal-only, sh-wp} with the straight
/// driver: 8 short episodes on the office map.
ExperimentConfig SmallSweep(const fs::path& out, const std::string& arm = "sh-wp") {
  ExperimentConfig config;
  config.obstacles = {2};
  config.speeds = {0.5, 1.0};
  config.episodes = 2;
  config.generators = {"goal-only", arm};
  config.local = "straight";
  config.sim.time_limit = 20.0;
  config.traces_per_cell = 0;
  config.jobs = 2;
  config.write_records = true;
  config.out = out.string();
  return config;
}

/// A run into config.out and its report from the records, as stwp-experiment does it.
ExperimentResult RunAndReport(const ExperimentConfig& config) {
  const ExperimentResult run = RunExperiment(config);
  EXPECT_TRUE(run.complete);
  ExperimentResult report = ReportFromRecords(config);
  WriteReport(config, report);
  return report;
}

TEST(ScaleOut, ShardFlagIsValidated) {
  ExperimentConfig config;
  ParseShard("2/3", &config);
  EXPECT_EQ(config.shard_index, 2);
  EXPECT_EQ(config.shard_count, 3);
  for (const char* bad : {"0/3", "4/3", "1/0", "3", "a/b", "-1/2", "1/2/3", "", "1 /2"}) {
    try {
      ParseShard(bad, &config);
      ADD_FAILURE() << "accepted --shard " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "--shard");
      EXPECT_NE(std::string(e.what()).find("1 <= K <= N"), std::string::npos) << e.what();
    }
  }
  config.shard_index = 4;
  std::string error;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("shard_index"), std::string::npos) << error;
}

TEST(ScaleOut, FnvAndConfigurationRoundTrip) {
  // FNV-1a-64 reference values.
  EXPECT_EQ(Hex64(Fnv1a64("")), "cbf29ce484222325");
  EXPECT_EQ(Hex64(Fnv1a64("a")), "af63dc4c8601ec8c");
  EXPECT_EQ(Hex64(Fnv1a64("foobar")), "85944171f73967e8");
  ExperimentConfig config;
  config.sim.time_limit = 20.0;
  config.sim.holonomic = true;
  config.sim.stuck_after_s = 7.5;
  config.planners.backend = "ipopt";
  config.planners.obstacle_layer = false;
  config.speeds = {0.25};
  config.seed = 12345678901234ULL;
  const nlohmann::json j = EffectiveConfigJson(config);
  EXPECT_EQ(EffectiveConfigJson(ConfigFromJson(j, "test")), j);
  EXPECT_TRUE(j["sim"].contains("physics_dt")) << "every SimOptions field by name";
  EXPECT_TRUE(j["planners"].contains("subgoal_lead"));
  nlohmann::json broken = j;
  broken["sim"].erase("frozen_after_s");
  try {
    ConfigFromJson(broken, "m.json");
    ADD_FAILURE() << "accepted a configuration without sim.frozen_after_s";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "configuration.sim.frozen_after_s");
  }
}

TEST(ScaleOut, ThreeShardsMergedEqualTheUnshardedRun) {
  const fs::path root = FreshDir("stwp_scale_shards");
  // ST-WP takes fallbacks in these episodes (front-end straight line, previous trajectory):
  // they must survive the records.
  const ExperimentConfig whole = SmallSweep(root / "whole", "st-wp");
  const ExperimentResult reference = RunAndReport(whole);
  ASSERT_EQ(reference.records.size(), 8u);
  const std::string expected = ReadFile(root / "whole" / "episodes.jsonl");
  ASSERT_EQ(Lines(expected), 8u);

  // The in-memory path (no records) writes the same bytes: a record read back is the record.
  ExperimentConfig in_memory = whole;
  in_memory.write_records = false;
  in_memory.out = (root / "memory").string();
  const ExperimentResult direct = RunExperiment(in_memory);
  WriteReport(in_memory, direct);
  EXPECT_TRUE(ReadFile(root / "memory" / "episodes.jsonl") == expected);
  for (std::size_t i = 0; i < direct.records.size(); ++i) {
    EXPECT_EQ(EpisodeResultToJson(reference.records[i].result, false),
              EpisodeResultToJson(direct.records[i].result, false))
        << "every field parses back from the record file";
  }

  std::vector<std::string> dirs;
  std::set<std::string> seen;
  std::size_t total = 0;
  for (int k = 1; k <= 3; ++k) {
    ExperimentConfig shard = SmallSweep(root / ("shard" + std::to_string(k)), "st-wp");
    shard.shard_index = k;
    shard.shard_count = 3;
    const ExperimentResult r = RunAndReport(shard);
    // 4 (cell, episode) pairs round-robin over 3 shards (pairs 0 and 3, 1, 2), 2 arms each.
    EXPECT_EQ(r.records.size(), k == 1 ? 4u : 2u) << "shard " << k;
    total += r.records.size();
    for (const EpisodeRecord& rec : r.records) {
      EXPECT_TRUE(seen.insert(RecordFileName({rec.cell, rec.episode, rec.generator})).second)
          << "shards overlap";
    }
    // Both arms of a (cell, episode) pair are in the same shard.
    for (std::size_t i = 0; i + 1 < r.records.size(); i += 2) {
      EXPECT_EQ(r.records[i].cell, r.records[i + 1].cell);
      EXPECT_EQ(r.records[i].episode, r.records[i + 1].episode);
    }
    dirs.push_back(shard.out);
  }
  EXPECT_EQ(total, 8u);

  MergeOptions merge;
  merge.dirs = {dirs[2], dirs[0], dirs[1]};  // any order
  merge.out = (root / "merged").string();
  const MergeResult merged = MergeRuns(merge);
  EXPECT_TRUE(merged.missing.empty());
  EXPECT_TRUE(ReadFile(root / "merged" / "episodes.jsonl") == expected)
      << "merged shards differ from the unsharded run";
  EXPECT_EQ(Lines(ReadFile(root / "merged" / "timings.jsonl")), 8u);
  EXPECT_TRUE(fs::exists(root / "merged" / "success.svg"));
  // The figures and the paired comparisons come from the same records: the same bytes.
  for (const char* f : {"figure.csv", "figure.svg"}) {
    EXPECT_FALSE(ReadFile(root / "whole" / f).empty()) << f;
    EXPECT_TRUE(ReadFile(root / "merged" / f) == ReadFile(root / "whole" / f)) << f;
  }
  EXPECT_NE(ReadFile(root / "merged" / "summary.md").find("st-wp"), std::string::npos);
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(root / "merged" / "summary.json"));
  const nlohmann::json ref_summary = nlohmann::json::parse(ReadFile(root / "whole" / "summary.json"));
  ASSERT_EQ(summary["rows"].size(), ref_summary["rows"].size());
  int fallback_rows = 0;
  for (std::size_t i = 0; i < summary["rows"].size(); ++i) {
    EXPECT_EQ(summary["rows"][i]["success_rate"], ref_summary["rows"][i]["success_rate"]);
    // Read back from the records, the fallbacks count as in the run that took them.
    EXPECT_EQ(summary["rows"][i]["fallbacks"], ref_summary["rows"][i]["fallbacks"]) << i;
    EXPECT_EQ(summary["rows"][i]["fallback_episodes"], ref_summary["rows"][i]["fallback_episodes"]);
    fallback_rows += summary["rows"][i]["fallbacks"].empty() ? 0 : 1;
  }
  EXPECT_GT(fallback_rows, 0) << "ST-WP falls back in these episodes";
  // The summary's fallback line (timing columns differ between runs; this must not).
  const auto fallback_line = [](const std::string& md) {
    const std::size_t at = md.find("Fallbacks taken");
    return at == std::string::npos ? std::string() : md.substr(at, md.find('\n', at) - at);
  };
  const std::string line = fallback_line(ReadFile(root / "whole" / "summary.md"));
  // ST-WP's part names at least one fallback kind with its count.
  EXPECT_TRUE(std::regex_search(line, std::regex("st-wp: [a-z_]+ [0-9]+"))) << line;
  EXPECT_EQ(fallback_line(ReadFile(root / "merged" / "summary.md")), line);
  const nlohmann::json manifest = ReadManifest(root / "merged");
  EXPECT_EQ(manifest["run"]["merged_from"].size(), 3u);
  EXPECT_TRUE(manifest["complete"].get<bool>());

  // Two of three shards: the missing episodes are named, and written only when allowed.
  merge.dirs = {dirs[0], dirs[1]};
  merge.out = (root / "partial").string();
  try {
    MergeRuns(merge);
    ADD_FAILURE() << "merged an incomplete sweep";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("2 of 8 episodes missing"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(root / "partial" / "episodes.jsonl"));
  merge.allow_partial = true;
  const MergeResult partial = MergeRuns(merge);
  EXPECT_EQ(partial.missing.size(), 2u);
  EXPECT_EQ(Lines(ReadFile(root / "partial" / "episodes.jsonl")), 6u);
  EXPECT_FALSE(ReadManifest(root / "partial")["complete"].get<bool>());
}

TEST(ScaleOut, StoppedAndRestartedRunsEqualTheUninterruptedRun) {
  const fs::path root = FreshDir("stwp_scale_resume");
  ExperimentConfig config = SmallSweep(root / "whole");
  config.jobs = 1;
  RunAndReport(config);
  const std::string expected = ReadFile(root / "whole" / "episodes.jsonl");
  ASSERT_EQ(Lines(expected), 8u);

  // Stopped after a seeded random number of episodes, again and again, until complete.
  std::mt19937 rng(7);
  config.out = (root / "stopped").string();
  std::size_t done = 0;
  int restarts = 0;
  while (done < 8) {
    config.max_episodes_this_run = std::uniform_int_distribution<int>(1, 4)(rng);
    const ExperimentResult part = RunExperiment(config);
    EXPECT_EQ(part.skipped, done) << "a restart skips exactly the finished episodes";
    done += part.records.size();
    EXPECT_EQ(part.complete, done == 8);
    ++restarts;
  }
  EXPECT_GE(restarts, 2);
  const fs::path records = root / "stopped" / "records";
  // A partial record (cut in half), a corrupt one (one digit changed), a stale temporary.
  const fs::path cut = records / "c0_e1_sh-wp.jsonl";
  const fs::path flipped = records / "c1_e1_goal-only.jsonl";
  const std::string cut_text = ReadFile(cut);
  std::ofstream(cut, std::ios::trunc) << cut_text.substr(0, cut_text.size() / 2);
  std::string flip_text = ReadFile(flipped);
  const std::size_t digit = flip_text.find_first_of("123456789", flip_text.find("\"path_length\""));
  ASSERT_NE(digit, std::string::npos);
  flip_text[digit] = flip_text[digit] == '9' ? '8' : static_cast<char>(flip_text[digit] + 1);
  std::ofstream(flipped, std::ios::trunc) << flip_text;
  std::ofstream(records / "c0_e0_goal-only.jsonl.tmp-99-1") << "{\"partial";
  EXPECT_THROW(ReportFromRecords(config), std::runtime_error) << "two episodes are not complete";

  config.max_episodes_this_run = 0;
  const ExperimentResult rerun = RunAndReport(config);
  EXPECT_EQ(rerun.records.size(), 8u);
  EXPECT_TRUE(ReadFile(root / "stopped" / "episodes.jsonl") == expected)
      << "interrupted + restarted differs from the uninterrupted run";
  EXPECT_FALSE(fs::exists(records / "c0_e0_goal-only.jsonl.tmp-99-1"));
  EpisodeRecord r;
  std::string why;
  EXPECT_TRUE(ReadRecordFile(cut, ReadManifest(root / "stopped")["identity_hash"].get<std::string>(), &r, &why)) << why;
  // Nothing left to do: a third run skips every episode.
  const ExperimentResult again = RunExperiment(config);
  EXPECT_EQ(again.skipped, 8u);
  EXPECT_TRUE(again.records.empty());
}

TEST(ScaleOut, ResumeAndMergeRefuseAnotherConfigurationAndNameTheField) {
  const fs::path root = FreshDir("stwp_scale_refuse");
  ExperimentConfig config = SmallSweep(root / "a");
  config.speeds = {0.5};
  config.episodes = 1;
  config.generators = {"goal-only"};
  RunExperiment(config);
  const nlohmann::json manifest = ReadManifest(root / "a");
  for (const char* key : {"git_commit", "git_describe", "git_dirty", "version"})
    EXPECT_TRUE(manifest["identity"]["stwp"].contains(key)) << key;
  EXPECT_FALSE(manifest["identity"]["build"]["compiler"].get<std::string>().empty());
  EXPECT_EQ(manifest["identity"]["configuration"]["sim"]["time_limit"], 20.0);
  EXPECT_TRUE(manifest["end_time"].is_string());
  EXPECT_FALSE(manifest["host"].get<std::string>().empty());

  ExperimentConfig other = config;
  other.sim.time_limit = 21.0;
  try {
    RunExperiment(other);
    ADD_FAILURE() << "resumed into a run of another time limit";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "identity.configuration.sim.time_limit") << e.what();
    EXPECT_NE(std::string(e.what()).find("20"), std::string::npos) << e.what();
  }
  other = config;
  other.shard_count = 2;
  try {
    RunExperiment(other);
    ADD_FAILURE() << "resumed into another shard's directory";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "run.shard") << e.what();
  }

  other = config;
  other.seed = 2;
  other.out = (root / "b").string();
  RunExperiment(other);
  MergeOptions merge;
  merge.dirs = {config.out, other.out};
  merge.out = (root / "merged").string();
  try {
    MergeRuns(merge);
    ADD_FAILURE() << "merged runs of different seeds";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "identity.configuration.seed") << e.what();
  }
  merge.dirs = {config.out, (root / "nothing").string()};
  EXPECT_THROW(MergeRuns(merge), InputError) << "a directory without manifest";
}

// The stwp-experiment binary, when it has been built in this build tree.
std::string ExperimentBinary() { return std::string(STWP_BINARY_DIR) + "/bin/stwp-experiment"; }

std::vector<std::string> BinaryArgs(const fs::path& out) {
  return {ExperimentBinary(), "--obstacles", "2",         "--speeds", "0.5,1.0",   "--episodes",
          "2",                "--generators", "goal-only,sh-wp", "--local", "straight",
          "--time-limit",     "20",          "--traces",  "1",        "--jobs",    "2",
          "--out",            out.string()};
}

pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(ScaleOut, ARunKilledWithSigkillAndRestartedEqualsTheUninterruptedRun) {
  if (!fs::exists(ExperimentBinary()))
    GTEST_SKIP() << "stwp-experiment not built at " << ExperimentBinary();
  const fs::path root = FreshDir("stwp_scale_sigkill");
  const int status = Wait(Spawn(BinaryArgs(root / "whole"), root / "whole.log"));
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadFile(root / "whole.log");
  const std::string expected = ReadFile(root / "whole" / "episodes.jsonl");
  ASSERT_EQ(Lines(expected), 8u);

  std::random_device device;
  const int delay_ms = std::uniform_int_distribution<int>(100, 1200)(device);
  std::printf("killing after %d ms\n", delay_ms);
  const pid_t victim = Spawn(BinaryArgs(root / "killed"), root / "killed.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  ::kill(victim, SIGKILL);
  Wait(victim);
  // What the kill left: every record file complete and valid; only temporaries can be partial.
  const fs::path records = root / "killed" / "records";
  if (fs::exists(root / "killed" / "manifest.json")) {
    const std::string hash = ReadManifest(root / "killed")["identity_hash"].get<std::string>();
    int survived = 0;
    for (const auto& entry : fs::directory_iterator(records)) {
      if (entry.path().extension() != ".jsonl") continue;
      ++survived;
      EpisodeRecord r;
      std::string why;
      EXPECT_TRUE(ReadRecordFile(entry.path(), hash, &r, &why)) << entry.path() << ": " << why;
    }
    std::printf("%d of 8 records were complete when the kill came\n", survived);
  }
  const int again = Wait(Spawn(BinaryArgs(root / "killed"), root / "again.log"));
  ASSERT_TRUE(WIFEXITED(again) && WEXITSTATUS(again) == 0) << ReadFile(root / "again.log");
  EXPECT_TRUE(ReadFile(root / "killed" / "episodes.jsonl") == expected)
      << "killed after " << delay_ms << " ms and restarted: episodes.jsonl differs";
  for (const auto& entry : fs::directory_iterator(records))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(records)) files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 8u) << "one record per episode, none duplicated";
}

}  // namespace
}  // namespace stwp::experiments
