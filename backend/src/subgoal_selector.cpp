#include "stwp/backend/subgoal_selector.hpp"

#include <cmath>

#include "validation.hpp"

namespace stwp::backend {

using internal::Fail;
using internal::NonNegative;
using internal::Positive;
using internal::Str;

bool SubgoalOptions::IsValid(std::string* error) const {
  if (!Positive(sample_dt, "SubgoalOptions::sample_dt", error) ||
      !Positive(tolerance, "SubgoalOptions::tolerance", error) ||
      !NonNegative(goal_radius, "SubgoalOptions::goal_radius", error)) {
    return false;
  }
  if (!(std::isfinite(horizon) && horizon > tolerance)) {
    return Fail(error, "SubgoalOptions::horizon", Str(horizon), "> tolerance");
  }
  return true;
}

const char* ToString(SubgoalReason reason) {
  switch (reason) {
    case SubgoalReason::kGoal:
      return "goal";
    case SubgoalReason::kAnnulus:
      return "annulus";
    case SubgoalReason::kLastSample:
      return "last_sample";
  }
  return "unknown";
}

SubgoalSelector::SubgoalSelector(const SubgoalOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw InputError("<options>", "SubgoalOptions", "", error);
}

Subgoal SubgoalSelector::Select(const UniformBspline& spline, const Vec2& robot, const Vec2& goal,
                                double from_time) const {
  Subgoal out;
  if ((goal - robot).norm() <= options_.goal_radius) {
    out.point = goal;
    out.reason = SubgoalReason::kGoal;
    return out;
  }
  const double duration = spline.duration();
  const int steps = static_cast<int>(std::ceil(duration / options_.sample_dt - 1e-9));
  const double lo = options_.horizon - options_.tolerance;
  const double hi = options_.horizon + options_.tolerance;
  // Walk backwards: the first sample in the annulus is the furthest one.
  for (int k = steps; k >= 0; --k) {
    const double t = std::min(k * options_.sample_dt, duration);
    if (t < from_time && k != steps) break;
    const Vec2 p = spline.Evaluate(t);
    const double d = (p - robot).norm();
    if (d > lo && d < hi) {
      out.point = p;
      out.time = t;
      out.reason = SubgoalReason::kAnnulus;
      return out;
    }
  }
  out.point = spline.Evaluate(duration);
  out.time = duration;
  out.reason = SubgoalReason::kLastSample;
  return out;
}

}  // namespace stwp::backend
