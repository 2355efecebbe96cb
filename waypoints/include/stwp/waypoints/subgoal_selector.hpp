#pragma once
// Subgoal selection on the refined trajectory (docs/waypoints.md#subgoal-selection-and-st-wp):
// sample the spline every sample_dt; the subgoal is the furthest sample (latest in time) whose
// distance from the robot lies in (horizon - tolerance, horizon + tolerance); the goal itself when
// it is within goal_radius of the robot; the last sample when no sample qualifies.
#include <limits>
#include <string>

#include "stwp/core/bspline.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

struct SubgoalOptions {
  double sample_dt = 0.1;    ///< spline sampling step [s]; > 0
  double horizon = 3.0;      ///< H [m]; > tolerance
  double tolerance = 1.0;    ///< annulus half-width [m]; > 0
  double goal_radius = 3.0;  ///< the goal is the subgoal within this distance [m]; >= 0
  /// Deviation from the reference rule (as SH-WP's): with a map, only the visible prefix of the
  /// trajectory counts (up to the first sample hidden from the robot by the raw map), so the
  /// subgoal is never around a corner for a local planner that drives straight at it. When
  /// the visible prefix has no annulus sample, the subgoal is its last sample.
  bool require_line_of_sight = true;
  /// A sample is visible when the robot's disc, swept along the segment robot -> sample,
  /// keeps this margin from the raw map [m], >= 0: the raw ESDF along the segment is at
  /// least map.robot_radius + line_of_sight_margin (0.3 + 0.1 = 0.4 m by default), or the
  /// robot's own ESDF distance when that is smaller (as SH-WP's rule), or the smallest raw
  /// ESDF of the trajectory's samples up to this one when that is smaller still (a look
  /// along a path that passes a wall closely asks no more than the path keeps) but never
  /// below map.robot_radius (the robot's disc stays off the walls) unless the robot is.
  double line_of_sight_margin = 0.1;
  /// Only samples at most this long after `from_time` (the robot's place on the trajectory)
  /// are candidates [s], > 0; infinity (the reference rule, the default): the whole trajectory. A
  /// few seconds keep the local planner in step with the trajectory's timing — where it slows down
  /// or waits for a predicted obstacle, the subgoal does too — instead of sending it to the
  /// furthest point 2–4 m away at once (docs/backend.md, `stwp-experiment --subgoal-lead`).
  double max_lead_time = std::numeric_limits<double>::infinity();

  bool IsValid(std::string* error) const;
};

enum class SubgoalReason {
  kGoal,        ///< the goal is within goal_radius
  kAnnulus,     ///< the furthest sample in the annulus
  kLastSample,  ///< no sample in the annulus: the spline's end
  kVisible,     ///< no visible sample in the annulus: the last visible one
  /// A non-finite input (robot, goal, from_time, or a control point of the spline, which a
  /// diverged refinement can leave in place): no sample is looked at and the point is NaN,
  /// so the caller's subgoal check takes its fallback (ST-WP's GuardSubgoal names it).
  kInvalidInput,
};
/// The names of SubgoalReason's values: ToString and FromName read only this table.
inline constexpr EnumName<SubgoalReason> kSubgoalReasonNames[] = {
    {SubgoalReason::kGoal, "goal"},
    {SubgoalReason::kAnnulus, "annulus"},
    {SubgoalReason::kLastSample, "last_sample"},
    {SubgoalReason::kVisible, "last_visible"},
    {SubgoalReason::kInvalidInput, "invalid_input"},
};
inline const char* ToString(SubgoalReason value) { return NameOf(kSubgoalReasonNames, value); }

struct Subgoal {
  Vec2 point = Vec2::Zero();
  double time = 0.0;  ///< spline time of the sample (0 for the goal)
  SubgoalReason reason = SubgoalReason::kLastSample;
  std::string message;  ///< empty when ok(), else which input was unusable

  /// A subgoal was selected (any reason but kInvalidInput, whose point is NaN).
  bool ok() const { return reason != SubgoalReason::kInvalidInput; }
};

class SubgoalSelector {
 public:
  /// Throws InputError for invalid options.
  explicit SubgoalSelector(const SubgoalOptions& options = SubgoalOptions());
  /// `spline` must be non-empty. Samples before `from_time` (the part of the trajectory
  /// already behind the robot, e.g. the time since it was planned) are not considered,
  /// except that the last sample is always a candidate.
  /// With a map (and require_line_of_sight), hidden samples are skipped as described above.
  /// A non-finite input gives SubgoalReason::kInvalidInput (never a hang or an exception).
  Subgoal Select(const UniformBspline& spline, const Vec2& robot, const Vec2& goal,
                 double from_time = 0.0, const StaticMap* map = nullptr) const;
  const SubgoalOptions& options() const { return options_; }

 private:
  SubgoalOptions options_;
};

}  // namespace stwp
