// The Ceres block layouts (per term, per window, per group of control points) are one
// objective: same cost, same gradient, same Jacobian columns, and the refiner reaches the
// same result in each; the group cost function's derivatives pass ceres::GradientChecker.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "gradient_check.hpp"
#include "scenes.hpp"
#include "stwp/backend/ceres_cost_functions.hpp"
#include "stwp/backend/ceres_refiner.hpp"
#include "stwp/backend/refine_terms.hpp"

namespace stwp::backend {
namespace {

using testing::MakeRoom;

TEST(MakePointGroups, PartitionsFixedAndFreePoints) {
  for (int n : {4, 7, 8, 20, 35}) {
    const ControlLayout layout(n);
    for (int g = 1; g <= 8; ++g) {
      const std::vector<PointGroup> groups =
          MakePointGroups(n, layout.first_free, layout.last_free, g);
      int next = 0;
      for (const PointGroup& group : groups) {
        EXPECT_EQ(group.first, next) << "n " << n << " g " << g;
        ASSERT_GE(group.size, 1);
        next += group.size;
        // A group never mixes free and fixed points; free groups hold at most g points and
        // differ in size by at most one.
        const bool free = layout.IsFree(group.first);
        EXPECT_EQ(layout.IsFree(group.first + group.size - 1), free);
        if (free) {
          EXPECT_LE(group.size, g);
        }
      }
      EXPECT_EQ(next, n);
      int lo = n, hi = 0;
      for (const PointGroup& group : groups) {
        if (!layout.IsFree(group.first)) continue;
        lo = std::min(lo, group.size);
        hi = std::max(hi, group.size);
      }
      if (layout.num_free() > 0) {
        EXPECT_LE(hi - lo, 1);
      }
    }
  }
  EXPECT_THROW(MakePointGroups(10, 3, 6, 0), InputError);
}

// A scene where every kind of term is present and many are active.
struct Scene {
  RefineProblem problem;
  TermList terms;
  Eigen::Matrix2Xd q;
};

Scene MakeScene() {
  Scene s;
  auto map = MakeRoom(12.0, 8.0, {{Vec2(5.5, 3.0), Vec2(6.5, 5.0)}});
  s.problem = testing::LineProblem(map, Vec2(2, 4), Vec2(10, 4.3));
  s.problem.obstacles.push_back({-1, Vec2(6.0, 4.3), Vec2(0.05, 0.0), 0.3});
  s.problem.reference_points = {Vec2(4, 4.1), Vec2(8, 4.2)};
  s.problem.reference_times = {3.0, 9.0};
  RefineOptions options;
  ActiveConstraints active;
  const Eigen::Matrix2Xd q0 = s.problem.initial.control_points();
  for (int j = 3; j < q0.cols() - 3; j += 2) {
    active.pairs.push_back({j, Vec2(6.0, 5.0), Vec2(0.0, 1.0)});
  }
  AddDynamicLinks(s.problem, options, q0, 5.0, &active.dynamic);
  s.terms = BuildTermList(s.problem, options, options.weights, active, true);
  s.q = q0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.08);
  for (int j = 3; j < s.q.cols() - 3; ++j) s.q.col(j) += Vec2(noise(rng), noise(rng));
  return s;
}

struct Evaluation {
  double cost = 0.0;
  Eigen::Matrix2Xd gradient;  // per control point, zero on fixed points
  int residual_blocks = 0;
  int parameter_blocks = 0;
};

Evaluation EvaluateLayout(const Scene& scene, CeresBlockLayout layout, int group_points) {
  Eigen::Matrix2Xd q = scene.q;
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  const ControlLayout control(static_cast<int>(q.cols()));
  AddTermBlocks(scene.terms, control, layout, group_points, &q, &problem);
  Evaluation e;
  e.residual_blocks = problem.NumResidualBlocks();
  e.parameter_blocks = problem.NumParameterBlocks();
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  std::vector<double> gradient;
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  EXPECT_TRUE(problem.Evaluate(eo, &e.cost, nullptr, &gradient, nullptr));
  // Scatter the gradient (in the order of `blocks`) back to control points.
  e.gradient = Eigen::Matrix2Xd::Zero(2, q.cols());
  int k = 0;
  for (double* b : blocks) {
    const int size = problem.ParameterBlockSize(b);
    const int first = static_cast<int>((b - q.data()) / 2);
    for (int i = 0; i < size; ++i) e.gradient(i % 2, first + i / 2) = gradient[k + i];
    k += size;
  }
  return e;
}

TEST(CeresBlockLayout, EveryLayoutIsTheSameObjective) {
  const Scene scene = MakeScene();
  double reference = 0.0;
  Eigen::Matrix2Xd reference_gradient;
  ASSERT_TRUE(EvaluateObjective(scene.terms, scene.q, &reference, &reference_gradient));
  ASSERT_GT(reference, 0.0);
  const TermCosts costs = EvaluateTermCosts(scene.terms, scene.q);
  ASSERT_GT(costs.static_collision, 0.0);
  ASSERT_GT(costs.dynamic_clearance, 0.0);
  ASSERT_GT(costs.velocity + costs.acceleration, 0.0);
  const ControlLayout control(static_cast<int>(scene.q.cols()));
  struct Case {
    CeresBlockLayout layout;
    int group_points;
  };
  std::vector<Case> cases = {{CeresBlockLayout::kPerTerm, 1}, {CeresBlockLayout::kPerWindow, 1}};
  for (int g = 1; g <= 8; ++g) cases.push_back({CeresBlockLayout::kPerGroup, g});
  int per_term_blocks = 0;
  for (const Case& c : cases) {
    const Evaluation e = EvaluateLayout(scene, c.layout, c.group_points);
    const std::string name = std::string(ToString(c.layout)) + "/" + std::to_string(c.group_points);
    EXPECT_NEAR(e.cost, reference, 1e-12 * reference) << name;
    for (int j = control.first_free; j <= control.last_free; ++j) {
      for (int a = 0; a < 2; ++a) {
        EXPECT_NEAR(e.gradient(a, j), reference_gradient(a, j),
                    1e-10 * std::max(1.0, std::abs(reference_gradient(a, j))))
            << name << " point " << j << " axis " << a;
      }
    }
    if (c.layout == CeresBlockLayout::kPerTerm) per_term_blocks = e.residual_blocks;
    if (c.layout == CeresBlockLayout::kPerGroup && c.group_points == 3) {
      // The point of the layout: a handful of blocks instead of one per term.
      EXPECT_LT(4 * e.residual_blocks, per_term_blocks);
      EXPECT_LE(e.parameter_blocks, 2 + (control.num_free() + 2) / 3);
    }
  }
}

TEST(GroupCostFunction, PassesGradientChecker) {
  const Scene scene = MakeScene();
  const int n = static_cast<int>(scene.q.cols());
  const ControlLayout control(n);
  const std::vector<PointGroup> groups =
      MakePointGroups(n, control.first_free, control.last_free, 3);
  // A block over three consecutive free groups holding every term that starts in the first.
  ASSERT_GE(groups.size(), 5u);
  const std::vector<PointGroup> span(groups.begin() + 1, groups.begin() + 4);
  const int lo = span.front().first, hi = span.back().first + span.back().size;
  GroupCostFunction cost(span);
  int added = 0;
  scene.terms.ForEach([&](const auto& t, auto) {
    if (t.index.front() >= span.front().first &&
        t.index.front() < span.front().first + span.front().size && t.index.back() < hi) {
      cost.Add(t);
      ++added;
    }
  });
  ASSERT_GT(added, 4);
  std::vector<double> x(scene.q.data() + 2 * lo, scene.q.data() + 2 * hi);
  std::vector<const double*> params;
  int offset = 0;
  for (const PointGroup& g : span) {
    params.push_back(x.data() + offset);
    offset += 2 * g.size;
  }
  test::GradientCheckOptions check;
  check.ridders_initial = 1e-6;  // the checker uses Ridders; stay off kinks
  EXPECT_TRUE(test::JacobiansMatch(cost, params, check));
  // Some residual is active, so the check is not on zeros only.
  std::vector<double> r(cost.num_residuals());
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), nullptr));
  int active = 0;
  for (double ri : r) active += ri != 0.0 ? 1 : 0;
  EXPECT_GT(active, 4);
}

