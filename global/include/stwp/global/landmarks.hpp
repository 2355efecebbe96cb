#pragma once
// Landmark waypoints (paper Alg. 1, docs/global.md#landmarks-computelandmarks-paper-alg-1):
// critical points of the global trajectory where the heading turns by more than a threshold.
//
// Walk the trajectory at dt, omega(t) = (v x a) / |v|^2 (signed), dtheta += omega dt. When
// |dtheta| > delta_theta_threshold and the distance to the previous landmark (initially the
// start) exceeds min_distance, emit a landmark and reset dtheta. When omega changes sign,
// optionally emit a "reversal" landmark (if the turn just finished amounted to at least
// reversal_min_turn and the distance rule holds) and reset dtheta. Points within
// goal_exclusion_distance of the goal are skipped; the goal is always the last landmark.
//
// Heading is undefined where the speed is below min_speed (stops, turns in place): such
// stretches contribute the wrapped heading change between the last direction before and the
// first direction after them, so a stop-and-reverse still counts as a turn.
#include <string>
#include <vector>

#include "stwp/core/bspline.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/types.hpp"
#include "stwp/global/double_integrator.hpp"

namespace stwp {

struct LandmarkOptions {
  double dt = 0.01;                                   ///< integration step [s], > 0
  double delta_theta_threshold = 0.3490658503988659;  ///< 20 deg [rad], > 0
  double min_distance = 2.0;                      ///< D_th: min spacing between landmarks [m], >= 0
  double goal_exclusion_distance = 2.0;           ///< no landmark this close to the goal [m], >= 0
  bool reset_on_sign_change = true;               ///< reset dtheta when omega changes sign
  bool landmark_on_reversal = true;               ///< emit a landmark when the turn reverses
  double reversal_min_turn = 0.3490658503988659;  ///< |dtheta| before a reversal to count
  double omega_deadband = 0.02;                   ///< |omega| below this has no sign [rad/s], >= 0
  double min_speed = 0.02;                        ///< heading defined above this speed [m/s], > 0
  bool final_goal_only = false;                   ///< ablation: the goal is the only landmark

  bool IsValid(std::string* error) const;
};

enum class LandmarkReason { kTurn, kReversal, kGoal };
/// The names of LandmarkReason's values: ToString and FromName read only this table.
inline constexpr EnumName<LandmarkReason> kLandmarkReasonNames[] = {
    {LandmarkReason::kTurn, "turn"},
    {LandmarkReason::kReversal, "reversal"},
    {LandmarkReason::kGoal, "goal"},
};
inline const char* ToString(LandmarkReason value) { return NameOf(kLandmarkReasonNames, value); }

struct Landmark {
  Vec2 position = Vec2::Zero();
  double time = 0.0;        ///< trajectory time of the landmark (duration for the goal)
  double turn_angle = 0.0;  ///< accumulated signed heading change that triggered it [rad]
  LandmarkReason reason = LandmarkReason::kTurn;
};

/// Landmarks along a cubic (degree >= 2) B-spline trajectory; throws InputError for invalid
/// options. An empty spline gives only the goal.
std::vector<Landmark> ComputeLandmarks(const UniformBspline& trajectory, const Vec2& goal,
                                       const LandmarkOptions& options = {});
/// Same along a piecewise-polynomial (hybrid A*) trajectory.
std::vector<Landmark> ComputeLandmarks(const PolynomialTrajectory& trajectory, const Vec2& goal,
                                       const LandmarkOptions& options = {});

}  // namespace stwp
