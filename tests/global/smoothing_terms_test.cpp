#include "stwp/global/smoothing_terms.hpp"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp {
namespace {

// Analytic vs central-difference Jacobians, as a table for failure messages.
std::string JacobianTable(const ceres::CostFunction& f, std::vector<Vec2> points) {
  const int m = f.num_residuals();
  std::vector<double*> blocks;
  for (Vec2& p : points) blocks.push_back(p.data());
  std::vector<std::vector<double>> jac(points.size(), std::vector<double>(2 * m));
  std::vector<double*> jac_ptr;
  for (auto& j : jac) jac_ptr.push_back(j.data());
  std::vector<double> r(m), rp(m), rm(m);
  f.Evaluate(blocks.data(), r.data(), jac_ptr.data());
  std::string out;
  for (std::size_t b = 0; b < points.size(); ++b) {
    for (int d = 0; d < 2; ++d) {
      const double h = 1e-7;
      points[b][d] += h;
      f.Evaluate(blocks.data(), rp.data(), nullptr);
      points[b][d] -= 2 * h;
      f.Evaluate(blocks.data(), rm.data(), nullptr);
      points[b][d] += h;
      for (int i = 0; i < m; ++i) {
        out += "block " + std::to_string(b) + " dim " + std::to_string(d) + " residual " +
               std::to_string(i) + ": analytic " + std::to_string(jac[b][i * 2 + d]) + " numeric " +
               std::to_string((rp[i] - rm[i]) / (2 * h)) + "\n";
      }
    }
  }
  return out;
}

// Checks a cost function's Jacobians with ceres::GradientChecker at `points` (one 2-vector
// per block). No ProbeResults is passed back: its Eigen members are allocated inside the Ceres
// library and freeing them here is an allocator mismatch under the sanitizers.
void ExpectJacobiansMatch(const ceres::CostFunction& f, std::vector<Vec2> points) {
  ceres::NumericDiffOptions numeric;
  // GradientChecker differentiates with Ridders' method; its default initial step (1e-2
  // relative) would straddle many ESDF cells, whose bilinear pieces meet with kinks.
  numeric.relative_step_size = 1e-7;
  numeric.ridders_relative_initial_step_size = 1e-5;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&f, no_manifolds, numeric);
  std::vector<double*> blocks;
  for (Vec2& p : points) blocks.push_back(p.data());
  EXPECT_TRUE(checker.Probe(blocks.data(), 1e-5, nullptr)) << JacobianTable(f, points);
}

TEST(SmoothingTerms, CubicBasisIsAPartitionOfUnityWithKnotValues) {
  double b[4];
  for (double u : {0.0, 0.25, 0.5, 1.0}) {
    CubicBasis(u, b);
    EXPECT_NEAR(b[0] + b[1] + b[2] + b[3], 1.0, 1e-15);
  }
  CubicBasis(0.0, b);
  EXPECT_NEAR(b[0], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(b[1], 4.0 / 6.0, 1e-15);
  EXPECT_NEAR(b[2], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(b[3], 0.0, 1e-15);
}

TEST(SmoothingTerms, JerkJacobian) {
  std::mt19937_64 rng = MakeRng(1, 0, "jerk");
  JerkResidual f(2.0);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Vec2> q(4);
    for (Vec2& p : q) p = Vec2(UniformReal(rng, -2, 2), UniformReal(rng, -2, 2));
    ExpectJacobiansMatch(f, q);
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
    std::vector<Vec2> q(4);
    for (Vec2& p : q) p = centre + Vec2(UniformReal(rng, -0.1, 0.1), UniformReal(rng, -0.1, 0.1));
    const double u = UniformReal(rng, 0.1, 0.9);
    double b[4];
    CubicBasis(u, b);
    Vec2 p = Vec2::Zero();
    for (int k = 0; k < 4; ++k) p += b[k] * q[k];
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

TEST(SmoothingTerms, LimitJacobiansActiveAndInactive) {
  std::mt19937_64 rng = MakeRng(3, 0, "limits");
  for (int trial = 0; trial < 20; ++trial) {
    const double limit = trial % 2 == 0 ? 0.1 : 100.0;  // active, then inactive
    VelocityLimitResidual v(0.3, limit, 1.5);
    AccelerationLimitResidual a(0.3, limit, 1.5);
    std::vector<Vec2> q(3);
    for (Vec2& p : q) p = Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    ExpectJacobiansMatch(v, {q[0], q[1]});
    ExpectJacobiansMatch(a, q);
    double r = -1.0;
    const double* blocks[3] = {q[0].data(), q[1].data(), q[2].data()};
    a.Evaluate(blocks, &r, nullptr);
    const double norm = ((q[2] - 2 * q[1] + q[0]) / 0.09).norm();
    EXPECT_NEAR(r, std::sqrt(1.5) * std::max(0.0, norm - limit), 1e-12);
  }
}

}  // namespace
}  // namespace stwp
