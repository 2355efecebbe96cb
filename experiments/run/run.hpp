#pragma once
// stwp-run: one episode of one arm of the main experiment, looked at closely: its metrics (the
// same record the main experiment writes), the per-step trace as CSV, the picture and an
// animation. See docs/experiments.md, "One episode: stwp-run".
#include <string>
#include <vector>

#include "experiment.hpp"
#include "stwp/sim/trace.hpp"

namespace stwp::experiments {

struct RunOptions {
  ExperimentConfig config;       ///< the sweep the episode belongs to
  int cell = 0;                  ///< index of the cell in the sweep, >= 0
  int episode = 0;               ///< episode within the cell, >= 0
  std::string generator = "st-wp";
  std::string out = "out/run";
  bool animate = false;          ///< also write episode.gif / episode.mp4
  std::string animation_format = "gif";  ///< gif (ImageMagick) | mp4 (ffmpeg)
  /// Physics steps per animation frame, >= 1. With fps 8: 0.25 s per frame, shown at twice
  /// real time; a 60 s episode is 241 frames.
  int frame_every = 5;
  double fps = 8.0;              ///< animation frames per second, in (0, 100]
  double frame_width_px = 480.0; ///< drawing width of a frame [px], in [64, 4000]
  bool keep_frames = false;      ///< keep <out>/frames/ (SVG and PNG per frame)
  int jobs = 2;                  ///< rsvg-convert processes at a time, in [1, 64]

  bool IsValid(std::string* error) const;
};

/// What stwp-run wrote.
struct RunOutput {
  EpisodeRecord record;
  std::vector<std::string> files;  ///< every file written, in order
  int animation_frames = 0;
  double animation_time_s = 0.0;  ///< wall time spent on the animation [s]
};

/// The per-frame CSV of a trace: one header line, then one line per frame (frame, time, robot
/// pose and velocity, subgoal, obstacles within sensing range, the generator call in force and
/// the last local planner call with their wall-clock times, then every obstacle's position).
/// Everything but the *_ms columns is a pure function of the episode.
std::string TraceCsv(const EpisodeTrace& trace);

/// The trace frames an animation shows: the first frame at or after every multiple of
/// frame_every x physics_dt, and the last frame.
std::vector<int> AnimationFrames(const EpisodeTrace& trace, double physics_dt, int frame_every);

/// A tool the animation needs, missing from PATH (exit code 2 of stwp-run).
class MissingToolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The full path of `name` found on PATH, or "" when there is none.
std::string FindOnPath(const std::string& name);

/// The external programs the animation format needs: {rsvg-convert, convert} for gif,
/// {rsvg-convert, ffmpeg} for mp4 (full paths). Throws MissingToolError naming the program and
/// the Debian package that has it.
std::vector<std::string> AnimationTools(const std::string& format);

/// Runs the episode options.cell / options.episode of options.config with options.generator
/// and writes into options.out: metrics.json (the main experiment's episodes.jsonl line for it,
/// byte for byte), timings.json (its timings.jsonl line), trace.json, trace.csv, episode.svg and,
/// with options.animate, episode.gif or episode.mp4. Throws InputError for bad options or files,
/// MissingToolError when an animation tool is missing (checked before the episode runs), and
/// std::runtime_error when a tool fails.
RunOutput RunOne(const RunOptions& options);

}  // namespace stwp::experiments
