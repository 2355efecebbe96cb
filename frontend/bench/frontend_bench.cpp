// stwp-bench-frontend: timed Delaunay graph build and state-time A* with 5, 10, 20 and 50
// obstacles in the sensor window.
//
// Each benchmark cycles through a fixed set of seeded scenes (robot at the origin, target
// 5 m away within +-60 degrees of the heading and clipped to the window, obstacles uniform in
// the 3.5 m window at the paper's speeds 0.3 / 0.5 / 1.0 m/s, 20 % standing still). Besides
// Google Benchmark's mean it reports per-call percentiles of the wall time over all calls
// (p50_ms, p95_ms, max_ms), of the thread CPU time (cpu_p50_ms, cpu_p95_ms; what "on one
// core" means on a shared machine) and what the search did (reached, expansions). The search
// runs with the default options and no wall-clock budget: FrontendOptions' expansion limit
// bounds it.
//
//   build/bin/stwp-bench-frontend --benchmark_filter=PlanFrontend
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/frontend/frontend.hpp"
#include "stwp/sim/office_map.hpp"

namespace stwp {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kScenes = 200;

/// CPU time of the calling thread [s]: unlike the wall clock it does not count the time the
/// thread waits for a core on a busy machine.
std::vector<FrontendQuery> MakeScenes(int num_obstacles) {
  const FrontendOptions opt;
  std::vector<FrontendQuery> scenes;
  for (int s = 0; s < kScenes; ++s) {
    auto rng = MakeRng(1234, static_cast<std::uint64_t>(s * 1000 + num_obstacles), "bench");
    FrontendQuery q;
    q.robot.position = Vec2::Zero();
    q.robot.yaw = 0.0;
    const double ta = UniformReal(rng, -kPi / 3, kPi / 3);
    q.target = 5.0 * Vec2(std::cos(ta), std::sin(ta));
    const double keep_out = RobotParams().radius + 0.3 + opt.search.safety_margin + 0.2;
    while (static_cast<int>(q.obstacles.size()) < num_obstacles) {
      const double r = RobotParams().sensing_range * std::sqrt(UniformReal(rng, 0.0, 1.0));
      const double a = UniformReal(rng, -kPi, kPi);
      const Vec2 p = r * Vec2(std::cos(a), std::sin(a));
      if (p.norm() < keep_out) continue;
      static const double kSpeeds[] = {0.0, 0.3, 0.5, 1.0, 0.3};
      const double speed = kSpeeds[UniformIndex(rng, 5)];
      const double h = UniformReal(rng, -kPi, kPi);
      Obstacle o;
      o.id = static_cast<int>(q.obstacles.size());
      o.position = p;
      o.velocity = speed * Vec2(std::cos(h), std::sin(h));
      o.radius = 0.3;
      q.obstacles.push_back(o);
    }
    scenes.push_back(q);
  }
  return scenes;
}

void Report(benchmark::State& state, const std::vector<double>& wall,
            const std::vector<double>& cpu, int reached, double expansions, int calls) {
  const Summary w = Summarize(wall), c = Summarize(cpu);
  state.counters["p50_ms"] = w.p50 * 1e3;
  state.counters["p95_ms"] = w.p95 * 1e3;
  state.counters["max_ms"] = w.max * 1e3;
  state.counters["cpu_p50_ms"] = c.p50 * 1e3;
  state.counters["cpu_p95_ms"] = c.p95 * 1e3;
  state.counters["reached"] = calls > 0 ? static_cast<double>(reached) / calls : 0.0;
  state.counters["expansions"] = calls > 0 ? expansions / calls : 0.0;
}

void BM_PlanFrontend(benchmark::State& state) {
  const auto scenes = MakeScenes(static_cast<int>(state.range(0)));
  const FrontendOptions opt;
  std::vector<double> wall, cpu;
  int i = 0, reached = 0;
  double expansions = 0;
  for (auto _ : state) {
    const FrontendQuery& q = scenes[static_cast<std::size_t>(i++ % kScenes)];
    Stopwatch watch;
    const double cpu0 = ThreadCpuSeconds();
    const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
    cpu.push_back(ThreadCpuSeconds() - cpu0);
    wall.push_back(watch.Seconds());
    reached += r.status == FrontendStatus::kReached;
    expansions += r.expansions;
    benchmark::DoNotOptimize(r.path.data());
  }
  Report(state, wall, cpu, reached, expansions, i);
}
BENCHMARK(BM_PlanFrontend)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2000);

