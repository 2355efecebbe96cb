// The dense check against a brute-force reference: the same samples evaluated through
// UniformBspline::Evaluate / Velocity and the ESDF, on splines of every degree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "scenes.hpp"
#include "stwp/backend/trajectory_check.hpp"

namespace stwp::backend {
namespace {

using testing::MakeRoom;

struct Reference {
  double min_wall = std::numeric_limits<double>::infinity();
  double min_obstacle = std::numeric_limits<double>::infinity();
  double max_speed = 0.0;
  bool wall_free = true;
};

// Samples at the check's own times (no start-overlap handling: the splines start free).
Reference BruteForce(const UniformBspline& spline, const RefineProblem& problem, int steps) {
  Reference r;
  const double duration = spline.duration();
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(duration, k * (duration / steps));
    const Vec2 x = spline.Evaluate(t);
    const double wall = problem.map->esdf.Distance(x) - problem.map->robot_radius;
    r.min_wall = std::min(r.min_wall, wall);
    if (!(wall >= 0.0)) r.wall_free = false;
    for (const Obstacle& o : problem.obstacles) {
      r.min_obstacle = std::min(r.min_obstacle, (x - o.PositionAt(t)).norm() -
                                                    problem.map->robot_radius - o.radius);
    }
    r.max_speed = std::max(r.max_speed, spline.Velocity(t).norm());
  }
  return r;
}

TEST(CheckTrajectory, MatchesABruteForceReferenceForEveryDegree) {
  auto map = MakeRoom(12.0, 8.0, {{Vec2(5.5, 2.0), Vec2(6.5, 4.2)}});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  int compared = 0, colliding = 0;
  for (int degree : {2, 3, 4, 5}) {
    for (int trial = 0; trial < 8; ++trial) {
      const int n = degree + 4 + trial * 3;
      Eigen::Matrix2Xd q(2, n);
      for (int j = 0; j < n; ++j) {
        q.col(j) = Vec2(1.5 + 9.0 * j / (n - 1), 4.5 + jitter(rng));
      }
      const UniformBspline spline(q, degree, 0.3 + 0.05 * trial);
      RefineProblem problem;
      problem.map = map;
      problem.initial = spline;
      problem.obstacles.push_back({-1, Vec2(8.0, 6.5), Vec2(-0.2, -0.3), 0.3});
      TrajectoryCheckOptions options;
      const TrajectoryCheck check = CheckTrajectory(spline, problem, options);
      ASSERT_TRUE(check.checked);
      const Reference ref = BruteForce(spline, problem, check.samples - 1);
      EXPECT_NEAR(check.min_wall_clearance, ref.min_wall, 1e-9) << "degree " << degree;
      EXPECT_NEAR(check.min_obstacle_clearance, ref.min_obstacle, 1e-9) << "degree " << degree;
      EXPECT_NEAR(check.max_speed, ref.max_speed, 1e-9 * std::max(1.0, ref.max_speed))
          << "degree " << degree;
      EXPECT_EQ(check.wall_free, ref.wall_free) << "degree " << degree;
      // Samples no further apart than the check's spacing allows.
      const double vbound = spline.MaxVelocityControlNorm();
      EXPECT_LE(spline.duration() / (check.samples - 1) * vbound,
                options.max_sample_spacing + 1e-12);
      ++compared;
      if (!ref.wall_free) ++colliding;
    }
  }
  EXPECT_EQ(compared, 32);
  // Both outcomes occur, so the comparison covers hits as well as clear runs.
  EXPECT_GT(colliding, 0);
  EXPECT_LT(colliding, compared);
}

}  // namespace
}  // namespace stwp::backend
