#include "stwp/backend/initial_path.hpp"

#include <algorithm>
#include <cmath>

namespace stwp::backend {

UniformBspline SplineFromTimedPath(const std::vector<Vec2>& points,
                                   const std::vector<double>& times, double ts, const Vec2& v0,
                                   const Vec2& a0) {
  if (points.size() < 2 || points.size() != times.size()) {
    throw InputError("<timed path>", "points", std::to_string(points.size()),
                     "need >= 2 points and one time per point");
  }
  if (!(std::isfinite(ts) && ts > 0.0)) {
    throw InputError("<timed path>", "ts", FormatNumber(ts), "must be finite and > 0");
  }
  for (size_t k = 1; k < times.size(); ++k) {
    if (!(times[k] > times[k - 1])) {
      throw InputError("<timed path>", "times[" + std::to_string(k) + "]", FormatNumber(times[k]),
                       "times must increase strictly");
    }
  }
  const double duration = times.back() - times.front();
  const int segments = std::max(2, static_cast<int>(std::round(duration / ts)));
  const double span = duration / segments;
  std::vector<Vec2> samples;
  samples.reserve(segments + 1);
  size_t seg = 0;
  for (int k = 0; k <= segments; ++k) {
    const double t = times.front() + (k == segments ? duration : k * span);
    while (seg + 2 < times.size() && times[seg + 1] < t) ++seg;
    const double u = std::clamp((t - times[seg]) / (times[seg + 1] - times[seg]), 0.0, 1.0);
    samples.push_back(points[seg] + u * (points[seg + 1] - points[seg]));
  }
  return UniformBspline::FitCubic(samples, span, v0, Vec2::Zero(), a0, Vec2::Zero());
}

UniformBspline RestToRestLine(const Vec2& start, const Vec2& goal, double ts, double peak_speed) {
  if (!(std::isfinite(ts) && ts > 0.0)) {
    throw InputError("<line>", "ts", FormatNumber(ts), "must be finite and > 0");
  }
  if (!(std::isfinite(peak_speed) && peak_speed > 0.0)) {
    throw InputError("<line>", "peak_speed", FormatNumber(peak_speed), "must be finite and > 0");
  }
  const double length = (goal - start).norm();
  const double duration = std::max(1.875 * length / peak_speed, 2.0 * ts);
  const int segments = std::max(2, static_cast<int>(std::ceil(duration / ts)));
  const double span = duration / segments;
  std::vector<Vec2> samples;
  for (int k = 0; k <= segments; ++k) {
    const double tau = static_cast<double>(k) / segments;
    const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    samples.push_back(start + s * (goal - start));
  }
  return UniformBspline::FitCubic(samples, span, Vec2::Zero(), Vec2::Zero(), Vec2::Zero(),
                                  Vec2::Zero());
}

}  // namespace stwp::backend
