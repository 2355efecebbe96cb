#include "stwp/global/smoothing_terms.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "gradient_check.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "test_worlds.hpp"

namespace stwp {
namespace {

// The shared gradient check (tests/common/gradient_check.hpp) at one 2-vector per block.
void ExpectJacobiansMatch(const ceres::CostFunction& f, const std::vector<Vec2>& points) {
  std::vector<const double*> blocks;
  for (const Vec2& p : points) blocks.push_back(p.data());
  EXPECT_TRUE(test::JacobiansMatch(f, blocks));
}

// Four control points within `spread` of `centre` and a parameter u in [0.1, 0.9]; returns the
// spline point sum_k b_k(u) Q_k.
Vec2 RandomWindowPoint(std::mt19937_64& rng, const Vec2& centre, double spread,
                       std::vector<Vec2>* q, double* u) {
  q->assign(4, Vec2::Zero());
  for (Vec2& c : *q) c = centre + Vec2(UniformReal(rng, -spread, spread), UniformReal(rng, -spread, spread));
  *u = UniformReal(rng, 0.1, 0.9);
  const std::array<double, 4> b = CubicBasis(*u);
  Vec2 p = Vec2::Zero();
  for (int k = 0; k < 4; ++k) p += b[k] * (*q)[k];
  return p;
}

TEST(SmoothingTerms, JerkJacobian) {
  std::mt19937_64 rng = MakeRng(1, 0, "jerk");
  const auto f = MakeJerkResidual(2.0);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Vec2> q(4);
    for (Vec2& p : q) p = Vec2(UniformReal(rng, -2, 2), UniformReal(rng, -2, 2));
    ExpectJacobiansMatch(*f, q);
  }
}

TEST(SmoothingTerms, ClearanceJacobianNearWalls) {
  // A room with a pillar: probe points in the active region (within `safe` of the pillar),
  // away from cell seams where the bilinear gradient is one-sided.
  OccupancyGrid grid(120, 120, 0.05, Vec2::Zero(), Cell::kFree);
  grid.FillCircle(Vec2(3.0, 3.0), 0.6);
  auto map = StaticMap::Build(grid, 0.3);
  std::mt19937_64 rng = MakeRng(2, 0, "clearance");
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Vec2 centre(UniformReal(rng, 1.5, 4.5), UniformReal(rng, 1.5, 4.5));
    std::vector<Vec2> q;
    double u = 0.0;
    const Vec2 p = RandomWindowPoint(rng, centre, 0.1, &q, &u);
    // Skip samples within 1e-4 cell of a seam of the cell-centre lattice.
    const Vec2 f = (p / 0.05 - Vec2::Constant(0.5));
    const Vec2 frac = f - f.array().floor().matrix();
    if ((frac.array() < 1e-3).any() || (frac.array() > 1.0 - 1e-3).any()) continue;
    const double d = map->esdf_inflated.Distance(p);
    if (d >= 0.5) continue;
    ++active;
    ClearanceResidual residual(&map->esdf_inflated, u, 0.5, 3.0);
    ExpectJacobiansMatch(residual, q);
  }
  EXPECT_GT(active, 5);
}

TEST(SmoothingTerms, SquareDistanceMatchesBruteForce) {
  // 1 m cells, three blocked cells and the outside: the exact distance to the squares within
  // the reach, and its gradient the unit vector away from the nearest blocked point.
  OccupancyGrid grid(12, 10, 1.0, Vec2::Zero(), Cell::kFree);
  grid.set(4, 4, Cell::kOccupied);
  grid.set(5, 4, Cell::kOccupied);
  grid.set(8, 6, Cell::kOccupied);
  auto map = StaticMap::Build(grid, 0.3);
  std::mt19937_64 rng = MakeRng(4, 0, "square-distance");
  const double reach = 1.3;
  for (int n = 0; n < 2000; ++n) {
    const Vec2 p(UniformReal(rng, 0.0, 12.0), UniformReal(rng, 0.0, 10.0));
    if (grid.IsBlockedWorld(p)) continue;
    Vec2 g;
    const double d = SquareDistanceWithGradient(*map, p, reach, &g);
    const double exact = testing::BruteForceSquareDistance(grid, p, reach);
    ASSERT_NEAR(d, exact, 1e-12) << "p (" << p.transpose() << ")";
    if (d < reach) {
      EXPECT_NEAR(g.norm(), 1.0, 1e-12);
      // One step along the gradient increases the distance by that step (to first order).
      const double h = 1e-6;
      EXPECT_NEAR(testing::BruteForceSquareDistance(grid, p + h * g, reach + 1.0) - exact, h, 1e-8);
    } else {
      EXPECT_EQ(g.norm(), 0.0);
    }
  }
}

TEST(SmoothingTerms, SquareClearanceJacobian) {
  // One convex obstacle (a 2 x 2 block of 1 m cells): the distance to it is differentiable
  // outside it, and so is the residual.
  OccupancyGrid grid(12, 12, 1.0, Vec2::Zero(), Cell::kFree);
  for (int y = 5; y <= 6; ++y) {
    for (int x = 5; x <= 6; ++x) grid.set(x, y, Cell::kOccupied);
  }
  auto map = StaticMap::Build(grid, 0.3);
  std::mt19937_64 rng = MakeRng(3, 0, "square-clearance");
  int active = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vec2 centre(UniformReal(rng, 4.2, 7.8), UniformReal(rng, 4.2, 7.8));
    std::vector<Vec2> q;
    double u = 0.0;
    const Vec2 p = RandomWindowPoint(rng, centre, 0.05, &q, &u);
    const double d = testing::BruteForceSquareDistance(grid, p, 5.0);
    if (d < 0.01 || d > 0.75) continue;  // outside the block, within the active band
    ++active;
    SquareClearanceResidual residual(map.get(), u, 0.8, 3.0);
    ExpectJacobiansMatch(residual, q);
  }
  EXPECT_GT(active, 10);
}

TEST(SmoothingTerms, LimitJacobiansActiveAndInactive) {
  std::mt19937_64 rng = MakeRng(3, 0, "limits");
  for (int trial = 0; trial < 20; ++trial) {
    const double limit = trial % 2 == 0 ? 0.1 : 100.0;  // active, then inactive
    const auto v = MakeVelocityLimitResidual(0.3, limit, 1.5);
    const auto a = MakeAccelerationLimitResidual(0.3, limit, 1.5);
    std::vector<Vec2> q(3);
    for (Vec2& p : q) p = Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    ExpectJacobiansMatch(*v, {q[0], q[1]});
    ExpectJacobiansMatch(*a, q);
    double r = -1.0;
    const double* blocks[3] = {q[0].data(), q[1].data(), q[2].data()};
    a->Evaluate(blocks, &r, nullptr);
    const double norm = ((q[2] - 2 * q[1] + q[0]) / 0.09).norm();
    EXPECT_NEAR(r, std::sqrt(1.5) * std::max(0.0, norm - limit), 1e-12);
  }
}

}  // namespace
}  // namespace stwp
