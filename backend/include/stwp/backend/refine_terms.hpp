#pragma once
// The assembled objective of one refinement subproblem: every cost term placed on the
// control points it reads. Both refiners consume the same TermList, so the Ceres residual
// blocks, the L-BFGS objective and the Ipopt objective/constraints are one definition.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "stwp/backend/dynamic_clearance_term.hpp"
#include "stwp/backend/esdf_clearance_term.hpp"
#include "stwp/backend/feasibility_term.hpp"
#include "stwp/backend/fitness_term.hpp"
#include "stwp/backend/refine_options.hpp"
#include "stwp/backend/refine_problem.hpp"
#include "stwp/backend/smoothness_term.hpp"
#include "stwp/backend/static_collision_term.hpp"

namespace stwp::backend {

/// A curve sample (SampleAt) that must keep clear of a predicted obstacle.
struct DynamicLink {
  int sample = -1;
  int obstacle_index = -1;
  bool operator==(const DynamicLink& o) const {
    return sample == o.sample && obstacle_index == o.obstacle_index;
  }
};

/// The collision constraints currently attached to the control points (grown by the
/// rebound loop).
struct ActiveConstraints {
  std::vector<CollisionPair> pairs;
  std::vector<DynamicLink> dynamic;
};

/// A term and the indices of the consecutive control points it reads.
template <class Term>
struct PlacedTerm {
  Term term;
  std::array<int, Term::kNumPoints> index{};
};

/// Cost per term (each a sum of 1/2 |r|^2, see core/bspline_terms.hpp) at some control points.
struct TermCosts {
  double smoothness = 0.0;
  double static_collision = 0.0;
  double esdf_clearance = 0.0;
  double dynamic_clearance = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
  double fitness = 0.0;
  double total() const {
    return smoothness + static_collision + esdf_clearance + dynamic_clearance + velocity +
           acceleration + fitness;
  }
};

struct TermList {
  std::vector<PlacedTerm<SmoothnessTerm>> smoothness;
  std::vector<PlacedTerm<StaticCollisionTerm>> static_collision;
  std::vector<PlacedTerm<EsdfClearanceTerm>> esdf_clearance;
  std::vector<PlacedTerm<DynamicClearanceTerm>> dynamic_clearance;
  std::vector<PlacedTerm<VelocityTerm>> velocity;
  std::vector<PlacedTerm<AccelerationTerm>> acceleration;
  std::vector<PlacedTerm<FitnessTerm>> fitness;

  /// Calls f(placed_term, TermCosts member pointer) for every term of every kind.
  template <class F>
  void ForEach(F&& f) const {
    for (const auto& t : smoothness) f(t, &TermCosts::smoothness);
    for (const auto& t : static_collision) f(t, &TermCosts::static_collision);
    for (const auto& t : esdf_clearance) f(t, &TermCosts::esdf_clearance);
    for (const auto& t : dynamic_clearance) f(t, &TermCosts::dynamic_clearance);
    for (const auto& t : velocity) f(t, &TermCosts::velocity);
    for (const auto& t : acceleration) f(t, &TermCosts::acceleration);
    for (const auto& t : fitness) f(t, &TermCosts::fitness);
  }
};

/// Safe distance D of obstacle i: r_robot + r_i + margin.
inline double SafeDistance(const RefineProblem& problem, const RefineOptions& options,
                           int obstacle) {
  return problem.map->robot_radius + problem.obstacles[obstacle].radius + options.dynamic_margin;
}

/// The weights a problem of knot span ts uses (RefineOptions::scale_weights_with_ts).
CostWeights EffectiveWeights(const CostWeights& weights, const RefineOptions& options, double ts);

/// Places every term of the subproblem, with EffectiveWeights(weights, options, ts). When
/// `only_free_windows`, windows that read no free control point (constant cost) are left out, as an
/// optimiser wants; otherwise all are kept (for reporting the cost of a whole spline).
TermList BuildTermList(const RefineProblem& problem, const RefineOptions& options,
                       const CostWeights& weights, const ActiveConstraints& active,
                       bool only_free_windows);

/// Cost per term at control points q (2 x n).
TermCosts EvaluateTermCosts(const TermList& terms, const Eigen::Matrix2Xd& q);

/// Total cost and, when gradient != null, its gradient (2 x n, fixed points included; the
/// caller ignores those). Returns false when a term could not be evaluated (NaN).
bool EvaluateObjective(const TermList& terms, const Eigen::Matrix2Xd& q, double* cost,
                       Eigen::Matrix2Xd* gradient);

/// Dynamic links whose curve sample is (or comes) within safe distance + activation of the
/// obstacle's prediction at that time, for samples whose segment has a free control point.
/// Appends only links not yet present; returns how many were added, and in *violated (if
/// set) how many of those are already closer than the safe distance.
int AddDynamicLinks(const RefineProblem& problem, const RefineOptions& options,
                    const Eigen::Matrix2Xd& q, double activation, std::vector<DynamicLink>* links,
                    int* violated = nullptr);

}  // namespace stwp::backend
