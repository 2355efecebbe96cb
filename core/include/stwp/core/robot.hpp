#pragma once
// Robot and world defaults (docs/core-model.md#robot-and-world-defaults), in one place.
#include <string>

namespace stwp {

struct RobotParams {
  double radius = 0.3;          ///< disc radius [m]
  double v_max = 1.0;           ///< max linear speed [m/s]; CADRL's preferred speed
  double a_max = 1.0;           ///< max linear acceleration [m/s^2]
  double omega_max = 1.0;       ///< max turn rate [rad/s]
  double alpha_max = 2.0;       ///< max angular acceleration [rad/s^2]
  double sensing_range = 3.5;   ///< range at which dynamic obstacles are observed [m]
  bool holonomic = false;       ///< holonomic instead of differential drive

  /// Returns false and names the first bad field in *error.
  bool IsValid(std::string* error) const;
};

}  // namespace stwp
