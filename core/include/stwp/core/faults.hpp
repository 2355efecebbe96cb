#pragma once
// Test-only fault injection (docs/reliability.md#faults): a FaultPlan lists which part of the
// stack misbehaves and during which window of simulated time. It is plain data carried by
// SimOptions::faults; RunEpisode hands it to the waypoint generator (SetFaultPlan) before
// every Reset, and the simulator applies the faults of the world (observations, obstacles)
// itself. The default plan is empty, and no experiment flag or file sets one: only tests and
// `stwp-soak --faults` do, and an episode run with faults lists them in its JSON.
//
// Every fault is deterministic: it is active exactly when from_s <= t < until_s (t the
// simulated time of the call), so the same plan and seed give the same episode.
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

enum class FaultKind {
  kBackendFailure,      ///< ST-WP's refiner reports failure (RefineStatus::kFailed)
  kBackendNan,          ///< ST-WP's refiner claims success with NaN control points
  kFrontendBudget,      ///< ST-WP's front-end runs with a budget of 0 expansions
  kFrontendNoPath,      ///< ST-WP's front-end finds nothing (FrontendStatus::kNoPath)
  kGlobalBudget,        ///< every global plan runs with a budget of 1 expansion
  kGlobalNoPath,        ///< every global plan finds nothing (HybridAStarStatus::kNoPath)
  kObservationDropout,  ///< the robot observes no dynamic obstacle (generator and local)
  kObstacleTeleport,    ///< dynamic obstacle `obstacle` is displaced by `offset`
};
/// The names of FaultKind's values: ToString and FromName read only this table.
inline constexpr EnumName<FaultKind> kFaultKindNames[] = {
    {FaultKind::kBackendFailure, "backend_failure"},
    {FaultKind::kBackendNan, "backend_nan"},
    {FaultKind::kFrontendBudget, "frontend_budget"},
    {FaultKind::kFrontendNoPath, "frontend_no_path"},
    {FaultKind::kGlobalBudget, "global_budget"},
    {FaultKind::kGlobalNoPath, "global_no_path"},
    {FaultKind::kObservationDropout, "observation_dropout"},
    {FaultKind::kObstacleTeleport, "obstacle_teleport"},
};
inline const char* ToString(FaultKind value) { return NameOf(kFaultKindNames, value); }
constexpr int kNumFaultKinds = static_cast<int>(std::size(kFaultKindNames));
/// "backend_failure", "backend_nan", ... (ToString's names); nullopt otherwise.
std::optional<FaultKind> FaultKindFromString(const std::string& name);
std::vector<FaultKind> AllFaultKinds();

struct Fault {
  FaultKind kind = FaultKind::kBackendFailure;
  double from_s = 0.0;  ///< active from this simulated time [s]; finite, >= 0
  /// Active until (excluding) this time [s]; > from_s, may be +infinity.
  double until_s = std::numeric_limits<double>::infinity();
  int obstacle = 0;              ///< kObstacleTeleport: index into AllObstacles(); >= 0
  Vec2 offset = Vec2(2.0, 0.0);  ///< kObstacleTeleport: displacement [m]; finite

  bool ActiveAt(double time) const { return time >= from_s && time < until_s; }
  /// Returns false and names the bad field and its bound in *error.
  bool IsValid(std::string* error) const;
  /// e.g. "backend_nan [1, 3) s" or "obstacle_teleport of obstacle 0 by (2, 0) m [4, 5) s".
  std::string Describe() const;
};

struct FaultPlan {
  std::vector<Fault> faults;  ///< empty: no fault (every normal run)

  bool empty() const { return faults.empty(); }
  /// True when a fault of `kind` is active at `time`.
  bool Active(FaultKind kind, double time) const;
  bool IsValid(std::string* error) const;
  /// "none" or the faults' Describe() joined by "; ".
  std::string Describe() const;
};

/// One fault of `kind` active in [from_s, until_s).
FaultPlan SingleFault(FaultKind kind, double from_s = 0.0,
                      double until_s = std::numeric_limits<double>::infinity());

}  // namespace stwp
