#pragma once
// The main experiment (paper §IV): every waypoint generator on the same seeded scenarios
// (N dynamic obstacles x speed v on a map), followed by the same local planner in the
// simulator; per-episode metrics, a summary table and pictures.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planners.hpp"
#include "stwp/core/simulator.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp::experiments {

struct ExperimentConfig {
  std::string map = "builtin:office";         ///< "builtin:office" or a map_server YAML
  std::vector<std::string> scenario_files;    ///< arena/stwp scenario files; empty = generate
  std::vector<std::string> generators = {"st-wp", "sh-wp", "sub-wp"};
  std::string local = "cadrl";
  std::vector<int> obstacles = {20};          ///< crowd sizes of generated scenarios
  std::vector<double> speeds = {0.3, 0.5, 1.0};  ///< obstacle speeds [m/s]
  int episodes = 10;                          ///< episodes per (size, speed) cell, >= 1
  std::uint64_t seed = 1;
  int jobs = 1;                               ///< worker threads; results do not depend on it
  std::string out = "out/main";
  int traces_per_cell = 1;                    ///< episodes per cell whose trace is drawn
  /// Generated crowds keep their yoyo legs this far from the office doors [m]; 0 = off.
  double door_keep_out = 1.0;
  SimOptions sim;
  PlannerSettings planners;

  bool IsValid(std::string* error) const;
};

/// One (scenario, generator) run.
struct EpisodeRecord {
  int cell = 0;            ///< index into the cells
  int episode = 0;         ///< episode within the cell
  std::string generator;
  int num_obstacles = 0;
  double speed = 0.0;
  std::string scenario;
  /// The map the episode ran on: the base map with the scenario's static obstacles.
  std::shared_ptr<const StaticMap> map;
  EpisodeResult result;
};

struct ExperimentResult {
  std::vector<EpisodeRecord> records;
  double wall_seconds = 0.0;
};

/// Runs the whole grid. Throws InputError for bad files or names.
ExperimentResult RunExperiment(const ExperimentConfig& config);

/// Writes episodes.jsonl, summary.json, summary.md and the figures into config.out; the trace
/// pictures are drawn over each record's own map.
void WriteReport(const ExperimentConfig& config, const ExperimentResult& result);

}  // namespace stwp::experiments
