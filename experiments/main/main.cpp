// stwp-experiment: the paper's main experiment (SUB-WP vs SH-WP vs ST-WP guiding a local
// planner through crowds), with flags for sweeps and ablations. See docs/experiments.md.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "../common/exit_codes.hpp"
#include "experiment.hpp"
#include "records.hpp"

namespace stwp::experiments {
std::string SummaryMarkdown(const ExperimentConfig& config, const ExperimentResult& result);
}

int main(int argc, char** argv) {
  using stwp::experiments::ExperimentConfig;
  ExperimentConfig config;
  CLI::App app{"stwp-experiment: waypoint generators guiding a local planner through crowds"};
  app.add_option("--map", config.map, "builtin:office or a map_server YAML (needs --scenario)");
  app.add_option("--scenario", config.scenario_files,
                 "arena-rosnav or stwp scenario files (instead of generated crowds)");
  app.add_option("--suite", config.suite,
                 "a directory of scenes from stwp-scenes (<scene>/map.yaml + scenario.json): "
                 "every scene on its own map, one table per scene kind");
  app.add_flag("--strict", config.strict, "scenario files: unknown keys are errors, not warnings");
  app.add_option("--generators", config.generators, "st-wp, sh-wp, sub-wp, goal-only")->delimiter(',');
  app.add_option("--local", config.local, "local planner: cadrl | orca | straight");
  app.add_option("--obstacles", config.obstacles, "crowd sizes, e.g. 5,10,20")->delimiter(',');
  auto* speeds = app.add_option("--speeds", config.speeds,
                                "obstacle speeds [m/s], e.g. 0.3,0.5,1.0; with --scenario or "
                                "--suite every dynamic obstacle of a file runs at each speed")
                     ->delimiter(',');
  app.add_option("--episodes", config.episodes, "episodes per (size, speed) cell");
  app.add_option("--seed", config.seed, "master seed");
  app.add_option("--jobs", config.jobs, "worker threads (results do not depend on it)");
  app.add_option("--out", config.out, "output directory");
  std::string shard;
  app.add_option("--shard", shard,
                 "run only shard K of N (K/N, 1 <= K <= N): (cell, episode) pair p goes to shard "
                 "p % N + 1; merge the shards' directories with `merge`");
  app.add_option("--traces", config.traces_per_cell, "episodes per cell drawn as SVG");
  app.add_option("--door-keep-out", config.door_keep_out,
                 "generated obstacle legs keep this far from the doors on the route [m]; 0 = off");
  app.add_option("--trigger-range", config.trigger_range,
                 "generated obstacles start when the robot comes this close to where their leg "
                 "crosses the route [m] (default 3); 0 = all move from t = 0");
  app.add_option("--phase-jitter", config.phase_jitter,
                 "scenario files: per episode, advance each obstacle along its cycle by a seeded "
                 "random time in [-J, J] s (default 2); 0 = run the file as written");
  app.add_option("--time-limit", config.sim.time_limit, "episode time limit [s] (default 180)");
  app.add_option("--goal-tolerance", config.sim.goal_tolerance, "goal tolerance [m]");
  app.add_flag("--occlusion", config.sim.occlusion, "walls hide dynamic obstacles");
  app.add_option("--stuck-after", config.sim.stuck_after_s,
                 "no-progress detector: seconds without getting 0.25 m closer to the goal (along "
                 "the map) before the generator is told (default 10); 0 = off");
  app.add_flag("!--no-obstacle-layer", config.planners.obstacle_layer,
               "parked obstacles do not join the global planners' map (the paper's set-up)");
  app.add_option("--backend", config.planners.backend, "ST-WP back-end: ceres | ipopt | none");
  app.add_option("--ceres-solver", config.planners.ceres_solver, "Ceres solver by name");
  app.add_flag("!--no-frontend", config.planners.use_frontend,
               "ST-WP ablation: skip the timed-Delaunay front-end");
  app.add_flag("--final-goal-only", config.planners.landmarks_final_goal_only,
               "ablation: mid target is the final goal, not the next landmark");
  app.add_option("--subgoal-lead", config.planners.subgoal_lead,
                 "ST-WP: subgoal at most this far ahead in trajectory time [s] (default 3); 0 = no limit (SPEC)");
  app.add_option("--cadrl-weights", config.planners.cadrl_weights, "CADRL weight file");
  app.add_option("--max-episodes", config.max_episodes_this_run,
                 "stop after this many episodes finished in this run (the rest on a restart); "
                 "0 = all");
  stwp::experiments::MergeOptions merge;
  CLI::App* merge_cmd = app.add_subcommand(
      "merge", "merge run directories (shards) into one report: stwp-experiment merge DIR... --out OUT");
  merge_cmd->add_option("dirs", merge.dirs, "run directories with manifest.json and records/")
      ->required();
  merge_cmd->add_option("--out", merge.out, "output directory of the merged report")->required();
  merge_cmd->add_flag("--allow-partial", merge.allow_partial,
                      "write the report even though episodes are missing");
  app.require_subcommand(0, 1);
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;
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
    std::printf("\n%zu episodes (%zu run now, %zu resumed; shard %d/%d of a sweep of %zu) in "
                "%.1f s; report in %s/ (manifest.json, summary.md, summary.json, episodes.jsonl, "
                "timings.jsonl, success.svg, records/, traces/)\n",
                result.records.size(), run.records.size(), run.skipped, config.shard_index,
                config.shard_count, run.sweep_tasks, run.wall_seconds, config.out.c_str());
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-experiment", e);
  }
  return 0;
}
