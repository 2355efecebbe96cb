// stwp-experiment: the paper's main experiment (SUB-WP vs SH-WP vs ST-WP guiding a local
// planner through crowds), with flags for sweeps and ablations. See docs/experiments.md.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "../common/exit_codes.hpp"
#include "experiment.hpp"
#include "flags.hpp"
#include "options.hpp"
#include "records.hpp"

namespace stwp::experiments {
std::string SummaryMarkdown(const ExperimentConfig& config, const ExperimentResult& result);
}

int main(int argc, char** argv) {
  using stwp::experiments::ExperimentConfig;
  ExperimentConfig config;
  CLI::App app{"stwp-experiment: waypoint generators guiding a local planner through crowds"};
  stwp::experiments::AddEpisodeFlags(&app, &config);
  app.add_option("--generators", config.generators, "st-wp, sh-wp, sub-wp, goal-only")->delimiter(',');
  app.add_option("--obstacles", config.obstacles, "crowd sizes, e.g. 5,10,20")->delimiter(',');
  auto* speeds = app.add_option("--speeds", config.speeds,
                                "obstacle speeds [m/s], e.g. 0.3,0.5,1.0; with --scenario or "
                                "--suite every dynamic obstacle of a file runs at each speed")
                     ->delimiter(',');
  app.add_option("--episodes", config.episodes, "episodes per (size, speed) cell");
  app.add_option("--jobs", config.jobs, "worker threads (results do not depend on it)");
  app.add_option("--out", config.out, "output directory");
  std::string shard;
  app.add_option("--shard", shard,
                 "run only shard K of N (K/N, 1 <= K <= N): (cell, episode) pair p goes to shard "
                 "p % N + 1; merge the shards' directories with `merge`");
  app.add_option("--traces", config.traces_per_cell, "episodes per cell drawn as SVG");
  app.add_option("--max-episodes", config.max_episodes_this_run,
                 "stop after this many episodes finished in this run (the rest on a restart); "
                 "0 = all");
  // Options by name (options.hpp): defaults < --config file < the flags < --set.
  std::string config_file;
  std::vector<std::string> sets;
  bool list_options = false;
  app.add_option("--config", config_file,
                 "a YAML or JSON file of options by name (nested or dotted keys); the flags "
                 "and --set override it");
  app.add_option("--set", sets,
                 "NAME=VALUE: set any option by name (repeatable), e.g. "
                 "--set planners.st_wp.ceres.max_iterations=30")
      ->allow_extra_args(false);
  app.add_flag("--list-options", list_options, "print every option by name, type, value, doc");
  stwp::experiments::MergeOptions merge;
  CLI::App* merge_cmd = app.add_subcommand(
      "merge", "merge run directories (shards) into one report: stwp-experiment merge DIR... --out OUT");
  merge_cmd->add_option("dirs", merge.dirs, "run directories with manifest.json and records/")
      ->required();
  merge_cmd->add_option("--out", merge.out, "output directory of the merged report")->required();
  merge_cmd->add_flag("--allow-partial", merge.allow_partial,
                      "write the report even though episodes are missing");
  app.require_subcommand(0, 1);
  try {
    // The file first, so that the flags parsed next override it.
    const std::string file = stwp::experiments::ConfigFileArgument(argc, argv);
    if (!file.empty()) stwp::experiments::ApplyConfigFile(file, &config);
  } catch (const stwp::experiments::OptionError& e) {
    std::fprintf(stderr, "stwp-experiment: %s\n", e.what());
    return stwp::experiments::kExitBadInput;
  }
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;
  try {
    stwp::experiments::ApplySets(sets, &config);
  } catch (const stwp::experiments::OptionError& e) {
    std::fprintf(stderr, "stwp-experiment: %s\n", e.what());
    return stwp::experiments::kExitBadInput;
  }
  if (list_options) {
    std::cout << stwp::experiments::DescribeOptions(config);
    return 0;
  }
  if (merge_cmd->parsed()) {
    try {
      const auto merged = stwp::experiments::MergeRuns(merge);
      std::cout << stwp::experiments::SummaryMarkdown(merged.config, merged.result);
      std::printf("\nmerged %zu of %zu episodes from %zu directories; report in %s/\n",
                  merged.result.records.size(), merged.expected, merge.dirs.size(),
                  merge.out.c_str());
    } catch (const std::exception& e) {
      return stwp::experiments::ExitCodeFor("stwp-experiment merge", e);
    }
    return 0;
  }
  config.write_records = true;
  config.progress = ::isatty(STDERR_FILENO) == 1;
  if (speeds->count() > 0 && (!config.scenario_files.empty() || !config.suite.empty())) {
    config.scenario_speeds = config.speeds;
  }

  try {
    if (!shard.empty()) stwp::experiments::ParseShard(shard, &config);
    const auto run = stwp::experiments::RunExperiment(config);
    if (!run.complete) {
      std::printf("stopped after %zu episodes (--max-episodes); %zu of %zu in %s/records/, "
                  "run again to finish\n",
                  run.records.size(), run.skipped + run.records.size(), run.shard_tasks,
                  config.out.c_str());
      return 0;
    }
    // The report is built from the records, whichever run wrote them: a restarted run gives
    // the same bytes as an uninterrupted one.
    const auto result = stwp::experiments::ReportFromRecords(config);
    stwp::experiments::WriteReport(config, result);
    std::cout << stwp::experiments::SummaryMarkdown(config, result);
    std::printf(
        "\n%zu episodes (%zu run now, %zu resumed; shard %d/%d of a sweep of %zu) in "
        "%.1f s; report in %s/ (manifest.json, summary.md, summary.json, episodes.jsonl, "
        "timings.jsonl, success.svg, figure.csv/.svg/.png, records/, traces/, overlays/)\n",
        result.records.size(), run.records.size(), run.skipped, config.shard_index,
        config.shard_count, run.sweep_tasks, run.wall_time_s, config.out.c_str());
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-experiment", e);
  }
  return 0;
}
