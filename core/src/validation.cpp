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

std::string NestedFieldPath(const std::string& parent, const std::string& member,
                            const std::string& message) {
  const std::string prefix = parent + "." + member;
  const std::size_t end = message.find(" = ");
  if (end == std::string::npos) return prefix + ": " + message;
  const std::string field = message.substr(0, end);
  // The field's path below the member: the root is the member's own struct ("Struct::field",
  // "Outer::Struct::field") or a path already made from it ("Struct.a.b", "Struct::a.b").
  const std::size_t dot = field.find('.');
  const std::string root = field.substr(0, dot);
  const std::string below = dot == std::string::npos ? "" : field.substr(dot + 1);
  const std::size_t colons = root.rfind("::");
  std::string rest;
  if (colons != std::string::npos) {
    rest = root.substr(colons + 2) + (below.empty() ? "" : "." + below);
  } else {
    rest = dot == std::string::npos ? root : below;
  }
  return prefix + "." + rest + message.substr(end);
}

}  // namespace stwp
