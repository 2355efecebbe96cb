// Benchmarks of the map layer: ESDF (full and incremental), inflation, distance queries,
// the disc sweep, grid route search. Run: build/bin/stwp-bench-core --benchmark_filter=Esdf
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "stwp/core/esdf.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/sim/office_map.hpp"

namespace stwp {
namespace {

const std::string kMap1 = std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/map.yaml";

// A deterministic cluttered 2000 x 2000 grid (100 m at 0.05 m): walls, boxes and discs.
const OccupancyGrid& LargeGrid() {
  static const OccupancyGrid grid = [] {
    OccupancyGrid g(2000, 2000, 0.05, Vec2(0.0, 0.0));
    std::mt19937_64 rng = MakeRng(42, 0, "bench_large_grid");
    for (int k = 0; k < 400; ++k) {
      const double x = UniformReal(rng, 0.0, 100.0), y = UniformReal(rng, 0.0, 100.0);
      if (k % 2) {
        g.FillCircle(Vec2(x, y), UniformReal(rng, 0.1, 1.0));
      } else {
        const double w = UniformReal(rng, 0.2, 6.0), h = UniformReal(rng, 0.2, 6.0);
        g.FillPolygon({Vec2(x, y), Vec2(x + w, y), Vec2(x + w, y + h), Vec2(x, y + h)});
      }
    }
    return g;
  }();
  return grid;
}

bool LoadMap1(benchmark::State& state, OccupancyGrid* grid) {
  if (!std::filesystem::exists(kMap1)) {
    state.SkipWithError(("shared data absent at " + kMap1).c_str());
    return false;
  }
  *grid = LoadRosMap(kMap1);
  return true;
}

// The host may be shared: with --benchmark_repetitions=N the "min" aggregate is the least
// disturbed repetition, closest to the uncontended time.
double MinOf(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

void SetCells(benchmark::State& state, const OccupancyGrid& g) {
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(g.cells().size()));
  state.counters["cells"] = static_cast<double>(g.cells().size());
}

void BM_EsdfMap1(benchmark::State& state) {
  OccupancyGrid g;
  if (!LoadMap1(state, &g)) return;
  Esdf esdf;
  for (auto _ : state) {
    esdf.Recompute(g);
    benchmark::DoNotOptimize(esdf.data().data());
  }
  SetCells(state, g);
}
BENCHMARK(BM_EsdfMap1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", MinOf);

void BM_EsdfOffice(benchmark::State& state) {
  const OccupancyGrid g = MakeOfficeMap();
  Esdf esdf;
  for (auto _ : state) {
    esdf.Recompute(g);
    benchmark::DoNotOptimize(esdf.data().data());
  }
  SetCells(state, g);
}
BENCHMARK(BM_EsdfOffice)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", MinOf);

void BM_Esdf2000x2000(benchmark::State& state) {
  const OccupancyGrid& g = LargeGrid();
  Esdf esdf;
  for (auto _ : state) {
    esdf.Recompute(g);
    benchmark::DoNotOptimize(esdf.data().data());
  }
  SetCells(state, g);
}
BENCHMARK(BM_Esdf2000x2000)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", MinOf);

void BM_EsdfFreshObject2000x2000(benchmark::State& state) {
  // Includes the allocation of a new field each time.
  const OccupancyGrid& g = LargeGrid();
  for (auto _ : state) {
    const Esdf esdf(g);
    benchmark::DoNotOptimize(esdf.data().data());
  }
  SetCells(state, g);
}
BENCHMARK(BM_EsdfFreshObject2000x2000)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", MinOf);

// A square obstacle of side state.range(0) cells toggled in and out at a fixed place.
void BM_EsdfUpdateWindow2000x2000(benchmark::State& state) {
  OccupancyGrid g = LargeGrid();
  Esdf esdf(g);
  const int side = static_cast<int>(state.range(0));
  const int x0 = 1000, y0 = 1000;
  bool insert = true;
  for (auto _ : state) {
    for (int iy = y0; iy < y0 + side; ++iy) {
      for (int ix = x0; ix < x0 + side; ++ix) g.set(ix, iy, insert ? Cell::kOccupied : Cell::kFree);
    }
    esdf.UpdateWindow(g, x0, y0, x0 + side - 1, y0 + side - 1);
    benchmark::DoNotOptimize(esdf.data().data());
    insert = !insert;
  }
}
BENCHMARK(BM_EsdfUpdateWindow2000x2000)
    ->Arg(4)
    ->Arg(20)
    ->Arg(80)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", MinOf);

void BM_InflateMap1(benchmark::State& state) {
  OccupancyGrid g;
  if (!LoadMap1(state, &g)) return;
  for (auto _ : state) {
    const OccupancyGrid inflated = g.Inflated(0.3);
    benchmark::DoNotOptimize(inflated.cells().data());
  }
  SetCells(state, g);
}
BENCHMARK(BM_InflateMap1)->Unit(benchmark::kMillisecond);

void BM_Inflate2000x2000(benchmark::State& state) {
  const OccupancyGrid& g = LargeGrid();
  for (auto _ : state) {
    const OccupancyGrid inflated = g.Inflated(0.3);
    benchmark::DoNotOptimize(inflated.cells().data());
  }
  SetCells(state, g);
}
BENCHMARK(BM_Inflate2000x2000)->Unit(benchmark::kMillisecond);

void BM_EsdfDistanceQuery(benchmark::State& state) {
  const OccupancyGrid g = MakeOfficeMap();
  const Esdf esdf(g);
  std::mt19937_64 rng = MakeRng(1, 0, "bench_queries");
  std::vector<Vec2> points(4096);
  for (Vec2& p : points) p = Vec2(UniformReal(rng, 0.0, 30.0), UniformReal(rng, 0.0, 20.0));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(esdf.Distance(points[i++ & 4095]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EsdfDistanceQuery);

void BM_EsdfDistanceWithGradientQuery(benchmark::State& state) {
  const OccupancyGrid g = MakeOfficeMap();
  const Esdf esdf(g);
  std::mt19937_64 rng = MakeRng(1, 0, "bench_queries");
  std::vector<Vec2> points(4096);
  for (Vec2& p : points) p = Vec2(UniformReal(rng, 0.0, 30.0), UniformReal(rng, 0.0, 20.0));
  std::size_t i = 0;
  Vec2 grad;
  for (auto _ : state) {
    benchmark::DoNotOptimize(esdf.DistanceWithGradient(points[i++ & 4095], &grad));
    benchmark::DoNotOptimize(grad);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EsdfDistanceWithGradientQuery);

// The disc sweep (StaticMap::SweepClear / SweepClearFraction) on the office map: segments
// up to 5 m long from random points, radius = Arg / 100 m (0: the occlusion ray, 35: the
// robot disc plus a margin). Counter "clear" = the share of clear segments.
std::vector<std::pair<Vec2, Vec2>> OfficeSegments() {
  std::mt19937_64 rng = MakeRng(1, 0, "bench_sweeps");
  std::vector<std::pair<Vec2, Vec2>> segments(4096);
  for (auto& s : segments) {
    s.first = Vec2(UniformReal(rng, 0.5, 29.5), UniformReal(rng, 0.5, 19.5));
    s.second = s.first + Vec2(UniformReal(rng, -3.5, 3.5), UniformReal(rng, -3.5, 3.5));
  }
  return segments;
}

void BM_SweepClearOffice(benchmark::State& state) {
  const auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  const auto segments = OfficeSegments();
  const double radius = state.range(0) / 100.0;
  std::size_t i = 0;
  std::int64_t clear = 0;
  for (auto _ : state) {
    const auto& s = segments[i++ & 4095];
    const bool ok = map->SweepClear(s.first, s.second, radius);
    clear += ok;
    benchmark::DoNotOptimize(ok);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["clear"] = static_cast<double>(clear) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SweepClearOffice)->Arg(0)->Arg(35)->ComputeStatistics("min", MinOf);

void BM_SweepClearFractionOffice(benchmark::State& state) {
  const auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  const auto segments = OfficeSegments();
  const double radius = state.range(0) / 100.0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& s = segments[i++ & 4095];
    benchmark::DoNotOptimize(map->SweepClearFraction(s.first, s.second, radius));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SweepClearFractionOffice)->Arg(0)->Arg(35)->ComputeStatistics("min", MinOf);

void BM_GridPathOffice(benchmark::State& state) {
  const OccupancyGrid inflated = MakeOfficeMap().Inflated(0.3);
  for (auto _ : state) {
    const GridPathResult r = FindGridPath(inflated, OfficeStart(), OfficeGoal());
    benchmark::DoNotOptimize(r.length);
  }
}
BENCHMARK(BM_GridPathOffice)->Unit(benchmark::kMillisecond);

// What CADRL's stall recovery does: one search object, searches from points in the rooms to
// the office goal (the goal-only arm's subgoal). Items = expansions.
void BM_GridPathSearchReusedOffice(benchmark::State& state) {
  const OccupancyGrid inflated = MakeOfficeMap().Inflated(0.3);
  std::vector<Vec2> starts;
  for (double x = 2.0; x < 28.0; x += 2.0) {
    for (double y : {4.0, 10.0, 15.0}) starts.emplace_back(x, y);
  }
  GridPathSearch search;
  std::size_t i = 0;
  std::int64_t expansions = 0;
  for (auto _ : state) {
    const GridPathResult r = search.Find(inflated, starts[i++ % starts.size()], OfficeGoal());
    expansions += r.expansions;
    benchmark::DoNotOptimize(r.length);
  }
  state.SetItemsProcessed(expansions);
}
BENCHMARK(BM_GridPathSearchReusedOffice)->Unit(benchmark::kMillisecond);

// The path distance field RunEpisode builds per episode (office, inflated, to the goal).
void BM_GridDistanceFieldOffice(benchmark::State& state) {
  const OccupancyGrid inflated = MakeOfficeMap().Inflated(0.3);
  for (auto _ : state) {
    const GridDistanceField field(inflated, OfficeGoal(), 0.5);
    benchmark::DoNotOptimize(field.has_seed());
  }
}
BENCHMARK(BM_GridDistanceFieldOffice)->Unit(benchmark::kMillisecond);

void BM_CrowdScenarioOffice20(benchmark::State& state) {
  const OccupancyGrid office = MakeOfficeMap();
  CrowdOptions options;
  options.num_obstacles = 20;
  for (auto _ : state) {
    const Scenario s = MakeCrowdScenario(office, OfficeStart(), OfficeGoal(), options);
    benchmark::DoNotOptimize(s.dynamic_obstacles.data());
    ++options.seed;
  }
}
BENCHMARK(BM_CrowdScenarioOffice20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stwp
