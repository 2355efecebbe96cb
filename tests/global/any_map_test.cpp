// The hybrid A* on maps of any resolution: MovingAI-style text maps (1 m cells) generated
// here, loaded with LoadMovingAiMap, searched with the default (map-derived) options.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "stwp/core/map_io.hpp"
#include "stwp/global/disc_test.hpp"
#include "stwp/global/global_planner.hpp"
#include "stwp/global/hybrid_astar.hpp"
#include "test_worlds.hpp"

namespace stwp {
namespace {

using testing::BruteForceSquareDistance;
using testing::FreeCellCentres;
using testing::MakeMaze;
using testing::MovingAiMazeText;
using testing::MovingAiRoomsText;
using testing::Painted;
using testing::WriteTextFile;

std::shared_ptr<const StaticMap> LoadText(const std::string& name, const std::string& text,
                                          double resolution) {
  return StaticMap::Build(LoadMovingAiMap(WriteTextFile(name, text), resolution), 0.3);
}

// Every point of the trajectory, 2 ms apart, keeps the robot disc clear of every blocked
// square (brute force over all cells, not the library's query); |v| <= v_max; it starts at the
// start and ends at the goal at rest.
void ExpectFollowsTheRule(HybridAStar& search, const HybridAStarResult& r) {
  const PolynomialTrajectory& traj = r.trajectory;
  ASSERT_FALSE(traj.empty());
  double min_clearance = std::numeric_limits<double>::infinity(), max_speed = 0.0;
  for (double t = 0.0; t <= traj.duration(); t += 0.002) {
    min_clearance = std::min(min_clearance, BruteForceSquareDistance(search.map().raw, traj.Position(t), 1.0));
    max_speed = std::max(max_speed, traj.Velocity(t).norm());
  }
  EXPECT_GE(min_clearance, search.map().robot_radius);
  EXPECT_LE(max_speed, search.robot().v_max + 1e-6);
  EXPECT_LT((traj.Position(0.0) - r.start_used).norm(), 1e-9);
  EXPECT_LT((traj.Position(traj.duration()) - r.goal_used).norm(), 1e-9);
  EXPECT_LT(traj.Velocity(traj.duration()).norm(), 1e-9);
}

// Random pairs of free cell centres, all connected by construction: every search is kExact.
void ExpectAllExact(const std::shared_ptr<const StaticMap>& map, int pairs, std::uint64_t seed,
                    int* fallbacks) {
  HybridAStar search(map);
  std::vector<Vec2> free;
  for (const Vec2& c : FreeCellCentres(map->raw)) {
    if (search.IsFree(c)) free.push_back(c);
  }
  ASSERT_GT(free.size(), 2u);
  std::mt19937_64 rng = MakeRng(seed, 0, "pairs");
  *fallbacks = 0;
  for (int k = 0; k < pairs; ++k) {
    const Vec2 a = free[UniformIndex(rng, free.size())];
    const Vec2 b = free[UniformIndex(rng, free.size())];
    const HybridAStarResult r = search.Plan(a, Vec2::Zero(), b);
    ASSERT_EQ(r.status, HybridAStarStatus::kExact)
        << "pair " << k << " (" << a.transpose() << ") -> (" << b.transpose() << "): "
        << r.message;
    ExpectFollowsTheRule(search, r);
    if (r.grid_fallback) ++*fallbacks;

  }
}

TEST(AnyMap, DerivedOptionsFollowTheMap) {
  const auto coarse = LoadText("derived_maze.map", MovingAiMazeText(1, 20, 20), 1.0);
  const HybridAStar on_coarse(coarse);
  // One map cell of heuristic grid on a 1 m map, a whole number of cells everywhere.
  EXPECT_DOUBLE_EQ(on_coarse.options().obstacle_heuristic_resolution, 1.0);
  EXPECT_DOUBLE_EQ(on_coarse.options().resolution, 0.1);
  EXPECT_GE(on_coarse.options().max_nodes, 200000);

  const auto fine = StaticMap::Build(MakeMaze(1, 4, 3), 0.3);  // 0.05 m cells
  const HybridAStar on_fine(fine);
  EXPECT_NEAR(on_fine.options().obstacle_heuristic_resolution, 0.2, 1e-12);
  EXPECT_NEAR(on_fine.options().resolution, 0.1, 1e-12);

  // A large map (for these bounds): the hash grid and the coarse grid stay within them.
  const auto large = StaticMap::Build(OccupancyGrid(300, 300, 1.0, Vec2::Zero(), Cell::kFree), 0.3);
  HybridAStarOptions bounded;
  bounded.max_hash_cells = 40000;
  bounded.max_coarse_cells = 5000;
  const HybridAStar on_large(large, bounded);
  const double hash = on_large.options().resolution;
  EXPECT_GT(hash, 1.0);
  EXPECT_LE(std::ceil(300.0 / hash) * std::ceil(300.0 / hash), 1.01 * 40000);
  const double coarse_res = on_large.options().obstacle_heuristic_resolution;
  EXPECT_DOUBLE_EQ(coarse_res, std::round(coarse_res));  // whole cells of 1 m
  EXPECT_LE(std::pow(std::ceil(300.0 / coarse_res), 2), 5000.0);
  EXPECT_EQ(on_large.options().max_nodes, 200000);  // the lower bound of the derived pool

  HybridAStarOptions bad;
  bad.fallback_expansions = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("fallback_expansions"), std::string::npos) << error;
}

TEST(AnyMap, OneMetreMazeIsAlwaysExact) {
  // Corridors one cell (1 m) wide: 0.4 m of free width for the robot centre.
  int fallbacks = 0;
  ExpectAllExact(LoadText("maze_1m.map", MovingAiMazeText(7, 16, 16), 1.0), 20, 7, &fallbacks);
  RecordProperty("fallbacks", fallbacks);
}

TEST(AnyMap, OneMetreRoomsAreAlwaysExact) {
  int fallbacks = 0;
  ExpectAllExact(LoadText("rooms_1m.map", MovingAiRoomsText(3, 8, 8, 7), 1.0), 25, 3,
                 &fallbacks);
  RecordProperty("fallbacks", fallbacks);
}

TEST(AnyMap, FineMazeIsAlwaysExact) {
  // The same kind of maze, each character painted as 5 x 5 cells of 0.2 m.
  int fallbacks = 0;
  ExpectAllExact(LoadText("maze_02m.map", Painted(MovingAiMazeText(11, 12, 12), 5), 0.2), 10,
                 11, &fallbacks);
}

TEST(AnyMap, FallbackMakesTheSearchComplete) {
  // A tiny node pool forces the fallback; the result is still kExact and follows the rule.
  const auto map = LoadText("maze_fallback.map", MovingAiMazeText(5, 10, 10), 1.0);
  HybridAStarOptions o;
  o.max_nodes = 50;
  HybridAStar search(map, o);
  const Vec2 a(1.5, 1.5), b(19.5, 19.5);  // opposite corners (file rows flipped: both free)
  const HybridAStarResult r = search.Plan(a, Vec2(0.2, 0.0), b);
  ASSERT_EQ(r.status, HybridAStarStatus::kExact) << r.message;
  EXPECT_TRUE(r.grid_fallback);
  ExpectFollowsTheRule(search, r);
  EXPECT_LT((r.trajectory.Velocity(0.0) - Vec2(0.2, 0.0)).norm(), 1e-9);

  // Without the fallback the same pool ends approximate.
  o.grid_fallback = false;
  HybridAStar without(map, o);
  EXPECT_EQ(without.Plan(a, Vec2::Zero(), b).status, HybridAStarStatus::kApproximate);
}

class DiscClearanceAt : public ::testing::TestWithParam<double> {};

// At every resolution from 0.01 m to 2 m per cell: whatever the search's segment check accepts
// and every global plan keeps the robot disc clear of the blocked squares (brute force).
TEST_P(DiscClearanceAt, AcceptedMovesAndPlansAreCollisionFree) {
  const double res = GetParam();
  const int k = std::max(1, static_cast<int>(std::lround(1.2 / res)));  // ~1.2 m corridors
  const auto map = LoadText("clearance_" + std::to_string(k) + ".map",
                            Painted(MovingAiRoomsText(5, 2, 2, 2), k), res);
  const double r = map->robot_radius;
  HybridAStar search(map);
  std::mt19937_64 rng = MakeRng(5, 0, "segments");
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  int accepted = 0, rejected = 0;
  for (int n = 0; n < 300; ++n) {
    const Vec2 a(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
    if (!search.IsFree(a)) continue;
    const Vec2 v(UniformReal(rng, -0.7, 0.7), UniformReal(rng, -0.7, 0.7));
    const Vec2 u(UniformReal(rng, -1.0, 1.0), UniformReal(rng, -1.0, 1.0));
    const TrajectorySegment s = TrajectorySegment::ConstantInput(a, v, u, 0.8);
    const double speed = std::max(v.norm(), (v + 0.8 * u).norm());
    if (!search.IsSegmentFree(s, speed)) {
      ++rejected;
      continue;
    }
    ++accepted;
    double worst = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= 1000; ++j) {
      worst = std::min(worst, BruteForceSquareDistance(map->raw, s.Position(0.8 * j / 1000), r + 0.01));
    }
    EXPECT_GE(worst, r) << "segment from (" << a.transpose() << ")";
  }
  EXPECT_GT(accepted, 5);
  EXPECT_GT(rejected, 5);

  GlobalPlanner planner(map);
  const std::vector<Vec2> free = FreeCellCentres(map->raw);
  std::mt19937_64 pick = MakeRng(5, 1, "pairs");
  for (int n = 0; n < 4; ++n) {
    Vec2 a = free[UniformIndex(pick, free.size())], b = free[UniformIndex(pick, free.size())];
    if (!search.IsFree(a) || !search.IsFree(b)) continue;
    const GlobalPlan plan = planner.Plan(a, b);
    ASSERT_TRUE(plan.ok()) << plan.message;
    double worst = std::numeric_limits<double>::infinity();
    const double duration = plan.trajectory.duration();
    for (double t = 0.0; t <= duration; t += 0.002) {
      worst = std::min(worst, BruteForceSquareDistance(map->raw, plan.trajectory.Evaluate(t), r + 0.01));
    }
    EXPECT_GE(worst, r) << plan.message;
  }
}

INSTANTIATE_TEST_SUITE_P(Resolutions, DiscClearanceAt, ::testing::Values(0.01, 0.05, 0.1, 0.2, 1.0, 2.0));

class DiscTestAt : public ::testing::TestWithParam<double> {};

// A 2 x 2 room map (seeded), each cell painted so that corridors are ~1.2 m wide at `res`.
std::shared_ptr<const StaticMap> PaintedRooms(const std::string& stem, std::uint64_t seed,
                                              double res) {
  const int k = std::max(1, static_cast<int>(std::lround(1.2 / res)));
  return LoadText(stem + "_" + std::to_string(k) + ".map",
                  Painted(MovingAiRoomsText(seed, 2, 2, 2), k), res);
}

// DiscTest answers exactly what a brute-force disc-versus-squares distance answers, for radii
// below and above one cell, at points spread over the map and its walls; the lower bound it
// returns with a clear point is one.
TEST_P(DiscTestAt, MatchesBruteForce) {
  const auto map = PaintedRooms("disc_test", 6, GetParam());
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  for (double radius : {0.35, 0.4, 0.9, 2.5}) {
    const DiscTest test(map.get(), radius);
    std::mt19937_64 rng = MakeRng(6, static_cast<std::uint64_t>(radius * 100), "disc-test");
    int clear = 0, blocked = 0;
    for (int n = 0; n < 4000; ++n) {
      const Vec2 p(UniformReal(rng, lo.x() - 0.1, hi.x() + 0.1),
                   UniformReal(rng, lo.y() - 0.1, hi.y() + 0.1));
      const double exact = BruteForceSquareDistance(map->raw, p, radius + 10.0);
      double lower = 0.0;
      const bool answer = test.Clear(p, &lower);
      ASSERT_EQ(answer, exact >= radius) << "p (" << p.transpose() << "), radius " << radius
                                         << ", exact distance " << exact;
      EXPECT_EQ(answer, map->DiscClear(p, radius));
      if (answer) {
        ++clear;
        EXPECT_LE(lower, exact + 1e-9) << "p (" << p.transpose() << ")";
      } else {
        ++blocked;
      }
    }
    if (radius < 0.5) {
      EXPECT_GT(clear, 50) << "radius " << radius;
    }
    EXPECT_GT(blocked, 50) << "radius " << radius;
  }
}

INSTANTIATE_TEST_SUITE_P(Resolutions, DiscTestAt, ::testing::Values(0.01, 0.05, 0.2, 1.0, 2.0));

class DiscTestSweepAt : public ::testing::TestWithParam<double> {};

// DiscTest (HybridAStar's point rule) and the core disc sweep are one test: at every point
// DiscTest::Clear(p) == StaticMap::SweepClear(p, p, radius), and along straight segments a
// clear sweep has every DiscTest sample clear while a sample DiscTest rejects makes the sweep
// not clear.
TEST_P(DiscTestSweepAt, AgreesWithTheDiscSweep) {
  const auto map = PaintedRooms("disc_sweep", 8, GetParam());
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  for (double radius : {0.35, 0.9, 2.5}) {
    const DiscTest test(map.get(), radius);
    std::mt19937_64 rng = MakeRng(8, static_cast<std::uint64_t>(radius * 100), "disc-sweep");
    int clear = 0, blocked = 0;
    for (int n = 0; n < 600; ++n) {
      const Vec2 a(UniformReal(rng, lo.x() - 0.1, hi.x() + 0.1),
                   UniformReal(rng, lo.y() - 0.1, hi.y() + 0.1));
      ASSERT_EQ(test.Clear(a), map->SweepClear(a, a, radius)) << "p (" << a.transpose() << ")";
      const Vec2 b = a + Vec2(UniformReal(rng, -1.0, 1.0), UniformReal(rng, -1.0, 1.0));
      const bool sweep = map->SweepClear(a, b, radius);
      bool samples = true;
      for (int k = 0; k <= 64 && samples; ++k) samples = test.Clear(a + (b - a) * (k / 64.0));
      if (sweep) {
        EXPECT_TRUE(samples) << "a (" << a.transpose() << "), b (" << b.transpose() << ")";
      }
      if (!samples) {
        EXPECT_FALSE(sweep);
      }
      (sweep ? clear : blocked) += 1;
    }
    // The rooms fit the smallest disc only: its sweeps exercise the clear branch.
    if (radius < 0.5) {
      EXPECT_GT(clear, 10) << "radius " << radius;
    }
    EXPECT_GT(blocked, 20) << "radius " << radius;
  }
}

INSTANTIATE_TEST_SUITE_P(Resolutions, DiscTestSweepAt, ::testing::Values(0.01, 0.05, 0.2, 1.0, 2.0));

class DiscTestTablesAt : public ::testing::TestWithParam<double> {};

// CentreClear (the ESDF bounds at a cell centre) answers what the brute-force distance
// answers at that centre, and a test made by WithRadius from another radius's tables answers
// what a test built for its own radius answers.
TEST_P(DiscTestTablesAt, CentreRuleAndSharedTablesAreExact) {
  const auto map = PaintedRooms("disc_tables", 7, GetParam());
  const Vec2 lo = map->raw.min_corner(), hi = map->raw.max_corner();
  // Tables with the neighbour masks (a radius below a cell on the 1 m and 2 m maps), and
  // without them (2.5 m), which WithRadius must not reuse for a radius below a cell.
  const DiscTest base(map.get(), 0.35), wide(map.get(), 2.5);
  for (double radius : {0.35, 0.4, 0.9, 2.5}) {
    const DiscTest own(map.get(), radius);
    const DiscTest shared = base.WithRadius(radius), from_wide = wide.WithRadius(radius);
    EXPECT_EQ(shared.radius(), radius);
    std::mt19937_64 rng = MakeRng(7, static_cast<std::uint64_t>(radius * 100), "disc-tables");
    int clear = 0, blocked = 0;
    for (int n = 0; n < 3000; ++n) {
      const int ix = static_cast<int>(UniformIndex(rng, static_cast<std::size_t>(map->raw.width())));
      const int iy = static_cast<int>(UniformIndex(rng, static_cast<std::size_t>(map->raw.height())));
      const Vec2 c = map->raw.CellToWorld(ix, iy);
      const double distance =
          map->raw.IsBlocked(ix, iy) ? -1.0 : BruteForceSquareDistance(map->raw, c, radius + 10.0);
      // Centres lie on the lattice of the squares: skip the exact ties (distance == radius up
      // to rounding), where the two computations may round to different sides.
      if (std::abs(distance - radius) < 1e-9) continue;
      const bool exact = distance >= radius;
      ASSERT_EQ(own.CentreClear(ix, iy), exact) << "cell (" << ix << ", " << iy << "), radius " << radius;
      ASSERT_EQ(shared.CentreClear(ix, iy), exact);
      (exact ? clear : blocked) += 1;
      const Vec2 p(UniformReal(rng, lo.x(), hi.x()), UniformReal(rng, lo.y(), hi.y()));
      double lower_own = 0.0, lower_shared = 0.0;
      ASSERT_EQ(shared.Clear(p, &lower_shared), own.Clear(p, &lower_own)) << "p (" << p.transpose() << ")";
      EXPECT_EQ(lower_shared, lower_own);
      ASSERT_EQ(from_wide.Clear(p), own.Clear(p)) << "p (" << p.transpose() << ")";
    }
    if (radius < 0.5) {
      EXPECT_GT(clear, 50) << "radius " << radius;
    }
    EXPECT_GT(blocked, 50) << "radius " << radius;
    // CentresClear: CentreClear at every candidate cell (every other cell a candidate).
    std::vector<std::uint8_t> candidate(map->raw.cells().size());
    for (std::size_t i = 0; i < candidate.size(); ++i) candidate[i] = (i / 3) % 2 == 0;
    const std::vector<std::uint8_t> all = own.CentresClear(candidate);
    int mismatches = 0;
    for (int iy = 0; iy < map->raw.height(); ++iy) {
      for (int ix = 0; ix < map->raw.width(); ++ix) {
        const std::size_t i = static_cast<std::size_t>(map->raw.Index(ix, iy));
        const bool expected = candidate[i] && own.CentreClear(ix, iy);
        if ((all[i] != 0) != expected) ++mismatches;
      }
    }
    EXPECT_EQ(mismatches, 0) << "radius " << radius;
  }
}

INSTANTIATE_TEST_SUITE_P(Resolutions, DiscTestTablesAt, ::testing::Values(0.05, 0.2, 1.0, 2.0));

}  // namespace
}  // namespace stwp
