#pragma once
// The main experiment (paper §IV): every waypoint generator on the same seeded scenarios
// (N dynamic obstacles x speed v on a map), followed by the same local planner in the
// simulator; per-episode metrics, a summary table and pictures.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planners.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp::experiments {

struct ExperimentConfig {
  std::string map = "builtin:office";         ///< "builtin:office" or a map_server YAML
  std::vector<std::string> scenario_files;    ///< arena/stwp scenario files; empty = generate
  /// A directory of scenes (stwp-scenes: <scene>/map.yaml + <scene>/scenario.json, and
  /// index.json naming each scene's kind): every scene is a cell on its own map, and the
  /// report has one table per kind. Excludes map and scenario_files.
  std::string suite;
  /// Scenario files and suites: run every file once per speed here, with every dynamic
  /// obstacle at that speed [m/s]; empty = the speeds the files give.
  std::vector<double> scenario_speeds;
  /// Scenario files: unknown keys are errors instead of warnings.
  bool strict = false;
  std::vector<std::string> generators = {"st-wp", "sh-wp", "sub-wp", "goal-only"};
  std::string local = "cadrl";
  std::vector<int> obstacles = {20};          ///< crowd sizes of generated scenarios
  std::vector<double> speeds = {0.3, 0.5, 1.0};  ///< obstacle speeds [m/s]
  /// Episodes per (size, speed) cell, >= 1. 50: with 10 a success rate is ±15 %, and the
  /// ordering of the arms changed between runs of 10.
  int episodes = 50;
  std::uint64_t seed = 1;
  int jobs = 1;                               ///< worker threads; results do not depend on it
  /// Run only shard shard_index of shard_count (--shard K/N): the (cell, episode) pairs of
  /// the sweep, numbered in sweep order p = 0, 1, ..., go to shard p % N + 1, with every
  /// generator of a pair in the same shard. An episode's record does not depend on N.
  int shard_index = 1;
  int shard_count = 1;
  /// Write every finished episode to <out>/records/ at once (atomically, with a checksum) and
  /// <out>/manifest.json; skip the episodes whose record is already complete (resume).
  /// Refuses an out directory whose manifest names another configuration.
  bool write_records = false;
  /// Test hook standing in for a kill: stop taking new episodes after this many finished in
  /// this run (in-flight ones complete); 0 = run all.
  int max_episodes_this_run = 0;
  /// A progress line on stderr (done / total, rate, ETA), rewritten in place.
  bool progress = false;
  std::string out = "out/main";
  int traces_per_cell = 1;                    ///< episodes per cell whose trace is drawn
  /// Generated crowds keep their yoyo legs this far from the office doors the route goes
  /// through [m] (doors off the route are not kept clear); 0 = off.
  double door_keep_out = 1.0;
  /// Generated crowds: each obstacle waits until the robot first comes within this range of
  /// the point where its leg crosses the route (CrowdOptions::trigger_range) [m]; 0 = every
  /// obstacle moves from t = 0.
  double trigger_range = 3.0;
  /// Scenario files: each episode advances every yoyo / loop obstacle along its cycle by a
  /// seeded random time, uniform in [-phase_jitter, +phase_jitter] seconds (the obstacle
  /// starts, or waits for its watcher, where it would be that much later), so the episodes of
  /// a file differ. 0 = off (every episode runs the file as written). once-obstacles are not
  /// changed.
  double phase_jitter = 2.0;
  SimOptions sim;
  PlannerSettings planners;

  bool IsValid(std::string* error) const;
};

/// Parses "K/N" (whole numbers, 1 <= K <= N) into config->shard_index / shard_count.
/// Throws InputError naming --shard and the text otherwise.
void ParseShard(const std::string& text, ExperimentConfig* config);
/// Whether the (cell, episode) pair numbered `pair` in sweep order belongs to the shard.
bool InShard(const ExperimentConfig& config, std::size_t pair);

