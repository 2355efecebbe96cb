// Both refiners on seeded scenes (walls + moving obstacles): the refined spline is
// collision-free against walls and predicted obstacles, within limits, smoother than a jerky
// initial path; a path through an obstacle is pushed out; Ceres and Ipopt agree; a failed or
// interrupted solve never hands out an unchecked trajectory.
#include <gtest/gtest.h>

#include <map>
#include <memory>

#include "scenes.hpp"
#include "stwp/backend/ceres_refiner.hpp"
#include "stwp/backend/initial_path.hpp"
#include "stwp/backend/ipopt_refiner.hpp"
#include "stwp/backend/trajectory_check.hpp"

namespace stwp::backend {
namespace {

using testing::Box;
using testing::LineProblem;
using testing::MakeRoom;
using testing::SeededScene;

// Independent re-check of a returned trajectory with the default check options.
void ExpectUsableAndValid(const RefineProblem& problem, const RefineResult& r,
                          const std::string& what) {
  ASSERT_TRUE(r.ok()) << what << ": " << r.message;
  const TrajectoryCheck c = CheckTrajectory(r.spline, problem, TrajectoryCheckOptions());
  EXPECT_TRUE(c.wall_free) << what << ": " << c.Describe();
  EXPECT_TRUE(c.obstacle_free) << what << ": " << c.Describe();
  EXPECT_TRUE(c.velocity_ok) << what << ": " << c.Describe();
  EXPECT_TRUE(c.acceleration_ok) << what << ": " << c.Describe();
  // Ends where asked: the fixed control points are untouched.
  const Eigen::Matrix2Xd& q0 = problem.initial.control_points();
  const Eigen::Matrix2Xd& q = r.spline.control_points();
  ASSERT_EQ(q.cols(), q0.cols());
  for (int j : {0, 1, 2, static_cast<int>(q.cols()) - 3, static_cast<int>(q.cols()) - 2,
                static_cast<int>(q.cols()) - 1}) {
    EXPECT_LT((q.col(j) - q0.col(j)).norm(), 1e-12) << what << ": fixed point " << j << " moved";
  }
}

std::unique_ptr<BsplineRefiner> MakeCeres(CeresMethod method = CeresMethod::kSparseNormalCholesky) {
  CeresRefiner::Options o;
  o.method = method;
  return std::make_unique<CeresRefiner>(o);
}

TEST(Refiners, SeededScenesAreCollisionFreeAndWithinLimits) {
  // Static scenes: every refiner succeeds on every seed. Scenes with three crossing
  // obstacles can trap a local optimiser between a wall and an obstacle (the result is then
  // flagged, never handed out unchecked); each refiner must solve at least 5 of 6.
  std::map<std::string, int> dynamic_successes;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    for (int obstacles : {0, 3}) {
      const RefineProblem problem = SeededScene(seed, obstacles);
      ASSERT_FALSE(CheckTrajectory(problem.initial, problem, {}).wall_free)
          << "the scene's initial line should cross the block";
      std::vector<std::unique_ptr<BsplineRefiner>> refiners;
      refiners.push_back(MakeCeres());
      refiners.push_back(std::make_unique<IpoptRefiner>());
      // L-BFGS stops at its iteration limit short of convergence: good enough for walls
      // (the map1 benchmark), not reliably for moving obstacles (docs/backend.md).
      if (obstacles == 0) refiners.push_back(MakeCeres(CeresMethod::kGradientLbfgs));
      for (auto& refiner : refiners) {
        const RefineResult r = refiner->Refine(problem);
        const std::string name = refiner->name() + "/" + refiner->solver_name();
        const std::string what =
            name + " seed " + std::to_string(seed) + " obstacles " + std::to_string(obstacles);
        if (obstacles == 0) {
          EXPECT_EQ(r.status, RefineStatus::kSuccess) << what << ": " << r.message;
        } else if (r.status == RefineStatus::kSuccess) {
          ++dynamic_successes[name];
        }
        if (r.ok()) {
          ExpectUsableAndValid(problem, r, what);
        } else {
          EXPECT_FALSE(r.check.ok()) << what;
        }
      }
    }
  }
  EXPECT_GE(dynamic_successes["ceres/sparse_normal_cholesky"], 5);
  EXPECT_GE(dynamic_successes["ipopt/ipopt-mumps-exact"], 5);
}

TEST(Refiners, PathThroughAnObstacleIsPushedOut) {
  auto map = MakeRoom(12.0, 8.0, {{Vec2(5.0, 3.0), Vec2(7.0, 5.0)}});
  const RefineProblem problem = LineProblem(map, Vec2(2.0, 4.1), Vec2(10.0, 3.9));
  // Several free control points start inside the inflated block.
  int inside = 0;
  for (int j = 3; j < problem.initial.num_control_points() - 3; ++j) {
    inside += map->inflated.IsBlockedWorld(problem.initial.control_points().col(j));
  }
  ASSERT_GE(inside, 3);
  for (auto& refiner : {MakeCeres(), std::unique_ptr<BsplineRefiner>(new IpoptRefiner())}) {
    const RefineResult r = refiner->Refine(problem);
    ExpectUsableAndValid(problem, r, refiner->name());
    EXPECT_EQ(r.status, RefineStatus::kSuccess) << r.message;
    EXPECT_GT(r.num_pairs, 0);
    for (int j = 0; j < r.refined.num_control_points(); ++j) {
      EXPECT_FALSE(map->inflated.IsBlockedWorld(r.refined.control_points().col(j)))
          << refiner->name() << ": control point " << j << " still inside";
    }
  }
}

TEST(Refiners, JerkyInitialPathGetsSmoother) {
  // A front-end-like path: straight legs with sharp corners around a block, collision-free.
  auto map = MakeRoom(12.0, 8.0, {{Vec2(5.0, 3.0), Vec2(7.0, 5.0)}});
  const std::vector<Vec2> corners = {Vec2(2.0, 4.0), Vec2(4.2, 6.2), Vec2(7.8, 6.2),
                                     Vec2(10.0, 4.0)};
  std::vector<Vec2> points;
  std::vector<double> times;
  double t = 0.0;
  for (size_t k = 0; k + 1 < corners.size(); ++k) {
    const double len = (corners[k + 1] - corners[k]).norm();
    const int steps = static_cast<int>(std::ceil(len / 0.16));
    for (int i = 0; i < steps; ++i) {
      points.push_back(corners[k] +
                       (corners[k + 1] - corners[k]) * (static_cast<double>(i) / steps));
      times.push_back(t);
      t += len / steps / 0.8;
    }
  }
  points.push_back(corners.back());
  times.push_back(t);
  RefineProblem problem;
  problem.map = map;
  problem.initial = SplineFromTimedPath(points, times, 0.4, Vec2::Zero(), Vec2::Zero());
  problem.reference_points = points;
  problem.reference_times = times;
  for (double& ti : problem.reference_times) ti = std::min(ti, problem.initial.duration());
  for (auto& refiner : {MakeCeres(), std::unique_ptr<BsplineRefiner>(new IpoptRefiner())}) {
    const RefineResult r = refiner->Refine(problem);
    ExpectUsableAndValid(problem, r, refiner->name());
    EXPECT_LT(r.final_cost.smoothness, 0.8 * r.initial_cost.smoothness) << refiner->name();
  }
}

TEST(Refiners, MovingObstacleOnAFreeLineIsAvoided) {
  auto map = MakeRoom(12.0, 8.0, {});
  RefineProblem problem = LineProblem(map, Vec2(2.0, 4.0), Vec2(10.0, 4.0));
  // Crosses the line at its midpoint at the time the robot passes it.
  const double t_meet = 0.5 * problem.initial.duration();
  Obstacle o;
  o.velocity = Vec2(0.0, 0.5);
  o.position = problem.initial.Evaluate(t_meet) - o.velocity * t_meet;
  problem.obstacles.push_back(o);
  ASSERT_FALSE(CheckTrajectory(problem.initial, problem, {}).obstacle_free);
  for (auto& refiner : {MakeCeres(), std::unique_ptr<BsplineRefiner>(new IpoptRefiner())}) {
    const RefineResult r = refiner->Refine(problem);
    EXPECT_EQ(r.status, RefineStatus::kSuccess) << refiner->name() << ": " << r.message;
    ExpectUsableAndValid(problem, r, refiner->name());
    EXPECT_GT(r.num_dynamic_links, 0);
  }
}

TEST(Refiners, EsdfModelClearsAClippedCorner) {
  // The ESDF model pushes towards the nearest surface, so it suits paths that clip an
  // obstacle's end (a line through the middle of a wall is what the pairs are for).
  auto map = MakeRoom(12.0, 8.0, {{Vec2(5.8, 3.0), Vec2(6.2, 4.8)}});
  const RefineProblem problem = LineProblem(map, Vec2(2.0, 4.9), Vec2(10.0, 4.7));
  ASSERT_FALSE(CheckTrajectory(problem.initial, problem, {}).wall_free);
  CeresRefiner::Options o;
  o.method = CeresMethod::kSparseNormalCholesky;
  o.refine.static_model = StaticCollisionModel::kEsdf;
  CeresRefiner ceres(o);
  IpoptRefiner::Options io;
  io.refine.static_model = StaticCollisionModel::kEsdf;
  IpoptRefiner ipopt(io);
  for (BsplineRefiner* refiner :
       {static_cast<BsplineRefiner*>(&ceres), static_cast<BsplineRefiner*>(&ipopt)}) {
    const RefineResult r = refiner->Refine(problem);
    EXPECT_EQ(r.status, RefineStatus::kSuccess) << refiner->name() << ": " << r.message;
    ExpectUsableAndValid(problem, r, refiner->name() + " esdf");
  }
}

TEST(Refiners, CeresAndIpoptAgreeOnSmoothnessAndFeasibility) {
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const RefineProblem problem = SeededScene(seed, 0);
    const RefineResult c = MakeCeres()->Refine(problem);
    const RefineResult i = IpoptRefiner().Refine(problem);
    EXPECT_EQ(c.check.ok(), i.check.ok())
        << "seed " << seed << "\nceres: " << c.message << "\nipopt: " << i.message;
    if (c.status != RefineStatus::kSuccess || i.status != RefineStatus::kSuccess) continue;
    ++compared;
    EXPECT_NEAR(c.final_cost.smoothness / i.final_cost.smoothness, 1.0, 0.05)
        << "seed " << seed << ": ceres " << c.final_cost.smoothness << " ipopt "
        << i.final_cost.smoothness;
  }
  EXPECT_GE(compared, 6);
}

