#include "stwp/backend/refine_result.hpp"

#include <algorithm>

namespace stwp::backend {

const char* ToString(RefineStatus status) {
  switch (status) {
    case RefineStatus::kSuccess:
      return "success";
    case RefineStatus::kFallbackInitial:
      return "fallback_initial";
    case RefineStatus::kFallbackQuintic:
      return "fallback_quintic";
    case RefineStatus::kFailed:
      return "failed";
    case RefineStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

double ConstraintViolation::worst() const {
  return std::max({pair, dynamic, velocity, acceleration});
}

}  // namespace stwp::backend
