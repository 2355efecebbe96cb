#include "stwp/backend/refine_problem.hpp"

#include <string>

#include "validation.hpp"

namespace stwp::backend {

using internal::Fail;
using internal::Positive;
using internal::Str;

namespace {
std::string PointStr(const Vec2& p) { return "[" + Str(p.x()) + ", " + Str(p.y()) + "]"; }
}  // namespace

bool RefineProblem::IsValid(std::string* error) const {
  if (map == nullptr) return Fail(error, "RefineProblem::map", "null", "a map is required");
  if (map->raw.empty() || map->esdf.empty() || map->inflated.empty()) {
    return Fail(error, "RefineProblem::map", "empty", "built by StaticMap::Build");
  }
  if (initial.degree() != 3) {
    return Fail(error, "RefineProblem::initial.degree", Str(initial.degree()), "== 3");
  }
  if (initial.num_control_points() < 4) {
    return Fail(error, "RefineProblem::initial.num_control_points",
                Str(initial.num_control_points()), ">= 4");
  }
  if (!Positive(initial.ts(), "RefineProblem::initial.ts", error)) return false;
  for (int j = 0; j < initial.num_control_points(); ++j) {
    const Vec2 q = initial.control_points().col(j);
    if (!q.allFinite()) {
      return Fail(error, "RefineProblem::initial.control_points[" + std::to_string(j) + "]",
                  PointStr(q), "finite");
    }
  }
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const std::string f = "RefineProblem::obstacles[" + std::to_string(i) + "]";
    if (!obstacles[i].position.allFinite()) {
      return Fail(error, f + ".position", PointStr(obstacles[i].position), "finite");
    }
    if (!obstacles[i].velocity.allFinite()) {
      return Fail(error, f + ".velocity", PointStr(obstacles[i].velocity), "finite");
    }
    if (!Positive(obstacles[i].radius, f + ".radius", error)) return false;
  }
  if (!Positive(limits.v_max, "RefineProblem::limits.v_max", error) ||
      !Positive(limits.a_max, "RefineProblem::limits.a_max", error) ||
      !Positive(clearance, "RefineProblem::clearance", error)) {
    return false;
  }
  if (reference_points.size() != reference_times.size()) {
    return Fail(error, "RefineProblem::reference_times.size",
                std::to_string(reference_times.size()),
                "== reference_points.size (" + std::to_string(reference_points.size()) + ")");
  }
  for (size_t k = 0; k < reference_points.size(); ++k) {
    const std::string f = "RefineProblem::reference_points[" + std::to_string(k) + "]";
    if (!reference_points[k].allFinite()) {
      return Fail(error, f, PointStr(reference_points[k]), "finite");
    }
    const double t = reference_times[k];
    if (!(std::isfinite(t) && t >= 0.0 && t <= initial.duration() + 1e-9)) {
      return Fail(error, "RefineProblem::reference_times[" + std::to_string(k) + "]", Str(t),
                  "in [0, initial.duration() = " + Str(initial.duration()) + "]");
    }
  }
  return true;
}

}  // namespace stwp::backend
