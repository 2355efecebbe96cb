#include "stwp/backend/refine_options.hpp"

#include <algorithm>
#include <cmath>

#include "validation.hpp"

namespace stwp::backend {

using internal::AtLeast;
using internal::Fail;
using internal::NonNegative;
using internal::Positive;
using internal::Str;

bool StaticCollisionModelFromString(const std::string& name, StaticCollisionModel* model) {
  return internal::FromName(name, kStaticCollisionModelNames, model);
}

bool CostWeights::IsValid(std::string* error) const {
  return Positive(smoothness, "CostWeights::smoothness", error) &&
         NonNegative(static_collision, "CostWeights::static_collision", error) &&
         NonNegative(esdf_clearance, "CostWeights::esdf_clearance", error) &&
         NonNegative(dynamic_clearance, "CostWeights::dynamic_clearance", error) &&
         NonNegative(velocity, "CostWeights::velocity", error) &&
         NonNegative(acceleration, "CostWeights::acceleration", error) &&
         NonNegative(fitness, "CostWeights::fitness", error);
}

bool CollisionPairOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(walk_step) && walk_step > 0.0 && walk_step <= 1.0)) {
    return Fail(error, "CollisionPairOptions::walk_step", Str(walk_step), "in (0, 1]");
  }
  return Positive(window_margin, "CollisionPairOptions::window_margin", error) &&
         AtLeast(window_growths, 0, "CollisionPairOptions::window_growths", error) &&
         AtLeast(max_expansions, 1, "CollisionPairOptions::max_expansions", error) &&
         (std::isfinite(heuristic_weight) && heuristic_weight >= 1.0
              ? true
              : Fail(error, "CollisionPairOptions::heuristic_weight", Str(heuristic_weight),
                     "finite and >= 1")) &&
         Positive(max_surface_search, "CollisionPairOptions::max_surface_search", error);
}

bool TrajectoryCheckOptions::IsValid(std::string* error) const {
  return Positive(max_sample_spacing, "TrajectoryCheckOptions::max_sample_spacing", error) &&
         Positive(max_sample_dt, "TrajectoryCheckOptions::max_sample_dt", error) &&
         NonNegative(wall_margin, "TrajectoryCheckOptions::wall_margin", error) &&
         NonNegative(obstacle_margin, "TrajectoryCheckOptions::obstacle_margin", error) &&
         NonNegative(limit_tolerance, "TrajectoryCheckOptions::limit_tolerance", error);
}

int RefineOptions::DynamicSamplesPerSpan(double ts) const {
  return std::max(1, static_cast<int>(std::ceil(ts / dynamic_sample_dt - 1e-9)));
}

bool RefineOptions::IsValid(std::string* error) const {
  return NestedValid(weights, "RefineOptions", "weights", error) &&
         NestedValid(pairs, "RefineOptions", "pairs", error) &&
         NestedValid(check, "RefineOptions", "check", error) &&
         NonNegative(dynamic_margin, "RefineOptions::dynamic_margin", error) &&
         Positive(dynamic_penalty_scale, "RefineOptions::dynamic_penalty_scale", error) &&
         NonNegative(dynamic_activation, "RefineOptions::dynamic_activation", error) &&
         Positive(dynamic_sample_dt, "RefineOptions::dynamic_sample_dt", error) &&
         Positive(reference_ts, "RefineOptions::reference_ts", error) &&
         AtLeast(max_rebounds, 0, "RefineOptions::max_rebounds", error) &&
         AtLeast(max_weight_doublings, 0, "RefineOptions::max_weight_doublings", error);
}

}  // namespace stwp::backend
