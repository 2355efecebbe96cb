// stwp-bench-backend: B-spline refinement (Ceres with each solver choice vs Ipopt). The whole
// ST-WP mid-planner cycle (front-end + back-end + subgoal) is in stwp-bench-waypoints.
//
//   Horizon/<solver>/<obstacles>: a 3 s horizon on the built-in office map, 33 control
//     points (ts = 0.1 s, 0.6 m/s), a straight initial line through furniture or walls with
//     a grid detour at most 1.2 times as long (so it fits the 3 s at v_max), 0 / 10 / 20
//     moving obstacles (0.3-1.0 m/s) within 3.5 m. 50 seeded problems, cycled.
//   Map1/<solver>: the 200 EGO-Planner-style problems on map1 (4-7 m, straight line through
//     obstacles, v_max = a_max = 1, clearance 0.5, robot radius 0.3, control points 0.4 m
//     apart as EGO-Planner's own), the same ones
//     `stwp-refine --generate DIR --count 200 --seed 1 --map map1/map.yaml` writes. Skipped
//     without the shared data.
//   Map1Fine/<solver>: the same 200 lines at a 0.4 s knot span (`--spacing 0 --ts 0.4`):
//     control points 0.17 m apart on average, twice as many.
//   Pairs/<problems>: the collision pairs of the initial control polygons alone (the
//     windowed grid searches of CollisionPairBuilder::AddPairs, one builder per map as in a
//     refiner), on the Horizon/0 or Map1 problems; CPU time per polygon, counters per polygon:
//     expansions, pairs, runs without a detour.
//
// Each reports, over all calls, the percentiles of the wall time (p50_ms, p95_ms) and of the
// thread CPU time (cpu_p50_ms, cpu_p95_ms: what "on one core" means on a shared machine),
// and what came out: success (refined spline passed the dense check), collision_free,
// iterations (per refinement), smoothness (final jerk cost, mean).
//
//   build/bin/stwp-bench-backend --benchmark_filter=Map1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stwp/backend/ceres_refiner.hpp"
#include "stwp/backend/collision_pairs.hpp"
#include "stwp/backend/ipopt_refiner.hpp"
#include "stwp/backend/problem_generator.hpp"
#include "stwp/backend/problem_io.hpp"
#include "stwp/backend/trajectory_check.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/sim/office_map.hpp"