// The office map: robot at random free poses (clear of walls), target 2-6 m away in free
// space and in line of sight (as a landmark of the global path usually is), obstacles
// uniform over the free part of the sensing disc. Walls are checked against the ESDF on
// every drive.
struct OfficeScenes {
  std::shared_ptr<const StaticMap> map;
  std::vector<FrontendQuery> queries;
};

OfficeScenes MakeOfficeScenes(int num_obstacles) {
  const FrontendOptions opt;
  OfficeScenes out;
  out.map = StaticMap::Build(MakeOfficeMap(), RobotParams().radius);
  const StaticMap& map = *out.map;
  const Vec2 lo = map.raw.min_corner(), hi = map.raw.max_corner();
  for (int s = 0; s < kScenes; ++s) {
    auto rng = MakeRng(4321, static_cast<std::uint64_t>(s * 1000 + num_obstacles), "office");
    FrontendQuery q;
    do {
      q.robot.position = Vec2(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
    } while (!map.IsFree(q.robot.position, 0.2));
    q.robot.yaw = UniformReal(rng, -kPi, kPi);
    auto visible = [&](const Vec2& a, const Vec2& b) {
      const int n = static_cast<int>(std::ceil((b - a).norm() / 0.02));
      for (int k = 0; k <= n; ++k) {
        if (!map.IsFree(a + (b - a) * (static_cast<double>(k) / n), 0.0)) return false;
      }
      return true;
    };
    do {
      const double a = UniformReal(rng, -kPi, kPi), d = UniformReal(rng, 2.0, 6.0);
      q.target = q.robot.position + d * Vec2(std::cos(a), std::sin(a));
    } while (!map.IsFree(q.target, 0.1) || !visible(q.robot.position, q.target));
    int guard = 0;
    while (static_cast<int>(q.obstacles.size()) < num_obstacles && ++guard < 100000) {
      const double r = RobotParams().sensing_range * std::sqrt(UniformReal(rng, 0.0, 1.0));
      const double a = UniformReal(rng, -kPi, kPi);
      const Vec2 p = q.robot.position + r * Vec2(std::cos(a), std::sin(a));
      if (r < 0.9 || map.esdf.Distance(p) < 0.3) continue;
      static const double kSpeeds[] = {0.0, 0.3, 0.5, 1.0, 0.3};
      const double speed = kSpeeds[UniformIndex(rng, 5)];
      const double h = UniformReal(rng, -kPi, kPi);
      Obstacle o;
      o.id = static_cast<int>(q.obstacles.size());
      o.position = p;
      o.velocity = speed * Vec2(std::cos(h), std::sin(h));
      q.obstacles.push_back(o);
    }
    q.map = out.map.get();
    out.queries.push_back(q);
  }
  return out;
}

void BM_PlanFrontendOffice(benchmark::State& state) {
  const OfficeScenes scenes = MakeOfficeScenes(static_cast<int>(state.range(0)));
  const FrontendOptions opt;
  std::vector<double> wall, cpu;
  int i = 0, reached = 0;
  double expansions = 0;
  for (auto _ : state) {
    const FrontendQuery& q = scenes.queries[static_cast<std::size_t>(i++ % kScenes)];
    Stopwatch watch;
    const double cpu0 = ThreadCpuSeconds();
    const FrontendResult r = PlanFrontend(q, RobotParams(), opt);
    cpu.push_back(ThreadCpuSeconds() - cpu0);
    wall.push_back(watch.Seconds());
    reached += r.status == FrontendStatus::kReached;
    expansions += r.expansions;
    benchmark::DoNotOptimize(r.path.data());
  }
  Report(state, wall, cpu, reached, expansions, i);
}
BENCHMARK(BM_PlanFrontendOffice)
    ->Arg(0)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2000);

void BM_GraphBuild(benchmark::State& state) {
  const auto scenes = MakeScenes(static_cast<int>(state.range(0)));
  const FrontendOptions opt;
  std::vector<double> wall, cpu;
  int i = 0;
  TimedDelaunayGraph graph;
  for (auto _ : state) {
    const FrontendQuery& q = scenes[static_cast<std::size_t>(i++ % kScenes)];
    Stopwatch watch;
    const double cpu0 = ThreadCpuSeconds();
    graph.Build(q.robot, q.target, q.obstacles, RobotParams(), opt.graph);
    cpu.push_back(ThreadCpuSeconds() - cpu0);
    wall.push_back(watch.Seconds());
    benchmark::DoNotOptimize(graph.num_slices());
  }
  Report(state, wall, cpu, 0, 0, i);
}
BENCHMARK(BM_GraphBuild)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(2000);

}  // namespace
}  // namespace stwp

BENCHMARK_MAIN();
