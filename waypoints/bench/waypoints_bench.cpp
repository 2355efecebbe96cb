// stwp-bench-waypoints: the whole ST-WP mid-planner cycle (front-end + back-end + subgoal).
//
//   StWpCycle/<backend>/<obstacles>: SpatioTemporalWaypoints::PlanMid plus the subgoal on
//     the office map, robot in a random free spot, mid target 5 m away, 0 / 10 / 20 observed
//     obstacles. 100 seeded scenes, cycled.
//
// Each reports the percentiles of the wall time (p50_ms, p95_ms) and of the thread CPU time
// (cpu_p50_ms, cpu_p95_ms), of the front-end's and the back-end's share (frontend_p50_ms, ...),
// and what came out: success (a checked trajectory), iterations (per refinement), smoothness
// (the final jerk cost, mean).
//
//   build/bin/stwp-bench-waypoints --benchmark_filter=StWpCycle/ceres
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/sim/office_map.hpp"
#include "stwp/waypoints/st_wp.hpp"

namespace stwp {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<const StaticMap> OfficeMap() {
  static const std::shared_ptr<const StaticMap> map = StaticMap::Build(MakeOfficeMap(), 0.3);
  return map;
}

struct CycleScene {
  WaypointQuery query;
  Vec2 target;
};

const std::vector<CycleScene>& CycleScenes(int obstacles) {
  static std::map<int, std::vector<CycleScene>> cache;
  auto it = cache.find(obstacles);
  if (it != cache.end()) return it->second;
  const auto map = OfficeMap();
  std::vector<CycleScene> scenes;
  auto rng = MakeRng(99, static_cast<std::uint64_t>(obstacles), "stwp-cycle");
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  while (scenes.size() < 100) {
    CycleScene s;
    s.query.robot.position =
        Vec2(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
    if (!map->IsFree(s.query.robot.position, 0.2)) continue;
    const double heading = UniformReal(rng, -kPi, kPi);
    s.query.robot.yaw = heading;
    s.query.robot.velocity = 0.5 * Vec2(std::cos(heading), std::sin(heading));
    const double ta = heading + UniformReal(rng, -kPi / 3, kPi / 3);
    s.target = s.query.robot.position + 5.0 * Vec2(std::cos(ta), std::sin(ta));
    if (!map->raw.InBoundsWorld(s.target) || !map->IsFree(s.target, 0.2)) continue;
    static const double kSpeeds[] = {0.3, 0.5, 1.0};
    while (static_cast<int>(s.query.obstacles.size()) < obstacles) {
      const double r = 3.5 * std::sqrt(UniformReal(rng, 0.0, 1.0));
      const double a = UniformReal(rng, -kPi, kPi);
      Obstacle o;
      o.id = static_cast<int>(s.query.obstacles.size());
      o.position = s.query.robot.position + r * Vec2(std::cos(a), std::sin(a));
      if ((o.position - s.query.robot.position).norm() < 1.0) continue;
      const double h = UniformReal(rng, -kPi, kPi);
      o.velocity = kSpeeds[UniformIndex(rng, 3)] * Vec2(std::cos(h), std::sin(h));
      s.query.obstacles.push_back(o);
    }
    scenes.push_back(s);
  }
  return cache[obstacles] = scenes;
}

void BM_StWpCycle(benchmark::State& state, const std::string& backend) {
  SpatioTemporalWaypointsOptions o;
  StwpBackendFromString(backend, &o.backend);
  SpatioTemporalWaypoints generator(o);
  generator.Reset(OfficeMap(), OfficeStart(), OfficeGoal());
  const std::vector<CycleScene>& scenes = CycleScenes(static_cast<int>(state.range(0)));
  SubgoalSelector selector(o.subgoal);
  std::vector<double> wall, cpu, front, back;
  int calls = 0, success = 0;
  double iterations = 0.0, smoothness = 0.0;
  size_t k = 0;
  for (auto _ : state) {
    const CycleScene& s = scenes[k++ % scenes.size()];
    const Stopwatch watch;
    const double c0 = ThreadCpuSeconds();
    const bool ok = generator.PlanMid(s.query, s.target);
    const Subgoal sg = selector.Select(generator.trajectory(), s.query.robot.position, OfficeGoal(),
                                       0.0, OfficeMap().get());
    cpu.push_back(ThreadCpuSeconds() - c0);
    wall.push_back(watch.Seconds());
    benchmark::DoNotOptimize(sg.point.data());
    front.push_back(generator.last_mid_plan().frontend_time_s);
    back.push_back(generator.last_mid_plan().backend_time_s);
    ++calls;
    success += ok;
    iterations += generator.last_mid_plan().refine_iterations;
    smoothness += generator.last_refine().final_cost.smoothness;
  }
  state.counters["p50_ms"] = 1e3 * Percentile(wall, 0.5);
  state.counters["p95_ms"] = 1e3 * Percentile(wall, 0.95);
  state.counters["cpu_p50_ms"] = 1e3 * Percentile(cpu, 0.5);
  state.counters["cpu_p95_ms"] = 1e3 * Percentile(cpu, 0.95);
  state.counters["success"] = calls > 0 ? static_cast<double>(success) / calls : 0.0;
  state.counters["iterations"] = calls > 0 ? iterations / calls : 0.0;
  state.counters["smoothness"] = calls > 0 ? smoothness / calls : 0.0;
  state.counters["frontend_p95_ms"] = 1e3 * Percentile(front, 0.95);
  state.counters["backend_p95_ms"] = 1e3 * Percentile(back, 0.95);
  state.counters["frontend_p50_ms"] = 1e3 * Percentile(front, 0.5);
  state.counters["backend_p50_ms"] = 1e3 * Percentile(back, 0.5);
}

void RegisterAll() {
  for (const char* backend : {"ceres", "ipopt", "none"}) {
    benchmark::RegisterBenchmark((std::string("StWpCycle/") + backend).c_str(), BM_StWpCycle,
                                 backend)
        ->Arg(0)
        ->Arg(10)
        ->Arg(20)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace
}  // namespace stwp

int main(int argc, char** argv) {
  stwp::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
