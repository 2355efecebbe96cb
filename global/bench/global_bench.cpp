// stwp-bench-global: hybrid A*, the full global plan (search + smoothing) and landmark
// generation on map1 (shared data, skipped when absent) and on the built-in office map; the
// global plan and the planner's construction on generated 1 m maps of every MovingAI kind
// (maze, rooms, city, game, random), and on the MovingAI maps of the directory named by
// STWP_MOVINGAI_DIR (every <name>.map with a <name>.map.scen; none when it is unset).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../../tests/common/test_worlds.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/global/global_planner.hpp"
#include "stwp/global/landmarks.hpp"
#include "stwp/sim/office_map.hpp"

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
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    state.counters["expansions"] = static_cast<double>(r.expansions);
    return;
  }
  HybridAStarResult r;
  for (auto _ : state) {
    r = planner.Plan(w->start, Vec2::Zero(), w->goal);
    benchmark::DoNotOptimize(r.expansions);
  }
  if (!r.ok()) state.SkipWithError(r.message.c_str());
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

// Construction cost: component labelling of the map for the kNoPath pre-check.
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


// --- Map kinds at 1 m cells (MovingAI style), robot radius 0.3 m, default options.

OccupancyGrid FromText(const std::string& name, const std::string& text) {
  const std::string path = testing::WriteTextFile(name, text);  // in the temp directory
  OccupancyGrid grid = LoadMovingAiMap(path);
  std::filesystem::remove(path);
  return grid;
}

// City: blocks of 6-20 cells separated by streets of 2-4 cells, n x n (256 by default).
OccupancyGrid MakeCity(std::uint64_t seed, int n = 256) {
  std::mt19937_64 rng = MakeRng(seed, 0, "bench-city");
  OccupancyGrid grid(n, n, 1.0, Vec2::Zero(), Cell::kFree);
  auto spans = [&]() {
    std::vector<std::pair<int, int>> out;  // [begin, end) of blocks
    int x = 2 + static_cast<int>(UniformIndex(rng, 3));
    while (x < n - 2) {
      const int len = 6 + static_cast<int>(UniformIndex(rng, 15));
      out.push_back({x, std::min(n - 2, x + len)});
      x += len + 2 + static_cast<int>(UniformIndex(rng, 3));
    }
    return out;
  };
  const auto xs = spans(), ys = spans();
  for (const auto& [y0, y1] : ys) {
    for (const auto& [x0, x1] : xs) {
      if (UniformIndex(rng, 8) == 0) continue;  // a square
      for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) grid.set(x, y, Cell::kOccupied);
      }
    }
  }
  return grid;
}

// Game: a 256 x 256 cave, open ground with 90 round boulders of radius 2-12 cells and a wall
// around it.
OccupancyGrid MakeGame(std::uint64_t seed) {
  std::mt19937_64 rng = MakeRng(seed, 0, "bench-game");
  OccupancyGrid grid(256, 256, 1.0, Vec2::Zero(), Cell::kFree);
  for (int i = 0; i < 256; ++i) {
    for (int k = 0; k < 2; ++k) {
      grid.set(i, k, Cell::kOccupied);
      grid.set(i, 255 - k, Cell::kOccupied);
      grid.set(k, i, Cell::kOccupied);
      grid.set(255 - k, i, Cell::kOccupied);
    }
  }
  for (int b = 0; b < 90; ++b) {
    const int cx = static_cast<int>(UniformIndex(rng, 256)), cy = static_cast<int>(UniformIndex(rng, 256));
    const int r = 2 + static_cast<int>(UniformIndex(rng, 11));
    for (int y = std::max(0, cy - r); y <= std::min(255, cy + r); ++y) {
      for (int x = std::max(0, cx - r); x <= std::min(255, cx + r); ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) grid.set(x, y, Cell::kOccupied);
      }
    }
  }
  return grid;
}

// Random: every cell of a 256 x 256 grid blocked with probability 0.2.
OccupancyGrid MakeRandom(std::uint64_t seed) {
  std::mt19937_64 rng = MakeRng(seed, 0, "bench-random");
  OccupancyGrid grid(256, 256, 1.0, Vec2::Zero(), Cell::kFree);
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 256; ++x) {
      if (UniformIndex(rng, 5) == 0) grid.set(x, y, Cell::kOccupied);
    }
  }
  return grid;
}

