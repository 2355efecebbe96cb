#pragma once
// Writes seeded problems (backend::GenerateLineProblem) as JSON files for stwp-refine.
#include <cstdint>
#include <string>
#include <vector>

#include "stwp/backend/problem_generator.hpp"

namespace stwp::refine {

struct GeneratorOptions {
  std::string map;                      ///< map_server YAML
  int count = 200;                      ///< problems to write; >= 1
  std::uint64_t seed = 1;               ///< problem i is GenerateLineProblem(map, problem, seed, i)
  double robot_radius = 0.3;            ///< the map is inflated by it; written into the files
  backend::LineProblemOptions problem;  ///< defaults: the EGO-Planner benchmark's kind
};

/// Writes problem_000.json ... into `dir` (created), the map path relative to `dir`.
/// Returns the file paths. Throws InputError for invalid options or an unreadable map.
std::vector<std::string> GenerateProblems(const GeneratorOptions& options, const std::string& dir);

}  // namespace stwp::refine
