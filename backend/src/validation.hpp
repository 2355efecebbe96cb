#pragma once
// Option and input checks in the Ceres style: "Struct::field = value. Violated constraint:
// > 0". Internal to the back-end.
#include <cmath>
#include <sstream>
#include <string>

#include "stwp/core/types.hpp"

namespace stwp::backend::internal {

inline bool Fail(std::string* error, const std::string& field, const std::string& value,
                 const std::string& constraint) {
  if (error != nullptr) *error = field + " = " + value + ". Violated constraint: " + constraint;
  return false;
}

inline std::string Str(double x) { return FormatNumber(x); }
inline std::string Str(int x) { return std::to_string(x); }

/// x finite and > lo.
inline bool Positive(double x, const std::string& field, std::string* error) {
  if (!(std::isfinite(x) && x > 0.0)) return Fail(error, field, Str(x), "finite and > 0");
  return true;
}
/// x finite and >= 0.
inline bool NonNegative(double x, const std::string& field, std::string* error) {
  if (!(std::isfinite(x) && x >= 0.0)) return Fail(error, field, Str(x), "finite and >= 0");
  return true;
}
inline bool AtLeast(int x, int lo, const std::string& field, std::string* error) {
  if (x < lo) return Fail(error, field, Str(x), ">= " + std::to_string(lo));
  return true;
}

}  // namespace stwp::backend::internal