struct QueryWorld {
  std::shared_ptr<const StaticMap> map;
  std::vector<std::pair<Vec2, Vec2>> queries;
};

// Up to `count` seeded pairs of free cell centres at least a quarter of the map's diagonal
// apart that the planner solves (so every timed plan is a success).
std::vector<std::pair<Vec2, Vec2>> PickQueries(GlobalPlanner& planner, int count,
                                               std::uint64_t seed) {
  const OccupancyGrid& raw = planner.map()->raw;
  if (raw.cells().size() > 4000000) {
    // Large maps: random cell centres until free (no list of every free centre).
    std::mt19937_64 rng = MakeRng(seed, 1, "bench-queries-large");
    const double diagonal = (raw.max_corner() - raw.min_corner()).norm();
    auto draw = [&]() {
      return raw.CellToWorld(static_cast<int>(UniformIndex(rng, static_cast<std::uint64_t>(raw.width()))),
                             static_cast<int>(UniformIndex(rng, static_cast<std::uint64_t>(raw.height()))));
    };
    std::vector<std::pair<Vec2, Vec2>> out;
    for (int attempt = 0; attempt < 400 * count && static_cast<int>(out.size()) < count; ++attempt) {
      const Vec2 a = draw(), b = draw();
      if ((a - b).norm() < 0.25 * diagonal) continue;
      if (!planner.search().IsFree(a) || !planner.search().IsFree(b)) continue;
      if (planner.Plan(a, b).ok()) out.push_back({a, b});
    }
    return out;
  }
  std::vector<Vec2> free = testing::FreeCellCentres(raw);
  std::vector<std::pair<Vec2, Vec2>> out;
  if (free.empty()) return out;
  std::mt19937_64 rng = MakeRng(seed, 0, "bench-queries");
  const double diagonal = (raw.max_corner() - raw.min_corner()).norm();
  for (int attempt = 0; attempt < 40 * count && static_cast<int>(out.size()) < count; ++attempt) {
    const Vec2 a = free[UniformIndex(rng, free.size())], b = free[UniformIndex(rng, free.size())];
    if ((a - b).norm() < 0.25 * diagonal) continue;
    if (!planner.search().IsFree(a) || !planner.search().IsFree(b)) continue;
    if (planner.Plan(a, b).ok()) out.push_back({a, b});
  }
  return out;
}

const QueryWorld* Kind(const std::string& kind) {
  static std::map<std::string, QueryWorld*> cache;
  auto it = cache.find(kind);
  if (it != cache.end()) return it->second;
  OccupancyGrid grid;
  if (kind == "maze") grid = FromText("bench_maze.map", testing::MovingAiMazeText(3, 24, 24));
  if (kind == "rooms") grid = FromText("bench_rooms.map", testing::MovingAiRoomsText(3, 16, 16, 15));
  if (kind == "city") grid = MakeCity(3);
  if (kind == "game") grid = MakeGame(3);
  if (kind == "random") grid = MakeRandom(3);
  // A 500 m city at 0.1 m cells: 5000 x 5000 cells (each 1 m cell painted as 10 x 10).
  if (kind == "city_5000") grid = MakeCity(3, 500).Subdivided(10);
  auto* world = new QueryWorld;
  world->map = StaticMap::Build(std::move(grid), 0.3);
  GlobalPlanner planner(world->map);
  world->queries = PickQueries(planner, 8, 3);
  cache[kind] = world;
  return world;
}

// One plan per iteration, cycling through the world's queries: time per plan (search +
// smoothing + re-timing), with a planner built once.
void RunQueries(benchmark::State& state, const QueryWorld& world) {
  if (world.queries.empty()) {
    state.SkipWithError("no solved query on this map");
    return;
  }
  GlobalPlanner planner(world.map);
  std::size_t i = 0, solved = 0, plans = 0;
  double length = 0.0, search = 0.0, fallbacks = 0.0;
  for (auto _ : state) {
    const auto& [a, b] = world.queries[i];
    const GlobalPlan plan = planner.Plan(a, b);
    benchmark::DoNotOptimize(plan.path.data());
    solved += plan.ok() ? 1 : 0;
    ++plans;
    length += plan.length;
    search += plan.search_time_s;
    fallbacks += plan.search.grid_fallback ? 1.0 : 0.0;
    i = (i + 1) % world.queries.size();
  }
  state.counters["queries"] = static_cast<double>(world.queries.size());
  state.counters["solved_frac"] = static_cast<double>(solved) / std::max<std::size_t>(plans, 1);
  state.counters["mean_length_m"] = length / std::max<std::size_t>(plans, 1);
  state.counters["search_ms"] = 1e3 * search / std::max<std::size_t>(plans, 1);  // wall
  state.counters["fallback_frac"] = fallbacks / std::max<std::size_t>(plans, 1);
}

