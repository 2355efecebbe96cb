#pragma once
// The back-end's names for the shared option checks (stwp/core/validation.hpp): messages in
// the Ceres style, "Struct::field = value. Violated constraint: > 0". Internal to the back-end.
#include <string>

#include "stwp/core/types.hpp"
#include "stwp/core/validation.hpp"

namespace stwp::backend::internal {

using stwp::AtLeast;
using stwp::Fail;
using stwp::FromName;
using stwp::NestedValid;
using stwp::NonNegative;
using stwp::Positive;

inline std::string Str(double x) { return FormatNumber(x); }
inline std::string Str(int x) { return std::to_string(x); }

}  // namespace stwp::backend::internal
