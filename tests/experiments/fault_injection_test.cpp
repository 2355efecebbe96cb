// Injected faults (core/faults.hpp, docs/reliability.md#faults): one test per fault. In each,
// a whole episode runs on a generated scene with the fault switched on, and the robot must
// never be sent a non-finite subgoal or one inside a wall; the episode must end with a
// recorded outcome (not a planner error), and the fallback the generator took must be in the
// episode's metrics (and its JSON).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "planners.hpp"
#include "stwp/core/faults.hpp"
#include "stwp/core/random.hpp"
#include "stwp/sim/scene_family.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp {
namespace {

/// Forwards to a real generator and keeps every report the robot was given, with the
/// number of obstacles the generator saw.
class Recorder : public WaypointGenerator {
 public:
  explicit Recorder(std::unique_ptr<WaypointGenerator> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  void Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) override {
    inner_->SetFaultPlan(fault_plan());  // RunEpisode set it on the wrapper
    inner_->Reset(std::move(map), start, goal);
  }
  WaypointReport Update(const WaypointQuery& query) override {
    WaypointReport r = inner_->Update(query);
    times.push_back(query.time);
    observed.push_back(static_cast<int>(query.obstacles.size()));
    subgoals.push_back(r.subgoal);
    return r;
  }
  std::vector<Vec2> GlobalPath() const override { return inner_->GlobalPath(); }
  std::string OnNoProgress(const WaypointQuery& query) override {
    return inner_->OnNoProgress(query);
  }

  std::vector<double> times;
  std::vector<int> observed;
  std::vector<Vec2> subgoals;

