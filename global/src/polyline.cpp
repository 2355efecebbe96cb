#include "stwp/global/polyline.hpp"

#include <cmath>

namespace stwp {

double PolylineLength(const std::vector<Vec2>& points) {
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

std::vector<Vec2> ResamplePolyline(const std::vector<Vec2>& points, double spacing) {
  if (points.size() < 2 || !(spacing > 0.0) || !std::isfinite(spacing)) return points;
  std::vector<Vec2> out;
  out.push_back(points.front());
  double next = spacing;  // arc length of the next output point
  double covered = 0.0;   // arc length at points[i - 1]
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Vec2 a = points[i - 1], b = points[i];
    const double len = (b - a).norm();
    while (len > 0.0 && next <= covered + len) {
      out.push_back(a + (b - a) * ((next - covered) / len));
      next += spacing;
    }
    covered += len;
  }
  if ((out.back() - points.back()).norm() > 1e-9 * spacing) out.push_back(points.back());
  return out;
}

}  // namespace stwp
