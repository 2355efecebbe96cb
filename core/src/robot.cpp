#include "stwp/core/robot.hpp"

#include <cmath>

#include "stwp/core/validation.hpp"

namespace stwp {

bool RobotParams::IsValid(std::string* error) const {
  const struct {
    const char* name;
    double value;
  } positive[] = {{"radius", radius},       {"v_max", v_max},
                  {"a_max", a_max},         {"omega_max", omega_max},
                  {"alpha_max", alpha_max}, {"sensing_range", sensing_range}};
  for (const auto& f : positive) {
    if (!Positive(f.value, std::string("RobotParams::") + f.name, error)) return false;
  }
  return true;
}

}  // namespace stwp
