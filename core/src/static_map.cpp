#include "stwp/core/static_map.hpp"

#include <cmath>

namespace stwp {

std::shared_ptr<const StaticMap> StaticMap::Build(OccupancyGrid raw, double robot_radius) {
  if (!std::isfinite(robot_radius) || robot_radius < 0.0) {
    throw InputError("<static map>", "robot_radius", FormatNumber(robot_radius),
                     "must be finite and >= 0");
  }
  if (raw.empty()) throw InputError("<static map>", "raw", "", "empty occupancy grid");
  auto map = std::make_shared<StaticMap>();
  map->robot_radius = robot_radius;
  map->inflated = raw.Inflated(robot_radius);
  map->esdf.Recompute(raw);
  map->esdf_inflated.Recompute(map->inflated);
  map->raw = std::move(raw);
  return map;
}

}  // namespace stwp
