#pragma once
// Seeded test scenes for the back-end tests: an open room with rectangular wall blocks, and
// problems whose initial spline is a straight rest-to-rest line through them.
#include <memory>
#include <random>
#include <vector>

#include "stwp/backend/initial_path.hpp"
#include "stwp/backend/refine_problem.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp::backend::testing {

struct Box {
  Vec2 lo, hi;
};

/// A width x height room (walls on the border) with the given blocks, 0.05 m cells.
inline std::shared_ptr<const StaticMap> MakeRoom(double width, double height,
                                                 const std::vector<Box>& boxes,
                                                 double robot_radius = 0.3) {
  const double res = 0.05;
  OccupancyGrid grid(static_cast<int>(width / res), static_cast<int>(height / res), res,
                     Vec2::Zero());
  for (int ix = 0; ix < grid.width(); ++ix) {
    grid.set(ix, 0, Cell::kOccupied);
    grid.set(ix, grid.height() - 1, Cell::kOccupied);
  }
  for (int iy = 0; iy < grid.height(); ++iy) {
    grid.set(0, iy, Cell::kOccupied);
    grid.set(grid.width() - 1, iy, Cell::kOccupied);
  }
  for (const Box& b : boxes) {
    grid.FillPolygon({b.lo, Vec2(b.hi.x(), b.lo.y()), b.hi, Vec2(b.lo.x(), b.hi.y())});
  }
  return StaticMap::Build(std::move(grid), robot_radius);
}

/// A problem on `map` with a straight initial line start -> goal.
inline RefineProblem LineProblem(std::shared_ptr<const StaticMap> map, const Vec2& start,
                                 const Vec2& goal, double ts = 0.4, double peak_speed = 0.8) {
  RefineProblem p;
  p.map = std::move(map);
  p.initial = RestToRestLine(start, goal, ts, peak_speed);
  return p;
}

/// Seeded scene: a 12 x 8 m room with one or two wall blocks (at least 2.2 m apart) and a
/// straight line from left to right through the first, plus `num_obstacles` moving discs
/// that cross the line at evenly spread times. Same seed -> same scene.
inline RefineProblem SeededScene(std::uint64_t seed, int num_obstacles) {
  std::mt19937_64 rng = MakeRng(seed, 0, "backend-test-scene");
  std::vector<Box> boxes;
  const double cx = UniformReal(rng, 4.5, 6.0), cy = UniformReal(rng, 3.5, 4.5);
  const double hw = UniformReal(rng, 0.2, 0.6), hh = UniformReal(rng, 0.4, 1.2);
  boxes.push_back({Vec2(cx - hw, cy - hh), Vec2(cx + hw, cy + hh)});
  if (UniformReal(rng, 0.0, 1.0) < 0.5) {
    const double cx2 = cx + hw + UniformReal(rng, 2.2, 2.8), cy2 = UniformReal(rng, 3.0, 5.0);
    boxes.push_back({Vec2(cx2 - 0.25, cy2 - 0.5), Vec2(cx2 + 0.25, cy2 + 0.5)});
  }
  auto map = MakeRoom(12.0, 8.0, boxes);
  const Vec2 start(UniformReal(rng, 1.5, 2.5), UniformReal(rng, 3.0, 5.0));
  const Vec2 goal(UniformReal(rng, 10.0, 10.8), UniformReal(rng, 3.0, 5.0));
  RefineProblem p = LineProblem(map, start, goal);
  // The first and last three control points are fixed, so the robot sits near the start
  // and the goal for a while: obstacles that sweep over those spots then are rejected.
  const double duration = p.initial.duration();
  auto sweeps_an_end = [&](const Obstacle& o) {
    const double keep_out = map->robot_radius + o.radius + 0.7;
    for (double t = 0.0; t <= 2.5; t += 0.1) {
      if ((o.PositionAt(t) - start).norm() < keep_out) return true;
      if ((o.PositionAt(duration - t) - goal).norm() < keep_out) return true;
    }
    return false;
  };
  for (int i = 0; i < num_obstacles; ++i) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double tau = (i + 1.0) / (num_obstacles + 1.0) + UniformReal(rng, -0.05, 0.05);
      const double t = tau * duration;
      const Vec2 meet = p.initial.Evaluate(t);
      const double heading = UniformReal(rng, 0.25 * M_PI, 0.75 * M_PI) *
                             (UniformReal(rng, 0.0, 1.0) < 0.5 ? 1.0 : -1.0);
      Obstacle o;
      o.velocity = UniformReal(rng, 0.3, 0.6) * Vec2(std::cos(heading), std::sin(heading));
      o.position = meet - o.velocity * t;
      o.radius = 0.3;
      if (sweeps_an_end(o)) continue;
      p.obstacles.push_back(o);
      break;
    }
  }
  return p;
}

}  // namespace stwp::backend::testing