TEST(Refiners, SameInputSameResult) {
  const RefineProblem problem = SeededScene(5, 3);
  for (auto make :
       {+[] { return MakeCeres(); }, +[] { return MakeCeres(CeresMethod::kGradientLbfgs); },
        +[] { return std::unique_ptr<BsplineRefiner>(new IpoptRefiner()); }}) {
    const RefineResult a = make()->Refine(problem);
    const RefineResult b = make()->Refine(problem);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_TRUE(a.spline.control_points() == b.spline.control_points()) << a.backend;
  }
}

TEST(Refiners, InterruptedOrFailedSolvesNeverReturnAnUncheckedTrajectory) {
  const RefineProblem problem = SeededScene(2, 3);
  for (auto& refiner : {MakeCeres(), MakeCeres(CeresMethod::kGradientLbfgs),
                        std::unique_ptr<BsplineRefiner>(new IpoptRefiner())}) {
    for (std::int64_t iterations : {0, 1, 2}) {
      const RefineResult r =
          refiner->Refine(problem, Budget(std::numeric_limits<double>::infinity(), iterations));
      const std::string what = refiner->name() + " budget " + std::to_string(iterations);
      ASSERT_TRUE(r.check.checked) << what;
      // The attached check describes exactly the returned spline.
      const TrajectoryCheck again =
          CheckTrajectory(r.spline, problem, refiner->refine_options().check);
      EXPECT_EQ(again.ok(), r.check.ok()) << what;
      EXPECT_EQ(r.ok(), r.check.ok()) << what << ": " << r.message;
      if (iterations == 0) {
        EXPECT_EQ(r.solver_status, SolverStatus::kIterationLimit) << what;
        EXPECT_NE(r.status, RefineStatus::kSuccess) << what;
      }
      if (!r.ok()) {
        EXPECT_FALSE(r.fallback_reason.empty()) << what;
      }
    }
  }
}

