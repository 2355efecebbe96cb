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
