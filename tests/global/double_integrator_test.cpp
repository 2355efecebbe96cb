#include "stwp/global/double_integrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "stwp/core/random.hpp"
#include "stwp/global/polynomial_roots.hpp"

namespace stwp {
namespace {

// Real eigenvalues of the companion matrix of c[0] + ... + c[n] x^n (c[n] != 0).
std::vector<double> CompanionRoots(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size()) - 1;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) m(i, i - 1) = 1.0;
  for (int i = 0; i < n; ++i) m(i, n - 1) = -c[i] / c[n];
  Eigen::EigenSolver<Eigen::MatrixXd> solver(m);
  std::vector<double> roots;
  for (int i = 0; i < n; ++i) {
    const std::complex<double> z = solver.eigenvalues()(i);
    if (std::abs(z.imag()) < 1e-7 * std::max(1.0, std::abs(z))) roots.push_back(z.real());
  }
  std::sort(roots.begin(), roots.end());
  return roots;
}

std::vector<double> FromRoots(const std::vector<double>& roots, double scale) {
  std::vector<double> c = {scale};
  for (double r : roots) {
    std::vector<double> next(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      next[i + 1] += c[i];
      next[i] -= r * c[i];
    }
    c = next;
  }
  return c;
}

TEST(PolynomialRoots, LowDegreeCases) {
  EXPECT_TRUE(RealPolynomialRoots({}).empty());
  EXPECT_TRUE(RealPolynomialRoots({3.0}).empty());
  EXPECT_TRUE(RealPolynomialRoots({0.0, 0.0, 0.0}).empty());
  ASSERT_EQ(RealPolynomialRoots({-2.0, 4.0}).size(), 1u);
  EXPECT_DOUBLE_EQ(RealPolynomialRoots({-2.0, 4.0})[0], 0.5);
  EXPECT_TRUE(RealPolynomialRoots({1.0, 0.0, 1.0}).empty());            // x^2 + 1
  const std::vector<double> r = RealPolynomialRoots({-6.0, 1.0, 1.0});  // (x+3)(x-2)
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0], -3.0, 1e-12);
  EXPECT_NEAR(r[1], 2.0, 1e-12);
  // Leading zeros are dropped: 0 x^4 + 0 x^3 + x^2 - 1.
  EXPECT_EQ(RealPolynomialRoots({-1.0, 0.0, 1.0, 0.0, 0.0}).size(), 2u);
  // Non-finite coefficients are refused.
  const double bad[3] = {1.0, std::nan(""), 1.0};
  double out[2];
  EXPECT_EQ(RealPolynomialRoots(bad, 2, out), -1);
}

TEST(PolynomialRoots, KnownRootsIncludingMultipleOnes) {
  std::mt19937_64 rng = MakeRng(1, 0, "roots");
  for (int trial = 0; trial < 500; ++trial) {
    const int degree = 1 + static_cast<int>(UniformIndex(rng, 4));
    std::vector<double> roots;
    for (int i = 0; i < degree; ++i) {
      // Distinct roots at least 0.05 apart, or an exact repeat now and then.
      if (i > 0 && UniformIndex(rng, 5) == 0) {
        roots.push_back(roots.back());
        continue;
      }
      double r = 0.0;
      bool ok = false;
      while (!ok) {
        r = UniformReal(rng, -10.0, 10.0);
        ok = std::all_of(roots.begin(), roots.end(),
                         [&](double q) { return std::abs(q - r) > 0.05; });
      }
      roots.push_back(r);
    }
    const std::vector<double> c = FromRoots(roots, UniformReal(rng, 0.5, 20.0));
    std::vector<double> expected = roots;
    std::sort(expected.begin(), expected.end());
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
    const std::vector<double> found = RealPolynomialRoots(c);
    ASSERT_EQ(found.size(), expected.size())
        << "trial " << trial << " " << ::testing::PrintToString(found) << " vs "
        << ::testing::PrintToString(expected) << " c " << ::testing::PrintToString(c);
    for (std::size_t i = 0; i < found.size(); ++i) {
      // A double root is only determined to about sqrt(machine epsilon).
      EXPECT_NEAR(found[i], expected[i], 1e-5 * std::max(1.0, std::abs(expected[i])))
          << "trial " << trial;
    }
  }
}

TEST(PolynomialRoots, MatchesCompanionMatrixOnRandomQuartics) {
  std::mt19937_64 rng = MakeRng(2, 0, "quartics");
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> c(5);
    for (double& x : c) x = UniformReal(rng, -50.0, 50.0);
    const std::vector<double> expected = CompanionRoots(c);
    const std::vector<double> found = RealPolynomialRoots(c);
    // Nearly-double roots can be split or merged by either method; compare when both agree
    // on the count, and always check that what we return are roots.
    for (double x : found) {
      double value = 0.0, scale = 0.0;
      for (int i = 4; i >= 0; --i) {
        value = value * x + c[i];
        scale = scale * std::abs(x) + std::abs(c[i]);
      }
      EXPECT_LE(std::abs(value), 1e-9 * scale) << "trial " << trial << " x " << x;
    }
    if (found.size() == expected.size()) {
      for (std::size_t i = 0; i < found.size(); ++i) {
        EXPECT_NEAR(found[i], expected[i], 1e-6 * std::max(1.0, std::abs(expected[i])));
      }
    } else {
      // Only allowed for a near-multiple root pair.
      std::vector<double> all = found;
      all.insert(all.end(), expected.begin(), expected.end());
      std::sort(all.begin(), all.end());
      double closest = 1e300;
      for (std::size_t i = 1; i < all.size(); ++i) closest = std::min(closest, all[i] - all[i - 1]);
      EXPECT_LT(closest, 1e-3) << "trial " << trial;
    }
  }
}