TEST(Refiners, ImpossibleProblemFailsWithoutAUsableTrajectory) {
  // The goal lies inside a block: the fixed end points cannot be moved out.
  auto map = MakeRoom(12.0, 8.0, {{Vec2(8.5, 3.0), Vec2(11.0, 5.0)}});
  const RefineProblem problem = LineProblem(map, Vec2(2.0, 4.0), Vec2(10.0, 4.0));
  for (auto& refiner : {MakeCeres(), std::unique_ptr<BsplineRefiner>(new IpoptRefiner())}) {
    const RefineResult r = refiner->Refine(problem);
    EXPECT_EQ(r.status, RefineStatus::kFailed) << r.message;
    EXPECT_FALSE(r.ok());
    EXPECT_FALSE(r.check.wall_free);
    EXPECT_NE(r.message.find("no fallback passed"), std::string::npos) << r.message;
  }
}

TEST(Refiners, FallsBackToTheInitialSplineWhenItIsTheOnlyValidOne) {
  // A free initial line and a solver allowed no iterations: the initial spline is returned.
  auto map = MakeRoom(12.0, 8.0, {});
  const RefineProblem problem = LineProblem(map, Vec2(2.0, 4.0), Vec2(10.0, 4.0));
  const RefineResult r = MakeCeres()->Refine(problem, Budget(1e9, 0));
  EXPECT_EQ(r.status, RefineStatus::kFallbackInitial) << r.message;
  EXPECT_TRUE(r.spline.control_points() == problem.initial.control_points());
  EXPECT_TRUE(r.check.ok());
}