namespace stwp::backend {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<const StaticMap> OfficeMap() {
  static const std::shared_ptr<const StaticMap> map = StaticMap::Build(MakeOfficeMap(), 0.3);
  return map;
}

std::string Map1Path() { return std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/map.yaml"; }

const std::vector<RefineProblem>& HorizonProblems(int obstacles) {
  static std::map<int, std::vector<RefineProblem>> cache;
  auto it = cache.find(obstacles);
  if (it != cache.end()) return it->second;
  LineProblemOptions o;
  o.rest_to_rest = false;
  o.speed_fraction = 0.6;
  o.min_length = o.max_length = 1.8;  // 3 s at 0.6 m/s: room for a detour within v_max
  o.control_point_spacing = 0.0;  // the knot span below
  o.ts = 0.1;
  o.max_detour_ratio = 1.2;  // the detour fits the fixed 3 s at v_max
  o.obstacles = obstacles;
  std::vector<RefineProblem> problems;
  for (int i = 0; i < 50; ++i) problems.push_back(GenerateLineProblem(OfficeMap(), o, 7, i));
  return cache[obstacles] = problems;
}

const std::vector<RefineProblem>* Map1Problems(bool fine) {
  static std::map<bool, std::vector<RefineProblem>> cache;
  auto it = cache.find(fine);
  if (it == cache.end()) {
    std::vector<RefineProblem> problems;
    if (std::filesystem::exists(Map1Path())) {
      StaticMapCache maps;
      const auto map = maps.Get(Map1Path(), 0.3);
      LineProblemOptions o;
      if (fine) o.control_point_spacing = 0.0;  // o.ts = 0.4 s
      for (int i = 0; i < 200; ++i) problems.push_back(GenerateLineProblem(map, o, 1, i));
    }
    it = cache.emplace(fine, std::move(problems)).first;
  }
  return it->second.empty() ? nullptr : &it->second;
}

std::unique_ptr<BsplineRefiner> MakeRefiner(const std::string& name) {
  if (name == "ipopt") return std::make_unique<IpoptRefiner>();
  if (name == "ipopt_lbfgs") {
    IpoptRefiner::Options o;
    o.exact_hessian = false;
    return std::make_unique<IpoptRefiner>(o);
  }
  CeresRefiner::Options o;
  if (name == "per_term") {
    o.block_layout = CeresBlockLayout::kPerTerm;
  } else if (name == "per_window") {
    o.block_layout = CeresBlockLayout::kPerWindow;
  } else if (!CeresMethodFromString(name, &o.method)) {
    return nullptr;
  }
  return std::make_unique<CeresRefiner>(o);
}

void Report(benchmark::State& state, std::vector<double> wall, std::vector<double> cpu, int calls,
            int success, int free, double iterations, double smoothness) {
  state.counters["p50_ms"] = 1e3 * Percentile(wall, 0.5);
  state.counters["p95_ms"] = 1e3 * Percentile(wall, 0.95);
  state.counters["cpu_p50_ms"] = 1e3 * Percentile(cpu, 0.5);
  state.counters["cpu_p95_ms"] = 1e3 * Percentile(cpu, 0.95);
  state.counters["success"] = calls > 0 ? static_cast<double>(success) / calls : 0.0;
  state.counters["collision_free"] = calls > 0 ? static_cast<double>(free) / calls : 0.0;
  state.counters["iterations"] = calls > 0 ? iterations / calls : 0.0;
  state.counters["smoothness"] = calls > 0 ? smoothness / calls : 0.0;
}

void RunRefinements(benchmark::State& state, const std::vector<RefineProblem>& problems,
                    const std::string& solver) {
  auto refiner = MakeRefiner(solver);
  if (refiner == nullptr) {
    state.SkipWithError(("unknown solver " + solver).c_str());
    return;
  }
  std::vector<double> wall, cpu;
  int calls = 0, success = 0, free = 0;
  double iterations = 0.0, smoothness = 0.0;
  size_t k = 0;
  for (auto _ : state) {
    const RefineProblem& p = problems[k++ % problems.size()];
    const Stopwatch watch;
    const double c0 = ThreadCpuSeconds();
    const RefineResult r = refiner->Refine(p);
    cpu.push_back(ThreadCpuSeconds() - c0);
    wall.push_back(watch.Seconds());
    benchmark::DoNotOptimize(r.spline.control_points().data());
    ++calls;
    success += r.status == RefineStatus::kSuccess;
    free += r.check.collision_free() && r.status == RefineStatus::kSuccess;
    iterations += r.iterations;
    smoothness += r.final_cost.smoothness;
  }
  Report(state, wall, cpu, calls, success, free, iterations, smoothness);
}

void BM_Horizon(benchmark::State& state, const std::string& solver) {
  RunRefinements(state, HorizonProblems(static_cast<int>(state.range(0))), solver);
}

void BM_Map1(benchmark::State& state, const std::string& solver, bool fine) {
  const std::vector<RefineProblem>* problems = Map1Problems(fine);
  if (problems == nullptr) {
    state.SkipWithError(("shared data absent at " + Map1Path()).c_str());
    return;
  }
  RunRefinements(state, *problems, solver);
}

void BM_Pairs(benchmark::State& state, bool map1) {
  const std::vector<RefineProblem>* problems = map1 ? Map1Problems(false) : &HorizonProblems(0);
  if (problems == nullptr) {
    state.SkipWithError(("shared data absent at " + Map1Path()).c_str());
    return;
  }
  const CollisionPairOptions options;
  CollisionPairBuilder builder((*problems)[0].map.get(), options);
  PairBuildStats stats;
  std::vector<CollisionPair> pairs;
  size_t k = 0;
  for (auto _ : state) {
    const RefineProblem& p = (*problems)[k++ % problems->size()];
    pairs.clear();
    builder.AddPairs(p.initial.control_points(), ControlLayout(p.initial.num_control_points()),
                     &pairs, &stats);
    benchmark::DoNotOptimize(pairs.data());
  }
  const double calls = static_cast<double>(std::max<size_t>(k, 1));
  state.counters["expansions"] = stats.astar_expansions / calls;
  state.counters["pairs"] = stats.pairs_added / calls;
  state.counters["no_detour"] = stats.astar_failures / calls;
}

const char* kSolvers[] = {"dense_qr",
                          "dense_normal_cholesky",
                          "sparse_normal_cholesky",
                          "per_window",
                          "per_term",
                          "lbfgs",
                          "gradient_lbfgs",
                          "ipopt",
                          "ipopt_lbfgs"};


void RegisterAll() {
  benchmark::RegisterBenchmark("Pairs/horizon", BM_Pairs, false)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Pairs/map1", BM_Pairs, true)->Unit(benchmark::kMicrosecond);
  for (const char* solver : kSolvers) {
    benchmark::RegisterBenchmark((std::string("Horizon/") + solver).c_str(), BM_Horizon, solver)
        ->Arg(0)
        ->Arg(10)
        ->Arg(20)
        ->Unit(benchmark::kMillisecond);
    for (bool fine : {false, true}) {
      benchmark::RegisterBenchmark(
          (std::string(fine ? "Map1Fine/" : "Map1/") + solver).c_str(), BM_Map1, solver, fine)
          ->Iterations(solver == std::string("dense_qr") || solver == std::string("ipopt") ||
                               solver == std::string("ipopt_lbfgs")
                           ? 200
                           : 1000)
          ->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace
}  // namespace stwp::backend

int main(int argc, char** argv) {
  stwp::backend::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
