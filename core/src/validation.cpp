#include "stwp/core/validation.hpp"

namespace stwp {

bool Fail(std::string* error, const std::string& field, const std::string& value,
          const std::string& bound) {
  if (error != nullptr) *error = field + " = " + value + ". Violated constraint: " + bound;
  return false;
}

bool Fail(std::string* error, const std::string& field, double value, const std::string& bound) {
  return Fail(error, field, FormatNumber(value), bound);
}

bool Positive(double x, const std::string& field, std::string* error) {
  return IsPositive(x) || Fail(error, field, x, "finite and > 0");
}

bool NonNegative(double x, const std::string& field, std::string* error) {
  return IsNonNegative(x) || Fail(error, field, x, "finite and >= 0");
}

bool AtLeast(int x, int lo, const std::string& field, std::string* error) {
  return x >= lo || Fail(error, field, std::to_string(x), ">= " + std::to_string(lo));
}

}  // namespace stwp
