#pragma once
// The back-end's names for the shared option checks (stwp/core/validation.hpp): messages in
// the Ceres style, "Struct::field = value. Violated constraint: > 0". Internal to the back-end.
#include <initializer_list>
#include <string>

#include "stwp/core/types.hpp"
#include "stwp/core/validation.hpp"

namespace stwp::backend::internal {

using stwp::AtLeast;
using stwp::Fail;
using stwp::NonNegative;
using stwp::Positive;

/// The value among `values` whose ToString (found by argument-dependent lookup) is `name`;
/// false, *out untouched, when none is.
template <class Enum>
bool FromName(const std::string& name, std::initializer_list<Enum> values, Enum* out) {
  for (Enum v : values) {
    if (name == ToString(v)) {
      *out = v;
      return true;
    }
  }
  return false;
}

inline std::string Str(double x) { return FormatNumber(x); }
inline std::string Str(int x) { return std::to_string(x); }

}  // namespace stwp::backend::internal
