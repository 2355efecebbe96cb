// stwp-run: one episode of one arm on one map and scene, looked at closely: the metrics (the
// main experiment's record of that episode), the per-step trace (CSV and JSON), the picture and,
// with --animate, an animated GIF or MP4. See docs/experiments.md, "One episode: stwp-run".
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "flags.hpp"
#include "records.hpp"
#include "run.hpp"
#include "stwp/core/types.hpp"

namespace {

using stwp::InputError;
using stwp::experiments::ExperimentConfig;

/// The index of `label` among the sweep's cells; InputError listing them otherwise.
int CellOfLabel(const ExperimentConfig& config, const std::string& label, const std::string& flag) {
  const std::vector<std::string> labels = stwp::experiments::SweepCellLabels(config);
  const auto it = std::find(labels.begin(), labels.end(), label);
  if (it == labels.end()) {
    std::string all;
    for (const std::string& l : labels) all += (all.empty() ? "" : ", ") + l;
    throw InputError("<flags>", flag, label, "no such cell in the sweep; its cells: " + all);
  }
  return static_cast<int>(it - labels.begin());
}

}  // namespace

int main(int argc, char** argv) {
  stwp::experiments::RunOptions o;
  ExperimentConfig& config = o.config;
  CLI::App app{"stwp-run: one episode of one arm of the main experiment, looked at closely"};
  const std::vector<CLI::Option*> episode_flags = stwp::experiments::AddEpisodeFlags(&app, &config);
  std::string from;
  auto* from_opt = app.add_option(
      "--from", from,
      "a stwp-experiment output directory: its manifest.json gives the sweep (every other "
      "setting); pick the episode with --cell or --label, --episode and --generator");
  int obstacles = 20;
  double speed = 0.3;
  std::vector<int> sweep_obstacles;
  std::vector<double> sweep_speeds;
  auto* obstacles_opt =
      app.add_option("--obstacles", obstacles, "generated office crowd: dynamic obstacles (default 20)");
  auto* speed_opt = app.add_option(
      "--speed", speed,
      "generated crowd: obstacle speed [m/s] (default 0.3); with --scenario or --suite every "
      "dynamic obstacle of the file at this speed");
  auto* sweep_obstacles_opt =
      app.add_option("--sweep-obstacles", sweep_obstacles,
                     "the --obstacles list of the stwp-experiment run whose cell this is "
                     "(default: --obstacles alone)")
          ->delimiter(',');
  auto* sweep_speeds_opt = app.add_option("--sweep-speeds", sweep_speeds,
                                          "the --speeds list of that run (default: --speed alone)")
                               ->delimiter(',');
  int cell = -1;
  std::string label;
  auto* cell_opt = app.add_option("--cell", cell, "the cell's index in the sweep (records' \"cell\")");
  auto* label_opt = app.add_option(
      "--label", label,
      "the cell by its label (records' \"label\": office_n20_v0.5, a scenario file's stem, a "
      "suite's scene name)");
  app.add_option("--episode", o.episode, "episode index within the cell (default 0)");
  app.add_option("--generator", o.generator, "st-wp | sh-wp | sub-wp | goal-only (default st-wp)");
  app.add_option("--out", o.out, "output directory (default out/run)");
  app.add_flag("--animate", o.animate, "also write an animation of the episode");
  app.add_option("--format", o.animation_format,
                 "animation: gif (rsvg-convert + ImageMagick, default) | mp4 (rsvg-convert + ffmpeg)");
  app.add_option("--frame-every", o.frame_every,
                 "physics steps per animation frame (default 5 = 0.25 s)");
  app.add_option("--fps", o.fps, "animation frames per second (default 8)");
  app.add_option("--frame-width", o.frame_width_px, "frame drawing width [px] (default 480)");
  app.add_option("--jobs", o.jobs, "frames converted to PNG at a time (default 2)");
  app.add_flag("--keep-frames", o.keep_frames, "keep the frames (<out>/frames/*.svg, *.png)");
  cell_opt->excludes(label_opt);
  for (CLI::Option* f : episode_flags) from_opt->excludes(f);
  for (CLI::Option* f : {obstacles_opt, speed_opt, sweep_obstacles_opt, sweep_speeds_opt})
    from_opt->excludes(f);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the help or the error
    return rc == 0 ? 0 : 2;
  }

  try {
    if (!from.empty()) {
      const std::filesystem::path manifest = std::filesystem::path(from) / "manifest.json";
      const nlohmann::json m = stwp::experiments::ReadManifest(from);
      config = stwp::experiments::ConfigFromJson(m.at("identity").at("configuration"),
                                                 manifest.string());
    } else if (!config.scenario_files.empty() || !config.suite.empty()) {
      if (speed_opt->count() > 0) config.scenario_speeds = {speed};
      if (sweep_speeds_opt->count() > 0) config.scenario_speeds = sweep_speeds;
      if (obstacles_opt->count() > 0 || sweep_obstacles_opt->count() > 0)
        throw InputError("<flags>", "--obstacles", std::to_string(obstacles),
                         "only for generated crowds, not with --scenario or --suite");
    } else {
      config.obstacles = sweep_obstacles.empty() ? std::vector<int>{obstacles} : sweep_obstacles;
      config.speeds = sweep_speeds.empty() ? std::vector<double>{speed} : sweep_speeds;
    }
    if (from.empty()) config.episodes = o.episode + 1;
    if (label_opt->count() > 0) {
      o.cell = CellOfLabel(config, label, "--label");
    } else if (cell_opt->count() > 0) {
      o.cell = cell;
    } else if (from.empty() && config.scenario_files.empty() && config.suite.empty()) {
      o.cell = CellOfLabel(config, "office_n" + std::to_string(obstacles) + "_v" +
                                       stwp::FormatNumber(speed), "--obstacles/--speed");
    } else {
      o.cell = 0;
    }
    const auto run = stwp::experiments::RunOne(o);
    const auto& r = run.record;
    std::printf("%s + %s, cell %d (%s), episode %d, seed %llu: %s, %d collisions, %.1f s\n",
                o.generator.c_str(), config.local.c_str(), r.cell, r.label.c_str(), r.episode,
                static_cast<unsigned long long>(config.seed), stwp::ToString(r.result.status),
                r.result.collisions, r.result.time);
    if (o.animate) {
      std::printf("animation: %d frames in %.1f s\n", run.animation_frames, run.animation_time_s);
    }
    for (const std::string& f : run.files) std::printf("wrote %s\n", f.c_str());
  } catch (const stwp::experiments::MissingToolError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "stwp-run: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stwp-run: %s\n", e.what());
    return 1;
  }
  return 0;
}