/// One (scenario, generator) run.
struct EpisodeRecord {
  int cell = 0;            ///< index into the cells
  int episode = 0;         ///< episode within the cell
  std::string generator;
  int num_obstacles = 0;    ///< requested (generated crowds) or in the file
  int obstacles_placed = 0; ///< dynamic obstacles the episode really had
  double speed = 0.0;       ///< the cell's obstacle speed (the mean when they differ) [m/s]
  /// The obstacle speeds as the scene has them: "0.3", or "0.2-0.8" when they differ.
  std::string speed_label;
  /// The table the cell belongs to: the scene kind of a suite, else the map's name.
  std::string group;
  std::string scenario;
  /// The cell's name in file names: the scenario file's stem, or office_n<N>_v<v>.
  std::string label;
  /// The map the episode ran on: the base map with the scenario's static obstacles.
  std::shared_ptr<const StaticMap> map;
  EpisodeResult result;
  /// A record read back from a record file: its episodes.jsonl / timings.jsonl lines as
  /// stored (map and trace are then empty). Empty for a record this process ran.
  std::string episode_line, timings_line;
};

struct ExperimentResult {
  std::vector<EpisodeRecord> records;
  double wall_time_s = 0.0;
  std::size_t sweep_tasks = 0;  ///< (cell, episode, generator) runs of the whole sweep
  std::size_t shard_tasks = 0;  ///< of them in this shard
  std::size_t skipped = 0;      ///< write_records: shard tasks whose record was complete already
  bool complete = true;         ///< false when max_episodes_this_run stopped the run
};

/// The same motion as `obstacle` (yoyo or loop) advanced by `distance` metres along its cycle
/// (any sign; taken modulo the cycle length): a loop obstacle whose path starts at the
/// advanced position, so that its position s seconds after activation equals the original's
/// at s + distance / speed. once-obstacles and zero-length cycles are returned unchanged.
DynamicObstacle AdvanceAlongCycle(const DynamicObstacle& obstacle, double distance);
/// The scenario with every obstacle advanced by speed x a time uniform in
/// [-max_seconds, max_seconds] drawn from MakeRng(seed, obstacle index, "phase_jitter");
/// max_seconds = 0 returns it unchanged.
Scenario JitterPhases(const Scenario& scenario, double max_seconds, std::uint64_t seed);
/// traces/ file name of a record: <label>_c<cell>_e<episode>_<generator>.svg.
std::string TraceFileName(const EpisodeRecord& record);

/// The SVG picture of a record's trace over its map, titled with the arms, the scenario, the
/// status and the collisions. Throws std::invalid_argument without trace or map.
std::string TraceSvg(const ExperimentConfig& config, const EpisodeRecord& record);
/// Draws a record's trace over its map into <out>/traces/ (nothing without trace or map).
void WriteTrace(const ExperimentConfig& config, const EpisodeRecord& record);

/// The labels of the sweep's cells, in the order of their indices. Throws InputError for bad
/// files or an invalid configuration.
std::vector<std::string> SweepCellLabels(const ExperimentConfig& config);
/// Episode `episode` of cell `cell` of the sweep `config` describes, exactly as RunExperiment
/// runs it: its scenario (into *scenario) and the record's cell fields and map, without result.
/// Only that episode's scenario is generated. Throws InputError for an unknown generator, bad
/// files, or a cell or episode outside the sweep.
EpisodeRecord SweepEpisode(const ExperimentConfig& config, int cell, int episode,
                           const std::string& generator, Scenario* scenario);

/// Runs the whole grid (the shard's part of it). With write_records, `records` holds only
/// the episodes run in this call. Throws InputError for bad files or names.
ExperimentResult RunExperiment(const ExperimentConfig& config);

/// The progress line (without "\r"): done / total episodes, rate [1/s], ETA [s].
std::string ProgressLine(std::size_t done, std::size_t total, double rate, double eta_seconds);

/// Writes episodes.jsonl, summary.json, summary.md and the figures into config.out; the trace
/// pictures are drawn over each record's own map.
void WriteReport(const ExperimentConfig& config, const ExperimentResult& result);

}  // namespace stwp::experiments
