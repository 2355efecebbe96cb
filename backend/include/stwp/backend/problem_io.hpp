#pragma once
// Refinement problems as JSON files (the stwp-refine format, comparable with EGO-Planner's
// rebound optimiser):
//   {
//     "map": "map1/map.yaml",          map_server YAML, relative to this file or absolute
//     "ts": 0.4,                       knot span [s], > 0
//     "control_points": [[x, y], ...], the initial cubic B-spline, >= 4 points
//     "obstacles": [{"p": [x, y], "v": [vx, vy], "r": 0.3}, ...],   optional; v defaults
//                                      to [0, 0], r to 0.3; constant velocity from t = 0
//     "limits": {"v_max": 1.0, "a_max": 1.0},   optional, each defaults to 1
//     "clearance": 0.5,                optional s_f [m]
//     "robot_radius": 0.3              optional [m]
//   }
// Unknown fields are ignored (so files may carry their own metadata, e.g. a seed).
#include <map>
#include <memory>
#include <string>

#include "stwp/backend/refine_problem.hpp"

namespace stwp::backend {

/// Loads each map (and builds its StaticMap) once per (canonical path, robot radius).
class StaticMapCache {
 public:
  /// Throws InputError from the map reader.
  std::shared_ptr<const StaticMap> Get(const std::string& yaml_path, double robot_radius);

 private:
  std::map<std::pair<std::string, double>, std::shared_ptr<const StaticMap>> maps_;
};

struct LoadedProblem {
  RefineProblem problem;
  std::string map_path;  ///< resolved path of the map YAML
};

/// Parses a problem file. Throws InputError naming the file, the field (e.g.
/// "control_points[3][1]") and the value for malformed JSON, a missing or mistyped field, a
/// non-finite or out-of-range number, or an unreadable map.
LoadedProblem LoadRefineProblem(const std::string& path, StaticMapCache* cache);
/// Same from text; relative map paths are resolved against base_dir; `source` names the
/// input in messages.
LoadedProblem ParseRefineProblem(const std::string& json_text, const std::string& source,
                                 const std::string& base_dir, StaticMapCache* cache);

/// Writes `problem` in the format above with "map" written as `map_field` verbatim; extra
/// top-level string fields can be added through `extra` (e.g. {"generator", "..."}).
void SaveRefineProblem(const RefineProblem& problem, const std::string& map_field,
                       const std::string& path,
                       const std::map<std::string, std::string>& extra = {});

}  // namespace stwp::backend