TEST(Refiners, InvalidInputIsReportedWithTheField) {
  RefineProblem problem = SeededScene(1, 1);
  problem.obstacles[0].radius = -1.0;
  RefineResult r = MakeCeres()->Refine(problem);
  EXPECT_EQ(r.status, RefineStatus::kInvalidInput);
  EXPECT_NE(r.message.find("obstacles[0].radius"), std::string::npos) << r.message;
  EXPECT_FALSE(r.ok());

  problem = SeededScene(1, 0);
  problem.clearance = 0.0;
  r = IpoptRefiner().Refine(problem);
  EXPECT_EQ(r.status, RefineStatus::kInvalidInput);
  EXPECT_NE(r.message.find("clearance"), std::string::npos) << r.message;

  problem = SeededScene(1, 0);
  problem.map = nullptr;
  EXPECT_EQ(MakeCeres()->Refine(problem).status, RefineStatus::kInvalidInput);

  CeresRefiner::Options bad;
  bad.max_iterations = 0;
  r = CeresRefiner(bad).Refine(SeededScene(1, 0));
  EXPECT_EQ(r.status, RefineStatus::kInvalidInput);
  EXPECT_NE(r.message.find("max_iterations"), std::string::npos) << r.message;
  std::string error;
  bad = CeresRefiner::Options();
  bad.refine.weights.smoothness = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_EQ(error.rfind("CeresRefinerOptions.refine.weights.smoothness = nan. Violated", 0), 0u)
      << error;
  bad = CeresRefiner::Options();
  bad.sparse_library = "magic";
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("sparse_library"), std::string::npos) << error;
  IpoptRefiner::Options ibad;
  ibad.print_level = 13;
  EXPECT_FALSE(ibad.IsValid(&error));
  EXPECT_NE(error.find("print_level"), std::string::npos) << error;
}

TEST(QuinticToTarget, StartsInTheStartStateAndEndsAtRest) {
  auto map = MakeRoom(12.0, 8.0, {});
  const RefineProblem problem = LineProblem(map, Vec2(2.0, 4.0), Vec2(9.0, 5.0));
  const UniformBspline q = QuinticToTarget(problem.initial, problem.limits);
  EXPECT_LT((q.Evaluate(0) - problem.initial.Evaluate(0)).norm(), 1e-3);
  EXPECT_LT((q.Evaluate(q.duration()) - Vec2(9.0, 5.0)).norm(), 1e-3);
  EXPECT_LT(q.Velocity(q.duration()).norm(), 1e-3);
  EXPECT_GE(q.duration(), problem.initial.duration() - 1e-9);
}

}  // namespace
}  // namespace stwp::backend
