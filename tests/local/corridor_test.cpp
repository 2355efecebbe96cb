// The wall scan of CADRL's feature set 3 and the corridor scenes it is trained and tested on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/crossing.hpp"
#include "stwp/local/value_network.hpp"

namespace stwp {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

/// Distance along the ray from p in direction `angle` to the first blocked square, marched
/// in 1 mm steps (brute force), capped at `cap`.
double MarchedRange(const OccupancyGrid& grid, const Vec2& p, double angle, double cap) {
  const Vec2 dir(std::cos(angle), std::sin(angle));
  for (double t = 0.0; t < cap; t += 0.001) {
    if (grid.IsBlockedWorld(p + t * dir)) return t;
  }
  return cap;
}

TEST(CadrlSenseWalls, MatchesABruteForceRayMarchOnCorridorScenes) {
  // The cell walk agrees with a 1 mm ray march on random points of random corridor scenes.
  const CorridorCrossingOptions options;
  std::mt19937_64 rng = MakeRng(5, 0, "sense-walls");
  int rays = 0, capped = 0;
  for (int scene_index = 0; scene_index < 6; ++scene_index) {
    const CrossingScene scene = MakeCorridorCrossing(options, 0.3, &rng);
    const StaticMap& map = *scene.map;
    const double tolerance = 0.0011;
    for (int k = 0; k < 20; ++k) {
      CadrlSelf self;
      do {
        self.position = Vec2(UniformReal(rng, map.raw.min_corner().x(), map.raw.max_corner().x()),
                             UniformReal(rng, map.raw.min_corner().y(), map.raw.max_corner().y()));
      } while (!map.IsFree(self.position, 0.05));
      self.goal = self.position + Vec2(UniformReal(rng, -5.0, 5.0), UniformReal(rng, -5.0, 5.0));
      CadrlSenseWalls(map, &self);
      const Vec2 to_goal = self.goal - self.position;
      const double phi = std::atan2(to_goal.y(), to_goal.x());
      for (int r = 0; r < kCadrlWallRays; ++r) {
        const double expected =
            MarchedRange(map.raw, self.position, phi + kTwoPi * r / kCadrlWallRays, kCadrlWallRange);
        const double got = self.wall_range[static_cast<std::size_t>(r)];
        EXPECT_NEAR(got, expected, tolerance) << "scene " << scene_index << " ray " << r;
        EXPECT_LE(got, kCadrlWallRange);
        ++rays;
        capped += got == kCadrlWallRange;
      }
    }
  }
  // Both kinds of rays were seen: walls within range and open directions.
  EXPECT_GT(capped, 0);
  EXPECT_LT(capped, rays);
}

TEST(CadrlJointState, FeatureSetThreeAppendsTheWallScanInTheGoalFrame) {
  // A corridor along x of width 2: a robot on its axis heading along it sees the side walls
  // at 1 m on rays 2 and 6 (left and right of the goal direction), nothing ahead or behind.
  OccupancyGrid grid(200, 40, 0.05, Vec2(-5.0, -1.0), Cell::kFree);
  for (int ix = 0; ix < grid.width(); ++ix) {
    grid.set(ix, 0, Cell::kOccupied);
    grid.set(ix, grid.height() - 1, Cell::kOccupied);
  }
  const auto map = StaticMap::Build(grid, 0.3);
  CadrlSelf self;
  self.position = Vec2(0.0, 0.0);
  self.goal = Vec2(4.0, 0.0);
  CadrlSenseWalls(*map, &self);
  EXPECT_EQ(self.wall_range[0], kCadrlWallRange);
  EXPECT_EQ(self.wall_range[4], kCadrlWallRange);
  EXPECT_NEAR(self.wall_range[2], 0.95, 1e-9);  // the wall cell's square begins at y = 0.95
  EXPECT_NEAR(self.wall_range[6], 0.95, 1e-9);
  Obstacle other;
  other.position = Vec2(2.0, 0.5);
  double f2[kCadrlFeatures], f3[kCadrlMaxFeatures];
  ASSERT_EQ(CadrlFeatureCount(kCadrlWallFeatureSet), kCadrlMaxFeatures);
  CadrlJointState(self, other, f2, kCadrlFeatureSet);
  CadrlJointState(self, other, f3, kCadrlWallFeatureSet);
  for (int i = 0; i < kCadrlFeatures; ++i) EXPECT_EQ(f2[i], f3[i]) << i;
  for (int r = 0; r < kCadrlWallRays; ++r)
    EXPECT_EQ(f3[kCadrlFeatures + r], self.wall_range[static_cast<std::size_t>(r)]) << r;
  // The goal on the other side turns the frame by pi: the same walls on the same rays.
  CadrlSelf back = self;
  back.goal = Vec2(-4.0, 0.0);
  CadrlSenseWalls(*map, &back);
  EXPECT_NEAR(back.wall_range[2], self.wall_range[6], 1e-9);
  EXPECT_NEAR(back.wall_range[6], self.wall_range[2], 1e-9);
}

TEST(CorridorCrossing, ScenesAreValidAndSeeded) {
  const CorridorCrossingOptions options;
  for (int e = 0; e < 30; ++e) {
    std::mt19937_64 a = MakeRng(9, static_cast<std::uint64_t>(e), "corridor-crossing");
    std::mt19937_64 b = MakeRng(9, static_cast<std::uint64_t>(e), "corridor-crossing");
    const CrossingScene s = MakeCorridorCrossing(options, 0.3, &a);
    const CrossingScene t = MakeCorridorCrossing(options, 0.3, &b);
    ASSERT_TRUE(s.map);
    EXPECT_EQ(s.map->raw.cells(), t.map->raw.cells());
    EXPECT_EQ(s.start, t.start);
    ASSERT_EQ(s.agents.size(), t.agents.size());
    ASSERT_EQ(s.scripts.size(), s.agents.size());
    // The robot starts and ends with room to spare; every agent's walk stays off the walls.
    EXPECT_TRUE(s.map->IsFree(s.start, 0.1)) << "scene " << e;
    EXPECT_TRUE(s.map->IsFree(s.goal, 0.1)) << "scene " << e;
    for (std::size_t i = 0; i < s.agents.size(); ++i) {
      const AgentScript& script = s.scripts[i];
      const double r = s.agents[i].disc.radius;
      for (double u = 0.0; u <= 1.0; u += 0.05) {
        const Vec2 p = script.a + u * (script.b - script.a);
        EXPECT_GE(s.map->esdf.Distance(p), r - s.map->raw.resolution())
            << "scene " << e << " agent " << i << " at u = " << u;
      }
      EXPECT_GE((s.agents[i].disc.position - s.start).norm(), 0.3 + r + 1.0);
    }
  }
}

TEST(CorridorCrossing, ScriptedAgentsWalkTheirLegAndWaitForTheirTrigger) {
  CrossingScene scene;
  OccupancyGrid grid(200, 100, 0.05, Vec2(-2.0, -2.5), Cell::kFree);
  scene.map = StaticMap::Build(grid, 0.3);
  scene.start = Vec2(0.0, 0.0);
  scene.goal = Vec2(6.0, 0.0);
  scene.time_limit = 20.0;
  CrowdAgent walker;
  walker.disc.position = Vec2(3.0, -1.5);
  walker.preferred_speed = walker.max_speed = 0.5;
  CrowdAgent waiter = walker;
  waiter.disc.position = Vec2(6.0, -1.5);
  scene.agents = {walker, waiter};
  scene.scripts = {{Vec2(3.0, -1.5), Vec2(3.0, 1.5), 0.0, 0.0},
                   {Vec2(6.0, -1.5), Vec2(6.0, 1.5), 2.0, 0.0}};
  CrossingWorld world;
  world.Reset(scene, 1);
  double lowest = 10.0, highest = -10.0;
  bool waited = false, walked_after = false;
  for (int k = 0; k < 300 && !world.done(); ++k) {
    // The robot stands still for 10 s, then drives to x = 5 (within 2 m of the waiter's leg).
    VelocityCommand cmd;
    cmd.v = k < 100 ? 0.0 : 0.5;
    world.Advance(cmd, 0.05);
    const Vec2 p = world.sim().agent(0).position;
    EXPECT_NEAR(p.x(), 3.0, 1e-9);
    lowest = std::min(lowest, p.y());
    highest = std::max(highest, p.y());
    const Vec2 q = world.sim().agent(1).position;
    const double robot_to_leg = (world.sim().robot().position - Vec2(6.0, 0.0)).norm();
    if (robot_to_leg > 2.05) {
      EXPECT_NEAR((q - Vec2(6.0, -1.5)).norm(), 0.0, 1e-9) << "moved before its trigger";
      waited = true;
    } else if (q.y() > -1.4) {
      walked_after = true;
    }
  }
  // The walker went from one end to the other and came back (yoyo) without leaving its leg.
  EXPECT_NEAR(lowest, -1.5, 1e-6);
  EXPECT_NEAR(highest, 1.5, 0.03);
  EXPECT_GE(lowest, -1.5 - 1e-9);
  EXPECT_LE(highest, 1.5 + 1e-9);
  EXPECT_TRUE(waited);
  EXPECT_TRUE(walked_after);
}

TEST(CorridorCrossing, InvalidOptionsNameTheField) {
  CorridorCrossingOptions o;
  o.max_agent_radius = 1.0;  // a 2 m obstacle does not fit a 1.6 m corridor
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_agent_radius"), std::string::npos) << error;
  std::mt19937_64 rng(1);
  EXPECT_THROW(MakeCorridorCrossing(o, 0.3, &rng), InputError);
}

TEST(CadrlNetworkFile, EitherFeatureSetLoadsAndAnotherIsRefusedNamingTheFile) {
  const std::string dir = ::testing::TempDir();
  for (std::uint32_t fs : {kCadrlFeatureSet, kCadrlWallFeatureSet}) {
    ValueNetwork net(ValueNetwork::DefaultShape(CadrlFeatureCount(fs)), fs);
    net.InitializeRandom(3);
    const std::string path = dir + "/cadrl_fs" + std::to_string(fs) + ".bin";
    net.Save(path);
    const auto loaded = LoadCadrlNetwork(path);
    EXPECT_EQ(loaded->feature_set(), fs);
    const CadrlPolicy policy(loaded, CadrlOptions());
    EXPECT_EQ(policy.feature_set(), fs);
  }
  ValueNetwork wrong(ValueNetwork::DefaultShape(kCadrlFeatures), 7);
  wrong.InitializeRandom(3);
  const std::string path = dir + "/cadrl_fs7.bin";
  wrong.Save(path);
  try {
    LoadCadrlNetwork(path);
    ADD_FAILURE() << "feature set 7 loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("feature_set"), std::string::npos) << e.what();
  }
  // Feature set 3 with the inputs of set 2 is refused too.
  ValueNetwork short_inputs(ValueNetwork::DefaultShape(kCadrlFeatures), kCadrlWallFeatureSet);
  short_inputs.InitializeRandom(3);
  short_inputs.Save(path);
  EXPECT_THROW(LoadCadrlNetwork(path), InputError);
}

TEST(CadrlPolicy, WallScanNetworkDecidesNearWallsAndIsDeterministic) {
  // A feature-set-3 network in a corridor scene: decisions respect the wall veto, and the
  // same observation gives the same decision.
  auto net = std::make_shared<ValueNetwork>(
      ValueNetwork::DefaultShape(CadrlFeatureCount(kCadrlWallFeatureSet)), kCadrlWallFeatureSet);
  net->InitializeRandom(4);
  const CadrlPolicy policy(net, CadrlOptions());
  std::mt19937_64 rng = MakeRng(2, 0, "corridor-crossing");
  const CrossingScene scene = MakeCorridorCrossing(CorridorCrossingOptions(), 0.3, &rng);
  CrossingWorld world;
  world.Reset(scene, 1);
  const LocalObservation& obs = world.Observe();
  const CadrlDecision a = policy.Decide(obs);
  const CadrlDecision b = policy.Decide(obs);
  EXPECT_EQ(a.action.v, b.action.v);
  EXPECT_EQ(a.action.omega, b.action.omega);
  EXPECT_EQ(a.q_value, b.q_value);
  EXPECT_EQ(a.num_actions, 35);
}

}  // namespace
}  // namespace stwp
