#include "stwp/core/static_map.hpp"

#include <algorithm>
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

bool StaticMap::SegmentClear(const Vec2& a, const Vec2& b, double clearance) const {
  const double step = 0.5 * esdf.resolution();
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 1; k <= n; ++k) {
    if (esdf.Distance(a + (b - a) * (static_cast<double>(k) / n)) < clearance) return false;
  }
  return true;
}

double StaticMap::SightClearance(const Vec2& from, double wanted) const {
  return std::max(0.0, std::min(wanted, esdf.Distance(from)));
}

}  // namespace stwp
