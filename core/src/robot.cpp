#include "stwp/core/robot.hpp"

#include <cmath>

#include "stwp/core/types.hpp"

namespace stwp {

bool RobotParams::IsValid(std::string* error) const {
  const struct {
    const char* name;
    double value;
  } positive[] = {{"radius", radius},       {"v_max", v_max},
                  {"a_max", a_max},         {"omega_max", omega_max},
                  {"alpha_max", alpha_max}, {"sensing_range", sensing_range}};
  for (const auto& f : positive) {
    if (!std::isfinite(f.value) || f.value <= 0.0) {
      if (error) {
        *error = std::string("RobotParams::") + f.name + " = " + FormatNumber(f.value) +
                 ". Violated constraint: finite and > 0";
      }
      return false;
    }
  }
  return true;
}

}  // namespace stwp
