#include "generate.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "stwp/backend/initial_path.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/random.hpp"

namespace stwp::refine {

namespace fs = std::filesystem;
using backend::PredictedObstacle;
using backend::RefineProblem;

bool GeneratorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) {
      *error = "GeneratorOptions::" + field + " = " + FormatNumber(value) +
               ". Violated constraint: " + rule;
    }
    return false;
  };
  if (map.empty()) {
    if (error != nullptr) *error = "GeneratorOptions::map is empty";
    return false;
  }
  if (count < 1) return fail("count", count, ">= 1");
  if (!(min_length > 0.0)) return fail("min_length", min_length, "> 0");
  if (!(max_length >= min_length)) return fail("max_length", max_length, ">= min_length");
  if (!(v_max > 0.0)) return fail("v_max", v_max, "> 0");
  if (!(a_max > 0.0)) return fail("a_max", a_max, "> 0");
  if (!(clearance > 0.0)) return fail("clearance", clearance, "> 0");
  if (!(robot_radius >= 0.0)) return fail("robot_radius", robot_radius, ">= 0");
  if (!(ts > 0.0)) return fail("ts", ts, "> 0");
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    return fail("speed_fraction", speed_fraction, "in (0, 1]");
  }
  if (!(end_clearance >= 0.0)) return fail("end_clearance", end_clearance, ">= 0");
  if (obstacles < 0) return fail("obstacles", obstacles, ">= 0");
  if (max_attempts < 1) return fail("max_attempts", max_attempts, ">= 1");
  return true;
}

namespace {

bool LineHitsObstacle(const StaticMap& map, const Vec2& a, const Vec2& b) {
  const double step = 0.5 * map.inflated.resolution();
  const int m = static_cast<int>(std::ceil((b - a).norm() / step));
  for (int k = 0; k <= m; ++k) {
    if (map.inflated.IsBlockedWorld(a + (b - a) * (static_cast<double>(k) / m))) return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> GenerateProblems(const GeneratorOptions& options,
                                          const std::string& dir) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("<flags>", "--generate", "", error);
  backend::StaticMapCache cache;
  const auto map = cache.Get(options.map, options.robot_radius);
  fs::create_directories(dir);
  std::error_code ec;
  fs::path map_rel = fs::relative(fs::absolute(options.map), fs::absolute(dir), ec);
  const std::string map_field = ec || map_rel.empty() ? fs::absolute(options.map).string()
                                                      : map_rel.string();
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  std::vector<std::string> files;
  for (int index = 0; index < options.count; ++index) {
    std::mt19937_64 rng = MakeRng(options.seed, static_cast<std::uint64_t>(index), "refine-problem");
    bool found = false;
    for (int attempt = 0; attempt < options.max_attempts && !found; ++attempt) {
      const Vec2 start(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
      if (!map->IsFree(start, options.end_clearance)) continue;
      const double angle = UniformReal(rng, -M_PI, M_PI);
      const double length = UniformReal(rng, options.min_length, options.max_length);
      const Vec2 goal = start + length * Vec2(std::cos(angle), std::sin(angle));
      if (!map->raw.InBoundsWorld(goal) || !map->IsFree(goal, options.end_clearance)) continue;
      if (!LineHitsObstacle(*map, start, goal)) continue;
      if (!FindGridPath(map->inflated, start, goal, Budget(1.0, 400000)).found()) continue;

      // Initial spline: rest-to-rest quintic along the line, peak speed speed_fraction v_max.
      RefineProblem problem;
      problem.map = map;
      problem.initial = backend::RestToRestLine(start, goal, options.ts,
                                                options.speed_fraction * options.v_max);
      problem.limits.v_max = options.v_max;
      problem.limits.a_max = options.a_max;
      problem.clearance = options.clearance;
      for (int i = 0; i < options.obstacles; ++i) {
        // Crosses the initial line at a random time, from a random direction.
        const double tau = UniformReal(rng, 0.2, 0.8);
        const Vec2 meet = problem.initial.Evaluate(tau * problem.initial.duration());
        const double heading = UniformReal(rng, -M_PI, M_PI);
        const double speed = UniformReal(rng, 0.3, 1.0);
        PredictedObstacle o;
        o.velocity = speed * Vec2(std::cos(heading), std::sin(heading));
        o.position = meet - o.velocity * tau * problem.initial.duration();
        o.radius = 0.3;
        problem.obstacles.push_back(o);
      }
      char name[64];
      std::snprintf(name, sizeof(name), "problem_%03d.json", index);
      const std::string path = (fs::path(dir) / name).string();
      SaveRefineProblem(problem, map_field, path,
                        {{"generator", "stwp-refine --generate seed " +
                                           std::to_string(options.seed) + " index " +
                                           std::to_string(index)}});
      files.push_back(path);
      found = true;
    }
    if (!found) {
      throw InputError(options.map, "--generate", std::to_string(index),
                       "no problem found within max_attempts");
    }
  }
  return files;
}

}  // namespace stwp::refine
