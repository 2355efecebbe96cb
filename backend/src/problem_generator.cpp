#include "stwp/backend/problem_generator.hpp"

#include <cmath>

#include "stwp/backend/initial_path.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/random.hpp"
#include "validation.hpp"

namespace stwp::backend {

using internal::AtLeast;
using internal::Fail;
using internal::NonNegative;
using internal::Positive;
using internal::Str;

bool LineProblemOptions::IsValid(std::string* error) const {
  if (!Positive(min_length, "LineProblemOptions::min_length", error)) return false;
  if (!(std::isfinite(max_length) && max_length >= min_length)) {
    return Fail(error, "LineProblemOptions::max_length", Str(max_length), ">= min_length");
  }
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    return Fail(error, "LineProblemOptions::speed_fraction", Str(speed_fraction), "in (0, 1]");
  }
  if (!(std::isfinite(obstacle_max_speed) && obstacle_max_speed >= obstacle_min_speed)) {
    return Fail(error, "LineProblemOptions::obstacle_max_speed", Str(obstacle_max_speed),
                ">= obstacle_min_speed");
  }
  if (!(max_detour_ratio > 1.0)) {
    return Fail(error, "LineProblemOptions::max_detour_ratio", Str(max_detour_ratio), "> 1");
  }
  return Positive(v_max, "LineProblemOptions::v_max", error) &&
         Positive(a_max, "LineProblemOptions::a_max", error) &&
         Positive(clearance, "LineProblemOptions::clearance", error) &&
         Positive(ts, "LineProblemOptions::ts", error) &&
         NonNegative(control_point_spacing, "LineProblemOptions::control_point_spacing", error) &&
         NonNegative(end_clearance, "LineProblemOptions::end_clearance", error) &&
         AtLeast(obstacles, 0, "LineProblemOptions::obstacles", error) &&
         Positive(obstacle_range, "LineProblemOptions::obstacle_range", error) &&
         NonNegative(obstacle_min_speed, "LineProblemOptions::obstacle_min_speed", error) &&
         Positive(obstacle_radius, "LineProblemOptions::obstacle_radius", error) &&
         AtLeast(max_attempts, 1, "LineProblemOptions::max_attempts", error);
}

namespace {

bool LineHitsObstacle(const StaticMap& map, const Vec2& a, const Vec2& b) {
  const double step = 0.5 * map.inflated.resolution();
  const int m = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 0; k <= m; ++k) {
    if (map.inflated.IsBlockedWorld(a + (b - a) * (static_cast<double>(k) / m))) return true;
  }
  return false;
}

UniformBspline ConstantSpeedLine(const Vec2& start, const Vec2& goal, double ts, double speed) {
  const double length = (goal - start).norm();
  const int segments = std::max(2, static_cast<int>(std::ceil(length / speed / ts)));
  const double span = length / speed / segments;
  const Vec2 v = (goal - start) / (segments * span);
  std::vector<Vec2> samples;
  for (int k = 0; k <= segments; ++k) samples.push_back(start + v * (k * span));
  return UniformBspline::FitCubic(samples, span, v, v, Vec2::Zero(), Vec2::Zero());
}

}  // namespace

RefineProblem GenerateLineProblem(std::shared_ptr<const StaticMap> map,
                                  const LineProblemOptions& options, std::uint64_t seed,
                                  int index) {
  ValidateOrThrow(options, "<generator>", "options");
  if (map == nullptr) throw InputError("<generator>", "map", "null", "a map is required");
  std::mt19937_64 rng = MakeRng(seed, static_cast<std::uint64_t>(index), "refine-problem");
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  const double peak = options.speed_fraction * options.v_max;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    const Vec2 start(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
    if (!map->IsFree(start, options.end_clearance)) continue;
    const double angle = UniformReal(rng, -M_PI, M_PI);
    const double length = UniformReal(rng, options.min_length, options.max_length);
    const Vec2 goal = start + length * Vec2(std::cos(angle), std::sin(angle));
    if (!map->raw.InBoundsWorld(goal) || !map->IsFree(goal, options.end_clearance)) continue;
    if (options.require_obstacle && !LineHitsObstacle(*map, start, goal)) continue;
    const GridPathResult detour = FindGridPath(map->inflated, start, goal, Budget(1.0, 400000));
    if (!detour.ok() || detour.length > options.max_detour_ratio * length) continue;

    RefineProblem problem;
    problem.map = map;
    // A rest-to-rest quintic averages peak / 1.875; a constant-speed line moves at peak.
    const double mean_speed = options.rest_to_rest ? peak / 1.875 : peak;
    const double ts = options.control_point_spacing > 0.0
                          ? options.control_point_spacing / mean_speed
                          : options.ts;
    problem.initial = options.rest_to_rest ? RestToRestLine(start, goal, ts, peak)
                                           : ConstantSpeedLine(start, goal, ts, peak);
    problem.limits.v_max = options.v_max;
    problem.limits.a_max = options.a_max;
    problem.clearance = options.clearance;
    const double duration = problem.initial.duration();
    const Vec2 mid = 0.5 * (start + goal);
    const double keep_out = map->robot_radius + options.obstacle_radius + 0.1;
    int placed = 0;
    for (int tries = 0; placed < options.obstacles && tries < 1000 * (options.obstacles + 1);
         ++tries) {
      const double r = options.obstacle_range * std::sqrt(UniformReal(rng, 0.0, 1.0));
      const double a = UniformReal(rng, -M_PI, M_PI);
      const double heading = UniformReal(rng, -M_PI, M_PI);
      const double speed = UniformReal(rng, options.obstacle_min_speed, options.obstacle_max_speed);
      Obstacle o;
      o.position = mid + r * Vec2(std::cos(a), std::sin(a));
      o.velocity = speed * Vec2(std::cos(heading), std::sin(heading));
      o.radius = options.obstacle_radius;
      if ((o.position - start).norm() < keep_out) continue;
      if ((o.PositionAt(duration) - goal).norm() < keep_out) continue;
      problem.obstacles.push_back(o);
      ++placed;
    }
    if (placed < options.obstacles) continue;
    return problem;
  }
  throw InputError("<generator>", "index", std::to_string(index),
                   "no problem found within max_attempts");
}

}  // namespace stwp::backend
