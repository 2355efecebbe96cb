#include "stwp/backend/refine_terms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace stwp::backend {

CostWeights EffectiveWeights(const CostWeights& weights, const RefineOptions& options, double ts) {
  if (!options.scale_weights_with_ts) return weights;
  const double r = options.reference_ts / ts;  // > 1 for a finer span
  CostWeights w = weights;
  w.smoothness *= r * r * r * r * r;
  w.velocity *= r;
  w.acceleration *= r * r * r;
  w.static_collision /= r;
  w.esdf_clearance /= r;
  w.dynamic_clearance /= r;
  return w;
}

TermList BuildTermList(const RefineProblem& problem, const RefineOptions& options,
                       const CostWeights& base_weights, const ActiveConstraints& active,
                       bool only_free_windows) {
  TermList terms;
  const int n = problem.initial.num_control_points();
  const double ts = problem.initial.ts();
  const CostWeights weights = EffectiveWeights(base_weights, options, ts);
  const ControlLayout layout(n);
  auto any_free = [&](int first, int count) {
    if (!only_free_windows) return true;
    for (int k = first; k < first + count; ++k) {
      if (layout.IsFree(k)) return true;
    }
    return false;
  };

  for (int i = 0; i + 3 < n; ++i) {
    if (!any_free(i, 4)) continue;
    PlacedTerm<SmoothnessTerm> t;
    t.term.weight = weights.smoothness;
    t.index = {i, i + 1, i + 2, i + 3};
    terms.smoothness.push_back(t);
  }
  for (int i = 0; i + 1 < n; ++i) {
    if (!any_free(i, 2)) continue;
    PlacedTerm<VelocityTerm> t;
    t.term.weight = weights.velocity;
    t.term.limit_distance = problem.limits.v_max * ts;
    t.index = {i, i + 1};
    terms.velocity.push_back(t);
  }
  for (int i = 0; i + 2 < n; ++i) {
    if (!any_free(i, 3)) continue;
    PlacedTerm<AccelerationTerm> t;
    t.term.weight = weights.acceleration;
    t.term.limit_distance = problem.limits.a_max * ts * ts;
    t.index = {i, i + 1, i + 2};
    terms.acceleration.push_back(t);
  }
  if (options.static_model == StaticCollisionModel::kPairs) {
    for (const CollisionPair& pair : active.pairs) {
      if (!any_free(pair.control_index, 1)) continue;
      PlacedTerm<StaticCollisionTerm> t;
      t.term.weight = weights.static_collision;
      t.term.clearance = problem.clearance;
      t.term.pair = pair;
      t.index = {pair.control_index};
      terms.static_collision.push_back(t);
    }
  } else {
    for (int j = 0; j < n; ++j) {
      if (!any_free(j, 1)) continue;
      PlacedTerm<EsdfClearanceTerm> t;
      t.term.weight = weights.esdf_clearance;
      t.term.clearance = problem.clearance;
      t.term.robot_radius = problem.map->robot_radius;
      t.term.esdf = &problem.map->esdf;
      t.index = {j};
      terms.esdf_clearance.push_back(t);
    }
  }
  for (const DynamicLink& link : active.dynamic) {
    const SplineSample sample = SampleAt(link.sample, n, ts, options.DynamicSamplesPerSpan(ts));
    if (!any_free(sample.segment, 4)) continue;
    const Obstacle& obs = problem.obstacles[link.obstacle_index];
    PlacedTerm<DynamicClearanceTerm> t;
    t.term.weight = weights.dynamic_clearance;
    t.term.safe_distance = SafeDistance(problem, options, link.obstacle_index);
    t.term.penalty_scale = options.dynamic_penalty_scale;
    t.term.basis = CubicBasis(sample.u);
    t.term.obstacle = obs.PositionAt(sample.time);
    t.index = {sample.segment, sample.segment + 1, sample.segment + 2, sample.segment + 3};
    terms.dynamic_clearance.push_back(t);
  }
  if (weights.fitness > 0.0) {
    for (size_t k = 0; k < problem.reference_points.size(); ++k) {
      const double s = problem.reference_times[k] / ts;
      const int seg = std::clamp(static_cast<int>(std::floor(s)), 0, n - 4);
      if (!any_free(seg, 4)) continue;
      PlacedTerm<FitnessTerm> t;
      t.term.weight = weights.fitness;
      t.term.basis = CubicBasis(std::clamp(s - seg, 0.0, 1.0));
      t.term.target = problem.reference_points[k];
      t.index = {seg, seg + 1, seg + 2, seg + 3};
      terms.fitness.push_back(t);
    }
  }
  return terms;
}

