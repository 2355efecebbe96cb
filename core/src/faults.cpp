#include "stwp/core/faults.hpp"

#include <cmath>

#include "stwp/core/validation.hpp"

namespace stwp {

std::vector<FaultKind> AllFaultKinds() {
  std::vector<FaultKind> out;
  for (const EnumName<FaultKind>& row : kFaultKindNames) out.push_back(row.value);
  return out;
}

std::optional<FaultKind> FaultKindFromString(const std::string& name) {
  FaultKind kind;
  if (FromName(name, kFaultKindNames, &kind)) return kind;
  return std::nullopt;
}

bool Fault::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "Fault::");
  if (!IsNonNegative(from_s)) return fail("from_s", from_s, "finite and >= 0");
  if (std::isnan(until_s) || until_s <= from_s) {
    return fail("until_s", until_s, "> from_s = " + FormatNumber(from_s));
  }
  if (kind == FaultKind::kObstacleTeleport) {
    if (obstacle < 0) return fail("obstacle", obstacle, ">= 0");
    if (!AllFinite(offset)) return fail("offset", "non-finite", "finite");
  }
  return true;
}

std::string Fault::Describe() const {
  std::string s = ToString(kind);
  if (kind == FaultKind::kObstacleTeleport) {
    s += " of obstacle " + std::to_string(obstacle) + " by (" + FormatNumber(offset.x()) + ", " +
         FormatNumber(offset.y()) + ") m";
  }
  s += " [" + FormatNumber(from_s) + ", " +
       (std::isfinite(until_s) ? FormatNumber(until_s) : std::string("inf")) + ") s";
  return s;
}

bool FaultPlan::Active(FaultKind kind, double time) const {
  for (const Fault& f : faults) {
    if (f.kind == kind && f.ActiveAt(time)) return true;
  }
  return false;
}

bool FaultPlan::IsValid(std::string* error) const {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const std::string member = "faults[" + std::to_string(i) + "]";
    if (!NestedValid(faults[i], "FaultPlan", member.c_str(), error)) return false;
  }
  return true;
}

std::string FaultPlan::Describe() const {
  if (faults.empty()) return "none";
  std::string s;
  for (const Fault& f : faults) s += (s.empty() ? "" : "; ") + f.Describe();
  return s;
}

FaultPlan SingleFault(FaultKind kind, double from_s, double until_s) {
  FaultPlan plan;
  Fault f;
  f.kind = kind;
  f.from_s = from_s;
  f.until_s = until_s;
  plan.faults.push_back(f);
  return plan;
}

}  // namespace stwp