 private:
  std::unique_ptr<WaypointGenerator> inner_;
};

struct Scene {
  Scenario scenario;
  std::shared_ptr<const StaticMap> map;
};

/// A small generated open field with 8 obstacles crossing the route at 0.6 m/s.
const Scene& TestScene() {
  static const Scene scene = [] {
    SceneFamilyOptions o;
    o.min_width = o.max_width = 16.0;
    o.min_height = o.max_height = 12.0;
    o.min_route = 9.0;
    o.max_route = 13.0;
    o.min_obstacles = o.max_obstacles = 8;
    o.min_speed = o.max_speed = 0.6;
    GeneratedScene g = GenerateScene(SceneKind::kField, 7, o);
    EXPECT_TRUE(g.ok()) << g.message;
    Scene s;
    s.scenario = g.scenario;
    s.map = BuildEpisodeMap(g.grid, g.scenario);
    return s;
  }();
  return scene;
}

struct FaultRun {
  EpisodeResult result;
  std::string json;
  std::vector<double> times;
  std::vector<int> observed;
};

FaultRun RunWithFaults(const std::string& arm, const FaultPlan& faults, double time_limit = 20.0) {
  const Scene& scene = TestScene();
  experiments::PlannerSettings settings;
  SimOptions sim;
  Recorder generator(
      experiments::MakeGenerator(arm, settings, EffectiveRobot(scene.scenario, sim)));
  auto local = experiments::MakeLocalPlanner("orca", settings);
  sim.time_limit = time_limit;
  sim.faults = faults;
  sim.catch_planner_exceptions = false;  // an exception fails the test
  FaultRun run;
  run.result =
      RunEpisode(scene.scenario, scene.map, &generator, local.get(), sim, DeriveSeed(3, 0, "ep"));
  run.json = EpisodeResultToJson(run.result, false);
  run.times = generator.times;
  run.observed = generator.observed;
  // Every subgoal the robot was given: finite, and its centre outside every wall.
  EXPECT_FALSE(generator.subgoals.empty());
  for (std::size_t i = 0; i < generator.subgoals.size(); ++i) {
    const Vec2& p = generator.subgoals[i];
    EXPECT_TRUE(AllFinite(p)) << arm << ": subgoal " << i << " at t = " << generator.times[i];
    if (!AllFinite(p)) continue;
    EXPECT_GT(scene.map->esdf.Distance(p), 0.0)
        << arm << ": subgoal " << i << " (" << p.x() << ", " << p.y() << ") at t = "
        << generator.times[i] << " is in a wall";
  }
  // A recorded outcome, not an abort.
  const EpisodeStatus s = run.result.status;
  EXPECT_NE(s, EpisodeStatus::kRunning);
  EXPECT_NE(s, EpisodeStatus::kPlannerError) << run.result.message;
  EXPECT_NE(s, EpisodeStatus::kInvalidCommand) << run.result.message;
  // The faults are listed in the metrics.
  EXPECT_EQ(run.result.faults.faults.size(), faults.faults.size());
  EXPECT_NE(run.json.find("\"faults\""), std::string::npos);
  return run;
}

int Count(const EpisodeResult& r, const std::string& kind) {
  const auto it = r.fallbacks.find(kind);
  return it == r.fallbacks.end() ? 0 : it->second;
}

std::string Fallbacks(const EpisodeResult& r) {
  std::string s;
  for (const auto& [k, n] : r.fallbacks) s += k + "=" + std::to_string(n) + " ";
  return s.empty() ? "none" : s;
}

// Every fallback kind counted has its events in the JSON with a reason.
void ExpectEventsInJson(const FaultRun& run, const std::string& kind) {
  EXPECT_NE(run.json.find("\"kind\": \"" + kind + "\""), std::string::npos) << kind;
  bool reasoned = false;
  for (const FallbackEvent& e : run.result.fallback_events) {
    if (e.kind == kind && !e.reason.empty()) reasoned = true;
  }
  EXPECT_TRUE(reasoned) << kind;
}

TEST(Faults, BackendFailureKeepsThePreviousTrajectoryThenFallsBack) {
  const FaultRun run = RunWithFaults("st-wp", SingleFault(FaultKind::kBackendFailure, 1.0, 8.0));
  const EpisodeResult& r = run.result;
  EXPECT_GT(Count(r, "previous_trajectory"), 0) << Fallbacks(r);
  // After keep_trajectory_s (2 s) the initial path is used only when it passes the wall check.
  EXPECT_GT(Count(r, "initial_path") + Count(r, "no_trajectory"), 0) << Fallbacks(r);
  ExpectEventsInJson(run, "previous_trajectory");
  for (const FallbackEvent& e : r.fallback_events) {
    EXPECT_GE(e.time, 1.0 - 1e-9) << e.kind << ": " << e.reason;  // none before the fault
  }
}

TEST(Faults, BackendNanControlPointsNeverReachTheRobot) {
  // Before the check in ST-WP, the NaN spline went to the subgoal selector, which never
  // returned (the episode hung in SubgoalSelector::Select -> Esdf::Interpolate).
  const FaultRun run = RunWithFaults("st-wp", SingleFault(FaultKind::kBackendNan, 1.0, 8.0));
  EXPECT_GT(Count(run.result, "backend_non_finite"), 0) << Fallbacks(run.result);
  ExpectEventsInJson(run, "backend_non_finite");
}

TEST(Faults, FrontendOutOfBudgetFallsBackToTheStraightLine) {
  const FaultRun run = RunWithFaults("st-wp", SingleFault(FaultKind::kFrontendBudget, 0.0, 6.0));
  EXPECT_GT(Count(run.result, "frontend_straight_line"), 0) << Fallbacks(run.result);
  ExpectEventsInJson(run, "frontend_straight_line");
}

TEST(Faults, FrontendWithoutPathFallsBackToTheStraightLine) {
  const FaultRun run = RunWithFaults("st-wp", SingleFault(FaultKind::kFrontendNoPath, 0.0, 6.0));
  EXPECT_GT(Count(run.result, "frontend_straight_line"), 0) << Fallbacks(run.result);
  bool named = false;
  for (const FallbackEvent& e : run.result.fallback_events) {
    if (e.reason.find("injected fault frontend_no_path") != std::string::npos) named = true;
  }
  EXPECT_TRUE(named);
}

TEST(Faults, GlobalPlannerOutOfBudgetInEveryArm) {
  for (const std::string arm : {"st-wp", "sh-wp", "sub-wp"}) {
    SCOPED_TRACE(arm);
    const FaultRun run = RunWithFaults(arm, SingleFault(FaultKind::kGlobalBudget, 0.0, 5.0));
    const EpisodeResult& r = run.result;
    EXPECT_GT(Count(r, "global_goal_only") + Count(r, "partial_global_path") + Count(r, "goal") +
                  Count(r, "previous_subgoal"),
              0)
        << Fallbacks(r);
  }
}

TEST(Faults, GlobalPlannerFindingNothingInEveryArm) {
  for (const std::string arm : {"st-wp", "sh-wp", "sub-wp"}) {
    SCOPED_TRACE(arm);
    // For the whole episode: the robot must still get valid subgoals and an outcome.
    const FaultRun run = RunWithFaults(arm, SingleFault(FaultKind::kGlobalNoPath), 15.0);
    const EpisodeResult& r = run.result;
    if (arm == "sh-wp") {
      EXPECT_GT(Count(r, "goal") + Count(r, "previous_subgoal"), 0) << Fallbacks(r);
    } else {
      EXPECT_GT(Count(r, "global_goal_only"), 0) << Fallbacks(r);
      ExpectEventsInJson(run, "global_goal_only");
    }
  }
}

TEST(Faults, ObservationDropoutHidesEveryObstacleForOneSecond) {
  // The generator cannot tell that its observations are missing: what the fault did is in
  // the episode's "faults"; the test checks that it really happened and nothing broke.
  const FaultRun run = RunWithFaults("st-wp", SingleFault(FaultKind::kObservationDropout, 2.0, 3.0));
  int seen_before = 0, seen_during = 0;
  for (std::size_t i = 0; i < run.times.size(); ++i) {
    if (run.times[i] < 2.0) seen_before += run.observed[i];
    if (run.times[i] >= 2.0 && run.times[i] < 3.0 - 1e-9) seen_during += run.observed[i];
  }
  EXPECT_GT(seen_before, 0) << "the scene should have obstacles in sensing range at first";
  EXPECT_EQ(seen_during, 0);
}

TEST(Faults, ObstacleTeleportMovesTheObstacleForTheWindow) {
  const Scene& scene = TestScene();
  ASSERT_FALSE(scene.scenario.dynamic_obstacles.empty());
  FaultPlan plan = SingleFault(FaultKind::kObstacleTeleport, 1.0, 2.0);
  plan.faults[0].obstacle = 0;
  plan.faults[0].offset = Vec2(1.5, -1.0);
  // The world itself: obstacle 0 is displaced exactly while the fault lasts.
  SimOptions with, without;
  with.faults = plan;
  Simulator a(with), b(without);
  a.Reset(scene.scenario, scene.map, 1);
  b.Reset(scene.scenario, scene.map, 1);
  while (a.time() < 2.5 - 1e-9) {
    const Vec2 d = a.AllObstacles()[0].position - b.AllObstacles()[0].position;
    const double expected = plan.faults[0].ActiveAt(a.time()) ? 1.0 : 0.0;
    EXPECT_NEAR((d - expected * plan.faults[0].offset).norm(), 0.0, 1e-12) << "t = " << a.time();
    a.StepPhysics(VelocityCommand());
    b.StepPhysics(VelocityCommand());
  }
  // And a whole episode through it.
  for (const std::string arm : {"st-wp", "sh-wp"}) {
    SCOPED_TRACE(arm);
    RunWithFaults(arm, plan);
  }
}

TEST(Faults, NoFaultNoFaultsKeyAndDeterministic) {
  const Scene& scene = TestScene();
  experiments::PlannerSettings settings;
  SimOptions sim;
  sim.time_limit = 10.0;
  std::string first;
  for (int k = 0; k < 2; ++k) {
    auto generator =
        experiments::MakeGenerator("st-wp", settings, EffectiveRobot(scene.scenario, sim));
    auto local = experiments::MakeLocalPlanner("orca", settings);
    const std::string json = EpisodeResultToJson(
        RunEpisode(scene.scenario, scene.map, generator.get(), local.get(), sim, 5), false);
    EXPECT_EQ(json.find("\"faults\""), std::string::npos);
    EXPECT_NE(json.find("\"fallbacks\""), std::string::npos);
    if (k == 0) first = json;
    else EXPECT_EQ(json, first);
  }
  // A faulted run is deterministic too.
  const FaultRun one = RunWithFaults("st-wp", SingleFault(FaultKind::kBackendNan, 1.0, 4.0), 8.0);
  const FaultRun two = RunWithFaults("st-wp", SingleFault(FaultKind::kBackendNan, 1.0, 4.0), 8.0);
  EXPECT_EQ(one.json, two.json);
}

TEST(Faults, PlansAreValidated) {
  std::string error;
  Fault f;
  f.from_s = -1.0;
  FaultPlan plan;
  plan.faults.push_back(f);
  EXPECT_FALSE(plan.IsValid(&error));
  EXPECT_NE(error.find("faults[0]"), std::string::npos) << error;
  EXPECT_NE(error.find("from_s"), std::string::npos) << error;
  plan.faults[0].from_s = 2.0;
  plan.faults[0].until_s = 2.0;
  EXPECT_FALSE(plan.IsValid(&error));
  EXPECT_NE(error.find("until_s"), std::string::npos) << error;
  SimOptions sim;
  sim.faults = plan;
  EXPECT_FALSE(sim.IsValid(&error));
  EXPECT_EQ(error.rfind("SimOptions.faults.faults[0].until_s = 2. Violated", 0), 0u) << error;
  for (FaultKind k : AllFaultKinds()) EXPECT_EQ(FaultKindFromString(ToString(k)), k);
  EXPECT_FALSE(FaultKindFromString("bogus").has_value());
}

}  // namespace
}  // namespace stwp
