#pragma once
// The command-line flags that decide an episode of the main experiment (map, scenario source,
// arms' settings, simulator limits), shared by stwp-experiment and stwp-run so that the same
// flags mean the same episode in both.
#include <CLI/CLI.hpp>
#include <vector>

#include "experiment.hpp"

namespace stwp::experiments {

/// Adds --map, --scenario, --suite, --strict, --local, --seed, --door-keep-out,
/// --trigger-range, --phase-jitter, --time-limit, --goal-tolerance, --occlusion,
/// --stuck-after, --no-obstacle-layer, --backend, --ceres-solver, --no-frontend,
/// --final-goal-only, --subgoal-lead and --cadrl-weights, writing into *config. Returns the
/// options (to tell whether any was given).
std::vector<CLI::Option*> AddEpisodeFlags(CLI::App* app, ExperimentConfig* config);

}  // namespace stwp::experiments
