#pragma once
// One result for both refiners (docs/backend.md#after-the-solve-check-re-time-fall-back): what the
// solver did, what it cost, and the checked trajectory that is handed on.
#include <string>

#include "stwp/backend/refine_terms.hpp"
#include "stwp/backend/trajectory_check.hpp"
#include "stwp/core/bspline.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/solver_status.hpp"

namespace stwp::backend {

/// Outcome of the whole refinement: which trajectory is returned and whether it may be used.
enum class RefineStatus {
  kSuccess,          ///< the refined spline passed the dense check (possibly re-timed)
  kFallbackInitial,  ///< the refined spline failed; the initial spline passed instead
  kFallbackQuintic,  ///< both failed; a quintic from the start state to the target passed
  kFailed,           ///< no candidate passed: `spline` is the refined one, NOT usable
  kInvalidInput,     ///< the problem or the options are invalid (message says which field)
};
/// The names of RefineStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<RefineStatus> kRefineStatusNames[] = {
    {RefineStatus::kSuccess, "success"},
    {RefineStatus::kFallbackInitial, "fallback_initial"},
    {RefineStatus::kFallbackQuintic, "fallback_quintic"},
    {RefineStatus::kFailed, "failed"},
    {RefineStatus::kInvalidInput, "invalid_input"},
};
inline const char* ToString(RefineStatus value) { return NameOf(kRefineStatusNames, value); }

/// Violation of the collision and limit constraints at the returned control points (the
/// Ipopt constraint set; for Ceres they are penalties). 0 = satisfied.
struct ConstraintViolation {
  double pair = 0.0;          ///< max over pairs of s_f - (Q - p) . v  [m]
  double dynamic = 0.0;       ///< max of D - |B(t_m) - o_i(t_m)| over the dynamic links [m]
  double velocity = 0.0;      ///< max of |v control point| - v_max [m/s]
  double acceleration = 0.0;  ///< max of |a control point| - a_max [m/s^2]
  double worst() const;
};

struct RefineResult {
  RefineStatus status = RefineStatus::kInvalidInput;
  /// What the (last) numerical solve reported, mapped from Ceres or Ipopt (the shared
  /// vocabulary of core/solver_status.hpp, also SmoothingSummary::solver_status).
  SolverStatus solver_status = SolverStatus::kNotRun;
  std::string backend;            ///< "ceres" | "ipopt"
  std::string solver;             ///< linear solver / method actually used
  std::string message;            ///< what happened, including any fallback reason
  std::string fallback_reason;    ///< why the refined spline was not used (empty: it was)
  int iterations = 0;             ///< solver iterations summed over all solves
  int solves = 0;                 ///< solver runs (1 + rebounds + weight doublings)
  int rebounds = 0;               ///< restarts because new collisions appeared
  int weight_doublings = 0;       ///< collision weight doublings after a failed dense check
  int num_pairs = 0;              ///< {p, v} pairs at the end
  int num_dynamic_links = 0;      ///< curve-sample / obstacle links at the end
  double solve_time_s = 0.0;      ///< wall time inside the numerical solver(s)
  double pairs_time_s = 0.0;      ///< wall time building {p, v} pairs (polygon walk + A*)
  double check_time_s = 0.0;      ///< wall time of the dense checks
  double total_time_s = 0.0;      ///< wall time of Refine(), checks and fallbacks included
  TermCosts initial_cost;         ///< per term, at the initial control points (base weights)
  TermCosts final_cost;           ///< per term, at the refined control points (base weights)
  ConstraintViolation violation;  ///< at the refined control points
  bool retimed = false;           ///< the returned spline was slowed down
  double retime_factor = 1.0;     ///< new ts / old ts
  ActiveConstraints constraints;  ///< the {p, v} pairs and dynamic links at the end
  TrajectoryCheck check;          ///< dense check of the returned spline (always filled)
  UniformBspline refined;         ///< the optimiser's spline before any fallback
  UniformBspline spline;          ///< the returned trajectory (see ok())

  /// True when `spline` passed the dense check (success or a fallback).
  bool ok() const {
    return status == RefineStatus::kSuccess || status == RefineStatus::kFallbackInitial ||
           status == RefineStatus::kFallbackQuintic;
  }
};

}  // namespace stwp::backend
