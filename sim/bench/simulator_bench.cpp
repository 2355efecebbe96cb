// Cost of the simulator alone (physics, obstacle motion, sensing, collision checks), reported
// as simulated seconds per wall-clock second ("x_realtime"). The planners are not included.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>

#include "stwp/sim/simulator.hpp"

namespace stwp {
namespace {

std::shared_ptr<const StaticMap> OpenRoom(double size) {
  const int n = static_cast<int>(std::lround(size / 0.05));
  OccupancyGrid g(n, n, 0.05, Vec2::Zero());
  for (int i = 0; i < n; ++i) {
    g.set(i, 0, Cell::kOccupied);
    g.set(i, n - 1, Cell::kOccupied);
    g.set(0, i, Cell::kOccupied);
    g.set(n - 1, i, Cell::kOccupied);
  }
  // A few interior walls so occlusion has something to do.
  for (int k = 1; k <= 3; ++k) {
    for (int y = n / 5; y < 4 * n / 5; ++y) g.set(k * n / 4, y, Cell::kOccupied);
  }
  return StaticMap::Build(g, 0.3);
}

/// N yoyo obstacles crossing a 30 m room at 0.3-1.0 m/s.
Scenario Crowd(int n) {
  Scenario s;
  s.name = "bench-crowd";
  s.start = Vec2(2.0, 15.0);
  s.goal = Vec2(28.0, 15.0);
  s.time_limit = 1e9;
  for (int i = 0; i < n; ++i) {
    DynamicObstacle o;
    o.name = "o" + std::to_string(i);
    o.speed = 0.3 + 0.7 * (i % 8) / 7.0;
    const double x = 3.0 + 24.0 * (i + 0.5) / n;
    o.path = {Vec2(x, 2.0 + (i % 5)), Vec2(x + 0.1 * (i % 3), 28.0 - (i % 7))};
    o.mode = i % 2 ? MotionMode::kYoyo : MotionMode::kLoop;
    s.dynamic_obstacles.push_back(o);
  }
  return s;
}

void BM_SimulatorControlStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool occlusion = state.range(1) != 0;
  const auto map = OpenRoom(30.0);
  const Scenario scenario = Crowd(n);
  SimOptions options;
  options.occlusion = occlusion;
  Simulator sim(options);
  sim.Reset(scenario, map, 1);
  VelocityCommand cmd;
  cmd.v = 0.6;
  cmd.omega = 0.25;  // a 2.4 m circle: never reaches the goal, never leaves the room
  double simulated = 0.0;
  std::size_t sensed = 0;
  for (auto _ : state) {
    const LocalObservation& obs = sim.Observe();
    sensed += obs.obstacles.size();
    const double t0 = sim.time();
    sim.Step(cmd);
    simulated += sim.time() - t0;
    benchmark::DoNotOptimize(obs.obstacles.data());
  }
  state.counters["x_realtime"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["sensed"] = static_cast<double>(sensed) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SimulatorControlStep)
    ->ArgNames({"obstacles", "occlusion"})
    ->Args({0, 0})
    ->Args({20, 0})
    ->Args({20, 1})
    ->Args({100, 0})
    ->Args({100, 1});

/// A whole episode through RunEpisode with a trivial turn-and-drive planner.
class StraightToSubgoal : public LocalPlanner {
 public:
  std::string name() const override { return "straight"; }
  VelocityCommand Act(const LocalObservation& o) override {
    VelocityCommand c;
    const Vec2 d = o.subgoal - o.robot.position;
    const double err = WrapAngle(std::atan2(d.y(), d.x()) - o.robot.yaw);
    c.omega = 2.0 * err;
    c.v = std::abs(err) < 0.5 ? o.params.v_max : 0.0;
    return c;
  }
};

void BM_RunEpisode(benchmark::State& state) {
  const auto map = OpenRoom(30.0);
  Scenario scenario = Crowd(static_cast<int>(state.range(0)));
  scenario.time_limit = 180.0;
  scenario.goal = Vec2(6.5, 15.0);  // stays left of the first interior wall
  StraightToSubgoal planner;
  SimOptions options;
  double simulated = 0.0;
  for (auto _ : state) {
    const EpisodeResult r = RunEpisode(scenario, map, nullptr, &planner, options, 1);
    simulated += r.time;
    benchmark::DoNotOptimize(r.collisions);
  }
  state.counters["x_realtime"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunEpisode)->ArgName("obstacles")->Arg(20);

}  // namespace
}  // namespace stwp