// The heuristic equals a brute-force minimum of c(T) over a fine T grid.
TEST(BoundaryValueCost, EqualsBruteForceMinimum) {
  std::mt19937_64 rng = MakeRng(3, 0, "bvp");
  const double rho = 10.0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec2 dp(UniformReal(rng, -10, 10), UniformReal(rng, -10, 10));
    const Vec2 v0(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    const Vec2 v1 =
        trial % 2 == 0 ? Vec2::Zero() : Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    const double t_min = trial % 3 == 0 ? 0.0 : dp.lpNorm<Eigen::Infinity>() / 0.5;
    auto c = [&](double T) {
      return 12.0 * dp.squaredNorm() / (T * T * T) - 12.0 * (v0 + v1).dot(dp) / (T * T) +
             4.0 * (v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm()) / T + rho * T;
    };
    double brute = 1e300;
    for (double T = std::max(t_min, 1e-3); T < 100.0; T *= 1.0001) brute = std::min(brute, c(T));
    if (t_min > 0.0) brute = std::min(brute, c(t_min));
    const BoundaryValueCost h = MinimumBoundaryValueCost(dp, v0, v1, rho, t_min);
    EXPECT_NEAR(h.cost, brute, 1e-6 * std::max(1.0, brute)) << "trial " << trial;
    EXPECT_GE(h.duration, t_min);
    EXPECT_NEAR(c(h.duration), h.cost, 1e-9 * std::max(1.0, h.cost));
  }
  // Coinciding states cost nothing.
  EXPECT_EQ(MinimumBoundaryValueCost(Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), rho, 0.0).cost, 0.0);
}

// The cubic meets its boundary conditions and its effort integral is c(T) - rho T.
TEST(BoundaryValueCubic, BoundaryConditionsAndEffort) {
  std::mt19937_64 rng = MakeRng(4, 0, "cubic");
  for (int trial = 0; trial < 100; ++trial) {
    const Vec2 p0(UniformReal(rng, -5, 5), UniformReal(rng, -5, 5));
    const Vec2 p1(UniformReal(rng, -5, 5), UniformReal(rng, -5, 5));
    const Vec2 v0(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    const Vec2 v1(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1));
    const double T = UniformReal(rng, 0.5, 8.0);
    const TrajectorySegment s = BoundaryValueCubic(p0, v0, p1, v1, T);
    EXPECT_LT((s.Position(0.0) - p0).norm(), 1e-12);
    EXPECT_LT((s.Velocity(0.0) - v0).norm(), 1e-12);
    EXPECT_LT((s.Position(T) - p1).norm(), 1e-9);
    EXPECT_LT((s.Velocity(T) - v1).norm(), 1e-9);
    double effort = 0.0;
    const int n = 2000;
    for (int k = 0; k < n; ++k) effort += s.Acceleration((k + 0.5) * T / n).squaredNorm() * T / n;
    const Vec2 dp = p1 - p0;
    const double expected = 12.0 * dp.squaredNorm() / (T * T * T) -
                            12.0 * (v0 + v1).dot(dp) / (T * T) +
                            4.0 * (v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm()) / T;
    EXPECT_NEAR(effort, expected, 1e-5 * std::max(1.0, expected));
  }
}

TEST(PolynomialTrajectory, ContinuousPiecesAndDerivatives) {
  PolynomialTrajectory traj;
  traj.Append(TrajectorySegment::ConstantInput(Vec2(0, 0), Vec2(0, 0), Vec2(1, 0), 1.0));
  const TrajectorySegment& first = traj.segments().back();
  traj.Append(TrajectorySegment::ConstantInput(first.Position(1.0), first.Velocity(1.0),
                                               Vec2(0, 0.5), 2.0));
  EXPECT_DOUBLE_EQ(traj.duration(), 3.0);
  // Position continuous at the seam; velocity = finite difference of position.
  EXPECT_LT((traj.Position(1.0 - 1e-9) - traj.Position(1.0 + 1e-9)).norm(), 1e-8);
  for (double t : {0.3, 1.7, 2.9}) {
    const double h = 1e-6;
    const Vec2 fd = (traj.Position(t + h) - traj.Position(t - h)) / (2 * h);
    EXPECT_LT((fd - traj.Velocity(t)).norm(), 1e-6);
    const Vec2 fa = (traj.Velocity(t + h) - traj.Velocity(t - h)) / (2 * h);
    EXPECT_LT((fa - traj.Acceleration(t)).norm(), 1e-6);
  }
  // Clamped outside [0, duration].
  EXPECT_EQ(traj.Position(-1.0), traj.Position(0.0));
  EXPECT_EQ(traj.Position(10.0), traj.Position(3.0));
  const std::vector<Vec2> samples = traj.Sample(0.7);
  EXPECT_EQ(samples.back(), traj.Position(3.0));
  EXPECT_NEAR(traj.Length(1e-4), 0.5 + std::hypot(2.0, 1.0), 0.2);  // loose: curved second piece
}

}  // namespace
}  // namespace stwp
