// The Ipopt formulation's derivatives against finite differences: objective gradient,
// constraint Jacobian and the exact Hessian of the Lagrangian.
#include "stwp/backend/refine_nlp.hpp"

#include <gtest/gtest.h>

#include <random>

#include "scenes.hpp"

namespace stwp::backend {
namespace {

struct NlpFixture {
  RefineProblem problem;
  RefineOptions options;
  ActiveConstraints active;
  TermList terms;
  Eigen::Matrix2Xd q;
};

NlpFixture MakeFixture(StaticCollisionModel model) {
  NlpFixture fx;
  auto map = testing::MakeRoom(12.0, 8.0, {{Vec2(5.5, 3.0), Vec2(6.5, 5.0)}});
  fx.problem = testing::LineProblem(map, Vec2(2, 4), Vec2(10, 4.3));
  fx.problem.obstacles.push_back({-1, Vec2(6, 1), Vec2(0, 0.5), 0.3});
  fx.problem.reference_points = {Vec2(4, 4.1), Vec2(8, 4.2)};
  fx.problem.reference_times = {3.0, 9.0};
  fx.options.static_model = model;
  fx.q = fx.problem.initial.control_points();
  for (int j = 3; j < fx.q.cols() - 3; j += 2) {
    fx.active.pairs.push_back({j, Vec2(6.0, 5.0), Vec2(0.6, 0.8)});
  }
  AddDynamicLinks(fx.problem, fx.options, fx.q, 5.0, &fx.active.dynamic);
  fx.terms = BuildTermList(fx.problem, fx.options, fx.options.weights, fx.active, true);
  return fx;
}

std::vector<double> PerturbedStart(const RefineNlp& nlp, std::uint64_t seed) {
  std::vector<double> x(nlp.num_variables());
  nlp.StartingPoint(x.data());
  std::mt19937_64 rng(seed);
  // Stay inside a bilinear cell: ESDF gradients jump on cell seams.
  std::normal_distribution<double> noise(0.0, 0.05);
  for (double& v : x) v += noise(rng);
  return x;
}

TEST(RefineNlp, SizesAndStructure) {
  NlpFixture fx = MakeFixture(StaticCollisionModel::kPairs);
  const ControlLayout layout(static_cast<int>(fx.q.cols()));
  RefineNlp nlp(fx.terms, fx.problem.map.get(), fx.q, layout);
  EXPECT_EQ(nlp.num_variables(), 2 * layout.num_free());
  EXPECT_EQ(nlp.num_constraints(),
            static_cast<int>(fx.terms.static_collision.size() + fx.terms.dynamic_clearance.size() +
                             fx.terms.velocity.size() + fx.terms.acceleration.size()));
  std::vector<int> rows(nlp.hessian_nonzeros()), cols(nlp.hessian_nonzeros());
  nlp.HessianStructure(rows.data(), cols.data());
  for (int e = 0; e < nlp.hessian_nonzeros(); ++e) {
    EXPECT_GE(rows[e], cols[e]) << "Hessian entries must be in the lower triangle";
    EXPECT_LT(rows[e], nlp.num_variables());
  }
  // Starting point reproduces the free control points.
  std::vector<double> x(nlp.num_variables());
  nlp.StartingPoint(x.data());
  EXPECT_TRUE(nlp.ControlPoints(x.data()).isApprox(fx.q));
}

TEST(RefineNlp, GradientAndJacobianMatchFiniteDifferences) {
  for (auto model : {StaticCollisionModel::kPairs, StaticCollisionModel::kEsdf}) {
    NlpFixture fx = MakeFixture(model);
    const ControlLayout layout(static_cast<int>(fx.q.cols()));
    RefineNlp nlp(fx.terms, fx.problem.map.get(), fx.q, layout);
    const int n = nlp.num_variables(), m = nlp.num_constraints();
    std::vector<double> x = PerturbedStart(nlp, 3);
    std::vector<double> grad(n), jac(nlp.jacobian_nonzeros());
    std::vector<int> jr(nlp.jacobian_nonzeros()), jc(nlp.jacobian_nonzeros());
    ASSERT_TRUE(nlp.Gradient(x.data(), grad.data()));
    ASSERT_TRUE(nlp.JacobianValues(x.data(), jac.data()));
    nlp.JacobianStructure(jr.data(), jc.data());
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(m, n);
    for (int e = 0; e < nlp.jacobian_nonzeros(); ++e) dense(jr[e], jc[e]) += jac[e];
    const double h = model == StaticCollisionModel::kEsdf ? 1e-8 : 1e-6;
    for (int i = 0; i < n; ++i) {
      std::vector<double> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      double fp = 0, fm = 0;
      ASSERT_TRUE(nlp.Objective(xp.data(), &fp));
      ASSERT_TRUE(nlp.Objective(xm.data(), &fm));
      EXPECT_NEAR(grad[i], (fp - fm) / (2 * h), 1e-5 * std::max(1.0, std::abs(grad[i])));
      std::vector<double> gp(m), gm(m);
      ASSERT_TRUE(nlp.Constraints(xp.data(), gp.data()));
      ASSERT_TRUE(nlp.Constraints(xm.data(), gm.data()));
      for (int r = 0; r < m; ++r) {
        EXPECT_NEAR(dense(r, i), (gp[r] - gm[r]) / (2 * h),
                    1e-4 * std::max(1.0, std::abs(dense(r, i))))
            << ToString(model) << " constraint " << r << " variable " << i;
      }
    }
  }
}

TEST(RefineNlp, ExactHessianMatchesFiniteDifferencesOfTheLagrangianGradient) {
  NlpFixture fx = MakeFixture(StaticCollisionModel::kPairs);
  const ControlLayout layout(static_cast<int>(fx.q.cols()));
  RefineNlp nlp(fx.terms, fx.problem.map.get(), fx.q, layout);
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> x = PerturbedStart(nlp, 5);
  std::vector<double> lambda(m);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (double& l : lambda) l = u(rng);
  const double obj_factor = 0.7;
  std::vector<int> jr(nlp.jacobian_nonzeros()), jc(nlp.jacobian_nonzeros());
  nlp.JacobianStructure(jr.data(), jc.data());
  auto lagrangian_gradient = [&](const std::vector<double>& xv) {
    std::vector<double> g(n), jac(nlp.jacobian_nonzeros());
    EXPECT_TRUE(nlp.Gradient(xv.data(), g.data()));
    EXPECT_TRUE(nlp.JacobianValues(xv.data(), jac.data()));
    Eigen::VectorXd out = obj_factor * Eigen::Map<Eigen::VectorXd>(g.data(), n);
    for (int e = 0; e < nlp.jacobian_nonzeros(); ++e) out(jc[e]) += lambda[jr[e]] * jac[e];
    return out;
  };
  std::vector<double> hv(nlp.hessian_nonzeros());
  std::vector<int> hr(nlp.hessian_nonzeros()), hc(nlp.hessian_nonzeros());
  nlp.HessianStructure(hr.data(), hc.data());
  ASSERT_TRUE(nlp.HessianValues(x.data(), obj_factor, lambda.data(), hv.data()));
  Eigen::MatrixXd h_exact = Eigen::MatrixXd::Zero(n, n);
  for (int e = 0; e < nlp.hessian_nonzeros(); ++e) {
    h_exact(hr[e], hc[e]) += hv[e];
    if (hr[e] != hc[e]) h_exact(hc[e], hr[e]) += hv[e];
  }
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const Eigen::VectorXd col = (lagrangian_gradient(xp) - lagrangian_gradient(xm)) / (2 * h);
    for (int r = 0; r < n; ++r) {
      EXPECT_NEAR(h_exact(r, i), col(r), 1e-4 * std::max(1.0, std::abs(col(r))))
          << "row " << r << " column " << i;
    }
  }
}

}  // namespace
}  // namespace stwp::backend
