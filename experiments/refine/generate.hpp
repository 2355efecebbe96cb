#pragma once
// Generator of refinement problems of the EGO-Planner benchmark's kind: on a map, a start
// and a goal 4-7 m apart in free space whose straight line runs through obstacles (and a
// detour exists), the initial spline a rest-to-rest quintic along that line sampled every ts
// and fitted as a cubic B-spline; optionally moving obstacles that cross the line.
#include <cstdint>
#include <string>
#include <vector>

#include "stwp/backend/problem_io.hpp"

namespace stwp::refine {

struct GeneratorOptions {
  std::string map;              ///< map_server YAML
  int count = 200;              ///< problems to write; >= 1
  std::uint64_t seed = 1;       ///< every problem derives its generator from (seed, index)
  double min_length = 4.0;      ///< start-goal distance range [m]; 0 < min <= max
  double max_length = 7.0;
  double v_max = 1.0;           ///< limits written into the problem
  double a_max = 1.0;
  double clearance = 0.5;       ///< s_f written into the problem
  double robot_radius = 0.3;    ///< written into the problem; the map is inflated by it
  double ts = 0.4;              ///< knot span [s] (control point distance 0.4 m / v_max)
  double speed_fraction = 0.8;  ///< peak speed of the initial quintic / v_max; (0, 1]
  double end_clearance = 0.2;   ///< start/goal clearance from the walls [m]
  int obstacles = 0;            ///< moving obstacles crossing the initial line
  int max_attempts = 100000;    ///< rejection-sampling attempts per problem

  bool IsValid(std::string* error) const;
};

/// Writes problem_000.json ... into `dir` (created); returns the file paths. Throws
/// InputError for invalid options, an unreadable map or when no problem can be found.
std::vector<std::string> GenerateProblems(const GeneratorOptions& options,
                                          const std::string& dir);

}  // namespace stwp::refine
