#include "stwp/backend/refine_result.hpp"

#include <algorithm>

namespace stwp::backend {

double ConstraintViolation::worst() const {
  return std::max({pair, dynamic, velocity, acceleration});
}

}  // namespace stwp::backend