void BM_KindPlan(benchmark::State& state, const std::string& kind) {
  RunQueries(state, *Kind(kind));
}

void BM_KindSetup(benchmark::State& state, const std::string& kind) {
  const QueryWorld* world = Kind(kind);
  for (auto _ : state) {
    GlobalPlanner planner(world->map);
    benchmark::DoNotOptimize(&planner);
  }
}

BENCHMARK_CAPTURE(BM_KindPlan, maze_49, std::string("maze"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindPlan, rooms_257, std::string("rooms"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindPlan, city_256, std::string("city"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindPlan, game_256, std::string("game"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindPlan, random_256, std::string("random"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindSetup, maze_49, std::string("maze"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindSetup, rooms_257, std::string("rooms"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindSetup, city_256, std::string("city"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindSetup, game_256, std::string("game"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_KindSetup, random_256, std::string("random"))->Unit(benchmark::kMillisecond);
// One iteration per query (each plan takes ~0.1 s).
BENCHMARK_CAPTURE(BM_KindPlan, city_5000, std::string("city_5000"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(8);
BENCHMARK_CAPTURE(BM_KindSetup, city_5000, std::string("city_5000"))->Unit(benchmark::kMillisecond);

// The StaticMap of the 5000 x 5000 city (inflation, the two ESDFs, the boundary list).
void BM_StaticMapCity5000(benchmark::State& state) {
  const OccupancyGrid grid = MakeCity(3, 500).Subdivided(10);
  for (auto _ : state) {
    auto map = StaticMap::Build(grid, 0.3);
    benchmark::DoNotOptimize(map.get());
  }
}
BENCHMARK(BM_StaticMapCity5000)->Unit(benchmark::kMillisecond);

// --- MovingAI maps from STWP_MOVINGAI_DIR: 5 queries spread evenly over the .scen sorted by
// bucket (first and last included), the same choice as `stwp-plan --queries 5`.
QueryWorld* LoadMovingAi(const std::string& map_path, const std::string& scen_path) {
  auto* world = new QueryWorld;
  OccupancyGrid grid = LoadMovingAiMap(map_path);
  const double file_height = grid.height();
  world->map = StaticMap::Build(std::move(grid), 0.3);
  std::vector<MovingAiScenEntry> entries = LoadMovingAiScen(scen_path);
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.bucket < b.bucket; });
  const int spread = 5;
  for (int j = 0; j < spread && !entries.empty(); ++j) {
    const auto& e = entries[static_cast<std::size_t>(
        std::llround(static_cast<double>(j) * (entries.size() - 1) / (spread - 1)))];
    auto world_point = [&](int x, int y) { return Vec2(x + 0.5, file_height - 1 - y + 0.5); };
    world->queries.push_back({world_point(e.start_x, e.start_y), world_point(e.goal_x, e.goal_y)});
  }
  return world;
}

void RegisterMovingAi() {
  const char* dir = std::getenv("STWP_MOVINGAI_DIR");
  if (dir == nullptr || !std::filesystem::is_directory(dir)) return;
  std::vector<std::filesystem::path> maps;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".map" &&
        std::filesystem::exists(entry.path().string() + ".scen")) {
      maps.push_back(entry.path());
    }
  }
  std::sort(maps.begin(), maps.end());
  for (const auto& path : maps) {
    const std::string name = path.stem().string();
    const std::string map_path = path.string(), scen_path = map_path + ".scen";
    benchmark::RegisterBenchmark(("BM_MovingAiPlan/" + name).c_str(),
                                 [map_path, scen_path](benchmark::State& state) {
                                   static std::map<std::string, QueryWorld*> cache;
                                   QueryWorld*& w = cache[map_path];
                                   if (w == nullptr) w = LoadMovingAi(map_path, scen_path);
                                   RunQueries(state, *w);
                                 })
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace
}  // namespace stwp

int main(int argc, char** argv) {
  stwp::RegisterMovingAi();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