namespace {

// Evaluates one placed term at q; adds 1/2 |r|^2 to *cost and J^T r to *gradient (if set).
template <class Term>
bool Accumulate(const PlacedTerm<Term>& placed, const Eigen::Matrix2Xd& q, double* cost,
                Eigen::Matrix2Xd* gradient) {
  constexpr int kN = Term::kNumPoints;
  constexpr int kR = Term::kNumResiduals;
  const double* params[kN];
  for (int k = 0; k < kN; ++k) params[k] = q.data() + 2 * placed.index[k];
  double r[kR];
  double jac_storage[kN][kR * 2];
  double* jac[kN];
  for (int k = 0; k < kN; ++k) jac[k] = jac_storage[k];
  if (!placed.term.Evaluate(params, r, gradient != nullptr ? jac : nullptr)) return false;
  double sq = 0.0;
  for (int i = 0; i < kR; ++i) sq += r[i] * r[i];
  if (!std::isfinite(sq)) return false;
  *cost += 0.5 * sq;
  if (gradient != nullptr && sq > 0.0) {
    for (int k = 0; k < kN; ++k) {
      double gx = 0.0, gy = 0.0;
      for (int i = 0; i < kR; ++i) {
        gx += jac[k][2 * i] * r[i];
        gy += jac[k][2 * i + 1] * r[i];
      }
      (*gradient)(0, placed.index[k]) += gx;
      (*gradient)(1, placed.index[k]) += gy;
    }
  }
  return true;
}

}  // namespace

TermCosts EvaluateTermCosts(const TermList& terms, const Eigen::Matrix2Xd& q) {
  TermCosts costs;
  terms.ForEach([&](const auto& placed, double TermCosts::*member) {
    double c = 0.0;
    if (!Accumulate(placed, q, &c, nullptr)) c = std::numeric_limits<double>::quiet_NaN();
    costs.*member += c;
  });
  return costs;
}

bool EvaluateObjective(const TermList& terms, const Eigen::Matrix2Xd& q, double* cost,
                       Eigen::Matrix2Xd* gradient) {
  *cost = 0.0;
  if (gradient != nullptr) gradient->setZero(2, q.cols());
  bool ok = true;
  terms.ForEach([&](const auto& placed, double TermCosts::*) {
    if (ok) ok = Accumulate(placed, q, cost, gradient);
  });
  return ok;
}

int AddDynamicLinks(const RefineProblem& problem, const RefineOptions& options,
                    const Eigen::Matrix2Xd& q, double activation, std::vector<DynamicLink>* links,
                    int* violated) {
  if (violated != nullptr) *violated = 0;
  const int n = static_cast<int>(q.cols());
  if (n < 4 || problem.obstacles.empty()) return 0;
  const ControlLayout layout(n);
  const double ts = problem.initial.ts();
  const int per_span = options.DynamicSamplesPerSpan(ts);
  int added = 0;
  for (int m = 0; m < NumSamples(n, per_span); ++m) {
    const SplineSample s = SampleAt(m, n, ts, per_span);
    bool free = false;
    for (int k = s.segment; k < s.segment + 4; ++k) free = free || layout.IsFree(k);
    if (!free) continue;
    const std::array<double, 4> b = CubicBasis(s.u);
    Vec2 x = Vec2::Zero();
    for (int k = 0; k < 4; ++k) x += b[k] * Vec2(q.col(s.segment + k));
    for (int i = 0; i < static_cast<int>(problem.obstacles.size()); ++i) {
      const double d = (x - problem.obstacles[i].PositionAt(s.time)).norm();
      const double safe = SafeDistance(problem, options, i);
      if (d >= safe + activation) continue;
      const DynamicLink link{m, i};
      if (std::find(links->begin(), links->end(), link) != links->end()) continue;
      links->push_back(link);
      ++added;
      if (violated != nullptr && d < safe) ++*violated;
    }
  }
  return added;
}

}  // namespace stwp::backend
