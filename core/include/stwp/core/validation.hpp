#pragma once
// Helpers for Options::IsValid(std::string* error) in every module. Messages are in the Ceres
// style: "Struct::field = value. Violated constraint: bound".
#include <cmath>
#include <string>

#include "stwp/core/enum_names.hpp"  // FromName
#include "stwp/core/types.hpp"

namespace stwp {

/// Writes "<field> = <value>. Violated constraint: <bound>" to *error (when not null).
/// Always returns false, so that IsValid can `return Fail(...)`.
bool Fail(std::string* error, const std::string& field, const std::string& value,
          const std::string& bound);
/// The same with the value written by FormatNumber (integers print as integers).
bool Fail(std::string* error, const std::string& field, double value, const std::string& bound);

/// Fail with a fixed field prefix, for one IsValid:
///   const PrefixedFail fail(error, "HybridAStarOptions::");
///   if (!IsPositive(tau)) return fail("tau", tau, "> 0");
class PrefixedFail {
 public:
  PrefixedFail(std::string* error, const char* prefix) : error_(error), prefix_(prefix) {}
  bool operator()(const std::string& field, double value, const std::string& bound) const {
    return Fail(error_, prefix_ + field, value, bound);
  }
  bool operator()(const std::string& field, const std::string& value,
                  const std::string& bound) const {
    return Fail(error_, prefix_ + field, value, bound);
  }

 private:
  std::string* error_;
  const char* prefix_;  ///< a string literal: nothing is copied until a check fails
};

/// x is finite and > 0.
inline bool IsPositive(double x) { return std::isfinite(x) && x > 0.0; }
/// x is finite and >= 0.
inline bool IsNonNegative(double x) { return std::isfinite(x) && x >= 0.0; }

/// Checks that write the message themselves; true when the check holds.
/// x finite and > 0, else "field = x. Violated constraint: finite and > 0".
bool Positive(double x, const std::string& field, std::string* error);
/// x finite and >= 0, else "... Violated constraint: finite and >= 0".
bool NonNegative(double x, const std::string& field, std::string* error);
/// x >= lo, else "... Violated constraint: >= lo".
bool AtLeast(int x, int lo, const std::string& field, std::string* error);

/// The message of a member struct's failed IsValid with its field named by the whole path
/// from the struct that holds it, so that a nested error says where the value sits:
///   NestedFieldPath("CeresRefinerOptions", "refine",
///                   "RefineOptions.weights.smoothness = -1. Violated constraint: ...")
///     == "CeresRefinerOptions.refine.weights.smoothness = -1. Violated constraint: ..."
/// A field without a path ("CostWeights::smoothness = ...") becomes "<parent>.<member>.
/// smoothness"; a message that names no field ("no ' = '") is prefixed "<parent>.<member>: ".
std::string NestedFieldPath(const std::string& parent, const std::string& member,
                            const std::string& message);

/// IsValid of the member `member` of the options struct `parent`: true when it holds, else
/// *error (when not null) is its message with the field's whole path (NestedFieldPath).
///   return NestedValid(weights, "RefineOptions", "weights", error) && ...;
template <typename Options>
bool NestedValid(const Options& nested, const char* parent, const char* member,
                 std::string* error) {
  std::string inner;
  if (nested.IsValid(&inner)) return true;
  if (error != nullptr) *error = NestedFieldPath(parent, member, inner);
  return false;
}

/// Throws InputError(file, field, value, <the IsValid message>) when !options.IsValid.
/// Returns `options`, so that it can stand in a constructor's initialiser list.
template <typename Options>
const Options& ValidateOrThrow(const Options& options, const std::string& file,
                               const std::string& field, const std::string& value = "") {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(file, field, value, error);
  return options;
}

}  // namespace stwp