TEST(GroupCostFunction, RejectsPointsOutsideItsGroups) {
  GroupCostFunction cost({{3, 3}, {6, 3}});
  PlacedTerm<SmoothnessTerm> t;
  t.index = {7, 8, 9, 10};
  EXPECT_THROW(cost.Add(t), std::invalid_argument);
  EXPECT_THROW(GroupCostFunction({{3, 3}, {7, 3}}), std::invalid_argument);
}

TEST(CeresBlockLayout, RefinerReachesTheSameResultInEveryLayout) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const RefineProblem problem = testing::SeededScene(seed, 2);
    std::vector<RefineResult> results;
    for (CeresBlockLayout layout :
         {CeresBlockLayout::kPerTerm, CeresBlockLayout::kPerWindow, CeresBlockLayout::kPerGroup}) {
      CeresRefiner::Options o;
      o.block_layout = layout;
      CeresRefiner refiner(o);
      results.push_back(refiner.Refine(problem, Budget()));
      ASSERT_EQ(results.back().status, RefineStatus::kSuccess)
          << ToString(layout) << ": " << results.back().message;
    }
    for (size_t k = 1; k < results.size(); ++k) {
      EXPECT_NEAR(results[k].final_cost.total(), results[0].final_cost.total(),
                  1e-3 * results[0].final_cost.total())
          << "seed " << seed << " layout " << k;
    }
  }
}

}  // namespace
}  // namespace stwp::backend
