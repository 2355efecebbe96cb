// stwp-bench-global: hybrid A*, the full global plan (search + smoothing) and landmark
// generation on map1 (shared data, skipped when absent) and on the built-in office map.
#include <benchmark/benchmark.h>

#include <fstream>
#include <memory>
#include <string>

#include "stwp/core/map_io.hpp"
#include "stwp/core/office_map.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/global/global_planner.hpp"
#include "stwp/global/landmarks.hpp"

namespace stwp {
namespace {

struct World {
  std::shared_ptr<const StaticMap> map;
  Vec2 start, goal;
};

const World* Map1() {
  static const World* world = [] {
    const std::string path = std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/map.yaml";
    if (!std::ifstream(path).good()) return static_cast<World*>(nullptr);
    return new World{StaticMap::Build(LoadRosMap(path), 0.3), Vec2(-3.0, 12.0), Vec2(23.0, 1.0)};
  }();
  return world;
}

const World* Office() {
  static const World* world =
      new World{StaticMap::Build(MakeOfficeMap(), 0.3), OfficeStart(), OfficeGoal()};
  return world;
}

const World* Get(benchmark::State& state, bool map1) {
  const World* w = map1 ? Map1() : Office();
  if (w == nullptr) state.SkipWithError("shared data absent: map1 not found");
  return w;
}

// variant: 0 = defaults; 1 = obstacle heuristic recomputed every plan (alternating goals, as
// for a first plan); 2 = obstacle heuristic off.
void BM_HybridAStar(benchmark::State& state, bool map1, int variant) {
  const World* w = Get(state, map1);
  if (w == nullptr) return;
  HybridAStarOptions options;
  options.obstacle_heuristic = variant != 2;
  HybridAStar planner(w->map, options);
  if (variant == 1) {
    HybridAStarResult r;
    bool flip = false;
    for (auto _ : state) {
      // Start and goal swapped every other plan: the distance field is never reused.
      r = flip ? planner.Plan(w->goal, Vec2::Zero(), w->start)
               : planner.Plan(w->start, Vec2::Zero(), w->goal);
      flip = !flip;
      benchmark::DoNotOptimize(r.expansions);
    }
    if (!r.Reached()) state.SkipWithError(r.message.c_str());
    state.counters["expansions"] = static_cast<double>(r.expansions);
    return;
  }
  HybridAStarResult r;
  for (auto _ : state) {
    r = planner.Plan(w->start, Vec2::Zero(), w->goal);
    benchmark::DoNotOptimize(r.expansions);
  }
  if (!r.Reached()) state.SkipWithError(r.message.c_str());
  state.counters["expansions"] = static_cast<double>(r.expansions);
  state.counters["length_m"] = r.trajectory.Length();
}

void BM_GlobalPlan(benchmark::State& state, bool map1) {
  const World* w = Get(state, map1);
  if (w == nullptr) return;
  GlobalPlanner planner(w->map);
  GlobalPlan plan;
  for (auto _ : state) {
    plan = planner.Plan(w->start, w->goal);
    benchmark::DoNotOptimize(plan.path.data());
  }
  if (!plan.ok()) state.SkipWithError(plan.message.c_str());
  state.counters["search_ms"] = plan.search_time_s * 1e3;
  state.counters["smooth_ms"] = plan.smoothing_time_s * 1e3;
  state.counters["length_m"] = plan.length;
  state.counters["iterations"] = plan.smoothing.iterations;
}

void BM_Landmarks(benchmark::State& state, bool map1) {
  const World* w = Get(state, map1);
  if (w == nullptr) return;
  GlobalPlanner planner(w->map);
  const GlobalPlan plan = planner.Plan(w->start, w->goal);
  if (!plan.ok()) {
    state.SkipWithError(plan.message.c_str());
    return;
  }
  std::size_t count = 0;
  for (auto _ : state) {
    const std::vector<Landmark> landmarks = ComputeLandmarks(plan.trajectory, w->goal);
    count = landmarks.size();
    benchmark::DoNotOptimize(landmarks.data());
  }
  state.counters["landmarks"] = static_cast<double>(count);
  state.counters["duration_s"] = plan.duration;
}

// Construction cost: component labelling of the map for the NO_PATH pre-check.
void BM_HybridAStarSetup(benchmark::State& state, bool map1) {
  const World* w = Get(state, map1);
  if (w == nullptr) return;
  for (auto _ : state) {
    HybridAStar planner(w->map, HybridAStarOptions());
    benchmark::DoNotOptimize(&planner);
  }
}

BENCHMARK_CAPTURE(BM_HybridAStar, map1, true, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HybridAStar, office, false, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HybridAStar, map1_new_goal, true, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HybridAStar, office_new_goal, false, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HybridAStar, map1_no_obstacle_heuristic, true, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HybridAStar, office_no_obstacle_heuristic, false, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GlobalPlan, map1, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GlobalPlan, office, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Landmarks, map1, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Landmarks, office, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HybridAStarSetup, map1, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HybridAStarSetup, office, false)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stwp

BENCHMARK_MAIN();
