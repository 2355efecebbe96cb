// Derivatives of every cost term (ceres::GradientChecker on the Ceres cost functions and
// finite differences on the assembled objective), and the penalty's continuity.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <string>

#include "gradient_check.hpp"
#include "scenes.hpp"
#include "stwp/backend/ceres_cost_functions.hpp"
#include "stwp/core/bspline_terms.hpp"
#include "stwp/backend/refine_terms.hpp"

namespace stwp::backend {
namespace {

using testing::Box;
using testing::MakeRoom;

TEST(ClearancePenalty, IsC2AtBothJoins) {
  const double s = 0.5;
  for (double c0 : {0.0, s}) {
    const Scalar3 lo = ClearancePenalty(c0 - 1e-9, s), hi = ClearancePenalty(c0 + 1e-9, s);
    EXPECT_NEAR(lo.f, hi.f, 1e-8);
    EXPECT_NEAR(lo.df, hi.df, 1e-7);
    EXPECT_NEAR(lo.d2f, hi.d2f, 1e-6) << "at c = " << c0;
  }
  // Derivatives match finite differences inside both pieces.
  for (double c : {0.1, 0.3, 0.7, 1.5}) {
    const double h = 1e-6;
    const Scalar3 p = ClearancePenalty(c, s);
    EXPECT_NEAR(p.df, (ClearancePenalty(c + h, s).f - ClearancePenalty(c - h, s).f) / (2 * h),
                1e-6);
    EXPECT_NEAR(p.d2f, (ClearancePenalty(c + h, s).df - ClearancePenalty(c - h, s).df) / (2 * h),
                1e-5);
  }
  EXPECT_EQ(ClearancePenalty(-0.2, s).f, 0.0);
}

TEST(ClearancePenaltyResidual, SquaresToTheWeightedPenalty) {
  for (double c : {-0.1, 0.05, 0.4, 0.9}) {
    double dr = 0.0;
    const double r = ClearancePenaltyResidual(c, 0.5, 1.7, &dr);
    EXPECT_NEAR(0.5 * r * r, 1.7 * ClearancePenalty(c, 0.5).f, 1e-12);
    if (c > 0) {
      double dr2 = 0.0;
      const double h = 1e-7;
      EXPECT_NEAR(
          dr,
          (ClearancePenaltyResidual(c + h, 0.5, 1.7, &dr2) -
           ClearancePenaltyResidual(c - h, 0.5, 1.7, &dr2)) /
              (2 * h),
          1e-5);
    }
  }
}

// Probes a term at random control points around `center` with the Ceres gradient checker.
template <class Term>
void CheckTerm(const Term& term, const Vec2& center, double spread, std::uint64_t seed,
               int probes = 25) {
  TermCostFunction<Term> cost(term);
  test::GradientCheckOptions check;
  check.ridders_initial = 1e-6;  // the checker uses Ridders; stay off kinks
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-spread, spread);
  int active = 0;
  for (int probe = 0; probe < probes; ++probe) {
    std::vector<std::array<double, 2>> pts(Term::kNumPoints);
    std::vector<const double*> params;
    for (int k = 0; k < Term::kNumPoints; ++k) {
      pts[k] = {center.x() + 0.3 * k + u(rng), center.y() + 0.1 * k + u(rng)};
    }
    for (auto& p : pts) params.push_back(p.data());
    // The square-root residuals grow like c^1.5 from the penalty's join at c = 0, where
    // their curvature is unbounded: probes right at the join are left out.
    std::vector<double> r(Term::kNumResiduals);
    term.Evaluate(params.data(), r.data(), nullptr);
    double sq = 0.0;
    for (double ri : r) sq += ri * ri;
    if (sq > 0.0 && sq < 1e-8) continue;
    EXPECT_TRUE(test::JacobiansMatch(cost, params, check))
        << Term::kName << " probe " << probe;
    if (sq > 0.0) ++active;
  }
  EXPECT_GT(active, 0) << Term::kName << ": every probe was inactive, nothing was checked";
}

TEST(TermGradients, SmoothnessAndFitness) {
  SmoothnessTerm s;
  s.weight = 1.3;
  CheckTerm(s, Vec2(1.0, 2.0), 0.5, 1);
  FitnessTerm f;
  f.weight = 0.7;
  f.basis = CubicBasis(0.37);
  f.target = Vec2(1.2, 2.4);
  CheckTerm(f, Vec2(1.0, 2.0), 0.5, 2);
}

TEST(TermGradients, VelocityAndAcceleration) {
  VelocityTerm v;
  v.weight = 2.0;
  v.limit_distance = 0.2;
  CheckTerm(v, Vec2(0.0, 0.0), 0.4, 3);
  AccelerationTerm a;
  a.weight = 2.0;
  a.limit_distance = 0.1;
  CheckTerm(a, Vec2(0.0, 0.0), 0.4, 4);
}

TEST(TermGradients, StaticCollisionPairBothPenaltyPieces) {
  StaticCollisionTerm t;
  t.weight = 1.5;
  t.clearance = 0.5;
  t.pair = {3, Vec2(1.0, 1.0), Vec2(0.6, 0.8)};
  // Around p: gaps from about -1 to 1 cover the cubic and the quadratic piece.
  CheckTerm(t, Vec2(1.0, 1.0), 1.0, 5, 40);
}

TEST(TermGradients, DynamicClearance) {
  DynamicClearanceTerm t;
  t.weight = 1.0;
  t.safe_distance = 0.8;
  t.penalty_scale = 0.5;
  t.basis = CubicBasis(0.3);
  // CheckTerm spreads the four points around (2, 2) + (0.3 k, 0.1 k): the curve point
  // lies near (2.4, 2.1).
  t.obstacle = Vec2(2.4, 2.1);
  CheckTerm(t, Vec2(2.0, 2.0), 0.7, 6, 40);
}

TEST(TermGradients, EsdfClearanceAwayFromCellSeams) {
  auto map = MakeRoom(6.0, 6.0, {{Vec2(2.5, 2.5), Vec2(3.5, 3.5)}});
  EsdfClearanceTerm t;
  t.weight = 1.0;
  t.clearance = 0.5;
  t.robot_radius = map->robot_radius;
  t.esdf = &map->esdf;
  TermCostFunction<EsdfClearanceTerm> cost(t);
  test::GradientCheckOptions check;
  check.relative_step = 1e-8;
  check.tolerance = 1e-4;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> cell(0, 40);
  std::uniform_real_distribution<double> frac(0.2, 0.8);
  int active = 0;
  for (int probe = 0; probe < 40; ++probe) {
    // Strictly between two cell centres (the bilinear seams), near the box.
    const double res = map->esdf.resolution();
    const double x = 1.9 + res * (std::floor(cell(rng)) + 0.5) + res * frac(rng);
    const double y = 1.9 + res * (std::floor(cell(rng)) + 0.5) + res * frac(rng);
    double p[2] = {x, y};
    const double* params[1] = {p};
    EXPECT_TRUE(test::JacobiansMatch(cost, {p}, check));
    double r = 0.0;
    t.Evaluate(params, &r, nullptr);
    if (r > 0) ++active;
  }
  EXPECT_GT(active, 0);
}

TEST(Objective, GradientMatchesFiniteDifferences) {
  auto map = MakeRoom(12.0, 8.0, {{Vec2(5.5, 3.0), Vec2(6.5, 5.0)}});
  RefineProblem problem = testing::LineProblem(map, Vec2(2, 4), Vec2(10, 4.3));
  problem.obstacles.push_back({-1, Vec2(6.0, 4.3), Vec2(0.05, 0.0), 0.3});
  problem.reference_points = {Vec2(4, 4.1), Vec2(8, 4.2)};
  problem.reference_times = {3.0, 9.0};
  RefineOptions options;
  ActiveConstraints active;
  const Eigen::Matrix2Xd q0 = problem.initial.control_points();
  for (int j = 3; j < q0.cols() - 3; ++j) {
    active.pairs.push_back({j, Vec2(6.0, 5.0), Vec2(0.0, 1.0)});
  }
  AddDynamicLinks(problem, options, q0, 5.0, &active.dynamic);
  ASSERT_FALSE(active.dynamic.empty());
  for (auto model : {StaticCollisionModel::kPairs, StaticCollisionModel::kEsdf}) {
    options.static_model = model;
    const TermList terms = BuildTermList(problem, options, options.weights, active, true);
    // Perturb so that the velocity/acceleration limits are active somewhere.
    Eigen::Matrix2Xd q = q0;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.08);
    for (int j = 3; j < q.cols() - 3; ++j) q.col(j) += Vec2(noise(rng), noise(rng));
    double f = 0.0;
    Eigen::Matrix2Xd g;
    ASSERT_TRUE(EvaluateObjective(terms, q, &f, &g));
    const TermCosts costs = EvaluateTermCosts(terms, q);
    EXPECT_NEAR(costs.total(), f, 1e-9 * std::max(1.0, f));
    EXPECT_GT(costs.velocity + costs.acceleration, 0.0);
    EXPECT_GT(costs.dynamic_clearance, 0.0);
    const double h = 1e-7;
    for (int j = 3; j < q.cols() - 3; ++j) {
      for (int a = 0; a < 2; ++a) {
        Eigen::Matrix2Xd qp = q, qm = q;
        qp(a, j) += h;
        qm(a, j) -= h;
        double fp = 0.0, fm = 0.0;
        ASSERT_TRUE(EvaluateObjective(terms, qp, &fp, nullptr));
        ASSERT_TRUE(EvaluateObjective(terms, qm, &fm, nullptr));
        EXPECT_NEAR(g(a, j), (fp - fm) / (2 * h), 2e-4 * std::max(1.0, std::abs(g(a, j))))
            << ToString(model) << " point " << j << " axis " << a;
      }
    }
  }
}

TEST(BuildTermList, LeavesOutWindowsOfFixedPointsOnly) {
  auto map = MakeRoom(12.0, 8.0, {});
  RefineProblem problem = testing::LineProblem(map, Vec2(2, 4), Vec2(10, 4));
  const int n = problem.initial.num_control_points();
  RefineOptions options;
  const TermList all = BuildTermList(problem, options, options.weights, {}, false);
  const TermList free = BuildTermList(problem, options, options.weights, {}, true);
  EXPECT_EQ(static_cast<int>(all.smoothness.size()), n - 3);
  EXPECT_EQ(static_cast<int>(all.velocity.size()), n - 1);
  // Jerk windows 0..n-4; the first (Q0..Q3) and the last touch a free point (Q3, Q_{n-4}).
  EXPECT_EQ(free.smoothness.size(), all.smoothness.size());
  // Velocity windows (Q0,Q1), (Q1,Q2) and (Q_{n-3},Q_{n-2}), (Q_{n-2},Q_{n-1}) are fixed.
  EXPECT_EQ(static_cast<int>(free.velocity.size()), n - 1 - 4);
  EXPECT_EQ(static_cast<int>(free.acceleration.size()), n - 2 - 2);
}

}  // namespace
}  // namespace stwp::backend
