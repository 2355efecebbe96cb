// stwp-bench-local: CADRL Act() and ORCA steps with 5 / 10 / 20 neighbours.
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <vector>

#include "stwp/core/random.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/orca.hpp"
#include "stwp/local/value_network.hpp"

namespace stwp {
namespace {

// The committed model when present (same cost as any network of the default shape).
std::shared_ptr<const ValueNetwork> Network() {
  static const std::shared_ptr<const ValueNetwork> net = [] {
    const std::string path = DefaultCadrlModelPath();
    if (std::ifstream(path).good()) {
      return std::make_shared<const ValueNetwork>(
          ValueNetwork::Load(path, kCadrlFeatures, kCadrlFeatureSet));
    }
    auto n = std::make_shared<ValueNetwork>(ValueNetwork::DefaultShape(kCadrlFeatures),
                                            kCadrlFeatureSet);
    n->InitializeRandom(1);
    return std::shared_ptr<const ValueNetwork>(n);
  }();
  return net;
}

// A robot among n obstacles scattered within the 3.5 m sensing range.
LocalObservation Scene(int n) {
  std::mt19937_64 rng = MakeRng(1, static_cast<std::uint64_t>(n), "bench-scene");
  LocalObservation obs;
  obs.robot.velocity = Vec2(0.5, 0.0);
  obs.subgoal = Vec2(3.0, 0.5);
  for (int i = 0; i < n; ++i) {
    Obstacle o;
    o.id = i;
    const double a = UniformReal(rng, -3.14159, 3.14159);
    const double r = UniformReal(rng, 0.8, 3.5);
    o.position = r * Vec2(std::cos(a), std::sin(a));
    o.velocity = Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    obs.obstacles.push_back(o);
  }
  return obs;
}

// Args: neighbours, max_neighbors used by the policy.
void BM_CadrlAct(benchmark::State& state) {
  CadrlOptions options;
  options.max_neighbors = static_cast<int>(state.range(1));
  CadrlPlanner planner(Network(), options);
  const LocalObservation obs = Scene(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(planner.Act(obs));
  state.counters["actions"] = planner.last_decision().num_actions;
  state.counters["pairs_used"] = planner.last_decision().num_neighbors_used;
}
BENCHMARK(BM_CadrlAct)
    ->Args({5, 10})
    ->Args({10, 10})
    ->Args({20, 10})
    ->Args({20, 20})
    ->Unit(benchmark::kMicrosecond);

void BM_ValueNetworkBatch(benchmark::State& state) {
  const auto net = Network();
  const int n = static_cast<int>(state.range(0));
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(kCadrlFeatures, n);
  for (auto _ : state) benchmark::DoNotOptimize(net->EvaluateFast(x));
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ValueNetworkBatch)->Arg(1)->Arg(35)->Arg(350)->Unit(benchmark::kMicrosecond);

// One ORCA velocity for the robot among n neighbours.
void BM_OrcaPlannerAct(benchmark::State& state) {
  OrcaPlanner planner;
  const LocalObservation obs = Scene(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(planner.Act(obs));
}
BENCHMARK(BM_OrcaPlannerAct)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);

// One step of a reactive crowd of n agents crossing a circle.
void BM_OrcaCrowdStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<CrowdAgent> agents;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / n;
    CrowdAgent c;
    c.disc.position = 4.0 * Vec2(std::cos(a), std::sin(a)) + Vec2(0.01 * i, 0.0);
    c.goal = -c.disc.position;
    agents.push_back(c);
  }
  const OrcaCrowdOptions options;
  // Walk the crowd toward the centre first, where the constraints interact.
  for (int k = 0; k < 40; ++k) StepOrcaCrowd(&agents, {}, nullptr, options, 0.05);
  for (auto _ : state) {
    std::vector<CrowdAgent> copy = agents;
    StepOrcaCrowd(&copy, {}, nullptr, options, 0.05);
    benchmark::DoNotOptimize(copy);
  }
}
BENCHMARK(BM_OrcaCrowdStep)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace stwp

BENCHMARK_MAIN();
