#include "stwp/waypoints/waypoint_generators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/core/budget.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/global/polyline.hpp"

namespace stwp {
namespace {

std::string PointText(const Vec2& p) {
  return "(" + FormatNumber(std::round(p.x() * 100.0) / 100.0) + ", " +
         FormatNumber(std::round(p.y() * 100.0) / 100.0) + ")";
}

// Fills subgoal_changed against the previous subgoal and remembers the new one.
void MarkChange(WaypointReport* report, bool* has_previous, Vec2* previous) {
  report->subgoal_changed = !*has_previous || (report->subgoal - *previous).norm() > 1e-9;
  *has_previous = true;
  *previous = report->subgoal;
}

}  // namespace

GlobalPlannerOptions DefaultBaselinePlannerOptions() {
  GlobalPlannerOptions o;
  o.search.start_policy = EndpointPolicy::kNearestFree;
  o.search.goal_policy = EndpointPolicy::kNearestFree;
  return o;
}

// --------------------------------------------------------------------------------------------
// SUB-WP

bool SubsamplingWaypointsOptions::IsValid(std::string* error) const {
  if (!NestedValid(planner, "SubsamplingWaypointsOptions", "planner", error) ||
      !NestedValid(layer, "SubsamplingWaypointsOptions", "layer", error)) {
    return false;
  }
  const PrefixedFail fail(error, "SubsamplingWaypointsOptions::");
  if (!IsPositive(spacing)) return fail("spacing", spacing, "> 0");
  if (!IsPositive(reach_radius)) return fail("reach_radius", reach_radius, "> 0");
  if (!IsNonNegative(goal_radius)) return fail("goal_radius", goal_radius, ">= 0");
  if (!IsPositive(planning_budget_s)) {
    return fail("planning_budget_s", planning_budget_s, "> 0");
  }
  if (planning_max_expansions <= 0) {
    return fail("planning_max_expansions", static_cast<double>(planning_max_expansions), "> 0");
  }
  return true;
}

SubsamplingWaypoints::SubsamplingWaypoints(const SubsamplingWaypointsOptions& options,
                                           const RobotParams& robot)
    : options_(ValidateOrThrow(options, "<input>", "SubsamplingWaypointsOptions", "invalid")),
      planner_(options_.planner, options_.layer, robot) {}

std::string SubsamplingWaypoints::Replan(const Vec2& from, double time) {
  std::string note;
  plan_ = planner_.Plan(from, goal_, Vec2::Zero(),
                        Budget(options_.planning_budget_s, options_.planning_max_expansions),
                        &note, &pending_caps_, &faults_, time);
  if (!plan_.ok()) {
    pending_fallbacks_.push_back(
        {"global_goal_only", "global plan failed (" + plan_.message + "): the goal is the only "
                             "waypoint until the next replan"});
  }
  waypoints_.clear();
  if (plan_.ok()) {
    // Every `spacing` metres along the path, then the goal; the start itself is not one.
    std::vector<Vec2> samples = ResamplePolyline(plan_.path, options_.spacing);
    for (std::size_t i = 1; i + 1 < samples.size(); ++i) waypoints_.push_back(samples[i]);
  }
  waypoints_.push_back(goal_);
  current_ = 0;
  return note;
}

void SubsamplingWaypoints::Reset(std::shared_ptr<const StaticMap> map, const Vec2& start,
                                 const Vec2& goal) {
  planner_.Reset(map);
  goal_ = goal;
  pending_caps_ = 0;
  pending_reason_.clear();
  pending_time_s_ = 0.0;
  pending_fallbacks_.clear();
  Replan(start, 0.0);
  reset_planning_time_s_ = plan_.total_time_s;
  has_episode_ = true;
  planned_in_reset_ = true;
  has_previous_ = false;
}

std::string SubsamplingWaypoints::OnNoProgress(const WaypointQuery& query) {
  if (!has_episode_) return "none: no episode";
  const std::string note = Replan(query.robot.position, query.time);
  pending_time_s_ += plan_.total_time_s;
  std::string reaction = "global replan from " + PointText(query.robot.position) + ": " +
                         (plan_.ok() ? FormatNumber(std::round(plan_.length * 10.0) / 10.0) + " m"
                                     : "failed (" + plan_.message + ")");
  if (!note.empty()) reaction += "; " + note;
  pending_reason_ = "no progress: " + reaction;
  return reaction;
}

WaypointReport SubsamplingWaypoints::Update(const WaypointQuery& query) {
  Stopwatch watch;
  WaypointReport report;
  if (!has_episode_) {
    report.subgoal = query.robot.position;
    report.planning_failed = true;
    report.reason = "no episode: Reset was not called";
    report.planning_time_s = watch.Seconds();
    return report;
  }
  std::vector<std::string> reasons;
  if (planned_in_reset_) {
    report.global_replanned = true;
    report.global_time_s = reset_planning_time_s_;
    reasons.push_back(plan_.ok() ? "initial global plan (" + FormatNumber(plan_.length) + " m, " +
                                       std::to_string(waypoints_.size()) + " waypoints)"
                                 : "initial global plan failed: " + plan_.message);
    planned_in_reset_ = false;
  }
  const Vec2& robot = query.robot.position;
  if (!pending_reason_.empty()) {
    report.global_replanned = true;
    report.global_time_s += pending_time_s_;
    reasons.push_back(pending_reason_);
    pending_reason_.clear();
    pending_time_s_ = 0.0;
  }
  if (planner_.Observe(query)) {
    // Replan when the layer now blocks the plan, or when the plan went round parked
    // obstacles (one may have left), or when there is no plan.
    const bool detoured = planner_.map() != planner_.base();
    if (planner_.layer().Blocks(plan_.path, robot) || detoured || !plan_.ok()) {
      const std::string note = Replan(robot, query.time);
      report.global_replanned = true;
      report.global_time_s += plan_.total_time_s;
      reasons.push_back("obstacle layer changed (" + planner_.layer().Describe() +
                        "): replanned" + (note.empty() ? "" : "; " + note));
    }
  }
  report.wall_clock_caps = pending_caps_;
  pending_caps_ = 0;
  report.planning_failed = !plan_.ok();
  const int last = static_cast<int>(waypoints_.size()) - 1;
  if ((robot - goal_).norm() <= options_.goal_radius) {
    if (current_ != last) reasons.push_back("within goal_radius of the goal");
    current_ = last;
  }
  while (current_ < last && (robot - waypoints_[current_]).norm() <= options_.reach_radius) {
    ++current_;
    reasons.push_back("reached waypoint, advanced to " + std::to_string(current_ + 1) + "/" +
                      std::to_string(last + 1));
  }
  report.fallbacks = std::move(pending_fallbacks_);
  pending_fallbacks_.clear();
  report.subgoal = GuardSubgoal(*planner_.base(), waypoints_[current_], goal_,
                                has_previous_ ? &previous_subgoal_ : nullptr, robot,
                                "waypoint " + std::to_string(current_ + 1) + "/" +
                                    std::to_string(last + 1),
                                &report);
  report.subgoal_is_goal = report.subgoal == goal_;
  MarkChange(&report, &has_previous_, &previous_subgoal_);
  for (std::size_t i = 0; i < reasons.size(); ++i) {
    report.reason += (i > 0 ? "; " : "") + reasons[i];
  }
  if (report.subgoal_changed && report.reason.empty()) report.reason = "subgoal set";
  report.planned_path = plan_.path;
  report.planning_time_s = watch.Seconds() + report.global_time_s;
  return report;
}

// --------------------------------------------------------------------------------------------
// SH-WP

bool SpatialHorizonWaypointsOptions::IsValid(std::string* error) const {
  if (!NestedValid(planner, "SpatialHorizonWaypointsOptions", "planner", error) ||
      !NestedValid(layer, "SpatialHorizonWaypointsOptions", "layer", error)) {
    return false;
  }
  const PrefixedFail fail(error, "SpatialHorizonWaypointsOptions::");
  if (!IsPositive(tolerance)) return fail("tolerance", tolerance, "> 0");
  if (!(std::isfinite(horizon) && horizon > tolerance)) {
    return fail("horizon", horizon, "> tolerance");
  }
  if (!IsNonNegative(goal_radius)) return fail("goal_radius", goal_radius, ">= 0");
  if (!IsNonNegative(min_replan_interval)) {
    return fail("min_replan_interval", min_replan_interval, ">= 0");
  }
  if (!IsNonNegative(line_of_sight_margin)) {
    return fail("line_of_sight_margin", line_of_sight_margin, ">= 0");
  }
  if (!IsPositive(progress_window)) {
    return fail("progress_window", progress_window, "> 0");
  }
  if (!IsPositive(planning_budget_s)) {
    return fail("planning_budget_s", planning_budget_s, "> 0");
  }
  if (planning_max_expansions <= 0) {
    return fail("planning_max_expansions", static_cast<double>(planning_max_expansions), "> 0");
  }
  return true;
}

SpatialHorizonWaypoints::SpatialHorizonWaypoints(const SpatialHorizonWaypointsOptions& options,
                                                 const RobotParams& robot)
    : options_(ValidateOrThrow(options, "<input>", "SpatialHorizonWaypointsOptions", "invalid")),
      planner_(options_.planner, options_.layer, robot) {}

std::string SpatialHorizonWaypoints::Replan(const Vec2& from, const Vec2& velocity, double time) {
  std::string note;
  plan_ = planner_.Plan(from, goal_, velocity,
                        Budget(options_.planning_budget_s, options_.planning_max_expansions),
                        &note, &caps_, &faults_, std::isfinite(time) ? time : 0.0);
  map_ = planner_.map();
  progress_ = 0;
  last_replan_time_ = time;
  ++replans_;
  return note;
}

std::string SpatialHorizonWaypoints::OnNoProgress(const WaypointQuery& query) {
  if (!has_episode_) return "none: no episode";
  const std::string note = Replan(query.robot.position, Vec2::Zero(), query.time);
  pending_time_s_ += plan_.total_time_s;
  pending_caps_ += caps_;
  caps_ = 0;
  std::string reaction = "global replan from " + PointText(query.robot.position) + ": " +
                         (plan_.ok() ? FormatNumber(std::round(plan_.length * 10.0) / 10.0) + " m"
                                     : "failed (" + plan_.message + ")");
  if (!note.empty()) reaction += "; " + note;
  pending_reason_ = "no progress: " + reaction;
  return reaction;
}

void SpatialHorizonWaypoints::Reset(std::shared_ptr<const StaticMap> map, const Vec2& start,
                                    const Vec2& goal) {
  planner_.Reset(map);
  pending_reason_.clear();
  pending_time_s_ = 0.0;
  pending_caps_ = 0;
  caps_ = 0;
  goal_ = goal;
  replans_ = 0;
  last_replan_time_ = -std::numeric_limits<double>::infinity();
  Replan(start, Vec2::Zero(), last_replan_time_);
  replans_ = 0;  // the initial plan is not a replan
  pending_caps_ = caps_;
  caps_ = 0;
  reset_planning_time_s_ = plan_.total_time_s;
  has_episode_ = true;
  pending_reset_plan_ = true;
  has_previous_ = false;
}

SpatialHorizonWaypoints::Pick SpatialHorizonWaypoints::FindSubgoal(const Vec2& robot, int* index) {
  *index = -1;
  const std::vector<Vec2>& path = plan_.path;
  if (path.empty()) return Pick::kNone;
  const int n = static_cast<int>(path.size());
  int first = 0;
  if (options_.forward_only) {
    // Progress point: nearest path point within the forward window.
    const int window = std::max(
        1, static_cast<int>(std::ceil(options_.progress_window / options_.planner.path_spacing)));
    const int end = std::min(n, progress_ + window + 1);
    int best = progress_;
    double best_d = std::numeric_limits<double>::infinity();
    for (int i = progress_; i < end; ++i) {
      const double d = (path[i] - robot).norm();
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    progress_ = best;
    first = progress_;
  }
  const double lo = options_.horizon - options_.tolerance;
  const double hi = options_.horizon + options_.tolerance;
  auto in_annulus = [&](int i) {
    const double d = (path[i] - robot).norm();
    return d > lo && d < hi;
  };
  // The reference rule: the furthest path point (ahead) in the annulus.
  int furthest = -1;
  for (int i = n - 1; i >= first; --i) {
    if (in_annulus(i)) {
      furthest = i;
      break;
    }
  }
  if (furthest < 0) return Pick::kNone;
  if (!options_.require_line_of_sight) {
    *index = furthest;
    return Pick::kAnnulus;
  }
  // The visible prefix of the path ahead, up to the reference pick: visible for the robot's disc
  // (plus the margin), or for a disc as large as the robot's own clearance when smaller.
  const double clearance =
      map_->SightClearance(robot, map_->robot_radius + options_.line_of_sight_margin);
  int best = -1, last_visible = -1;
  for (int i = first; i <= furthest; ++i) {
    if (!map_->SweepClear(robot, path[i], clearance)) break;
    last_visible = i;
    if (in_annulus(i)) best = i;
  }
  if (best >= 0) {
    *index = best;
    return Pick::kAnnulus;
  }
  // At a corner, or not even the progress point is visible: stay on the path.
  *index = last_visible >= 0 ? last_visible : first;
  return Pick::kVisibleFallback;
}

WaypointReport SpatialHorizonWaypoints::Update(const WaypointQuery& query) {
  Stopwatch watch;
  WaypointReport report;
  if (!has_episode_) {
    report.subgoal = query.robot.position;
    report.planning_failed = true;
    report.reason = "no episode: Reset was not called";
    report.planning_time_s = watch.Seconds();
    return report;
  }
  std::vector<std::string> reasons;
  double reset_time_reported = 0.0;
  if (pending_reset_plan_) {
    report.global_replanned = true;
    report.global_time_s = reset_planning_time_s_;
    reset_time_reported = reset_planning_time_s_;
    reasons.push_back(plan_.ok() ? "initial global plan (" + FormatNumber(plan_.length) + " m)"
                                 : "initial global plan failed: " + plan_.message);
    pending_reset_plan_ = false;
    last_replan_time_ = query.time;
  }
  const Vec2& robot = query.robot.position;
  if (!pending_reason_.empty()) {
    report.global_replanned = true;
    report.global_time_s += pending_time_s_;
    reset_time_reported += pending_time_s_;
    reasons.push_back(pending_reason_);
    pending_reason_.clear();
    pending_time_s_ = 0.0;
  }
  if (planner_.Observe(query)) {
    const bool detoured = map_ != planner_.base();  // see SUB-WP
    if (planner_.layer().Blocks(plan_.path, robot) || detoured || !plan_.ok()) {
      const std::string note = Replan(robot, Vec2::Zero(), query.time);
      report.global_replanned = true;
      report.global_time_s += plan_.total_time_s;
      reasons.push_back("obstacle layer changed (" + planner_.layer().Describe() +
                        "): replanned" + (note.empty() ? "" : "; " + note));
    }
  }
  if ((robot - goal_).norm() <= options_.goal_radius) {
    report.subgoal = goal_;
    report.subgoal_is_goal = true;
    report.planning_failed = false;
    MarkChange(&report, &has_previous_, &previous_subgoal_);
    if (report.subgoal_changed) reasons.push_back("within goal_radius of the goal");
  } else {
    int index = -1;
    Pick pick = FindSubgoal(robot, &index);
    if (pick == Pick::kNone && query.time - last_replan_time_ >= options_.min_replan_interval) {
      reasons.push_back("no path point in (" + FormatNumber(options_.horizon - options_.tolerance) +
                        ", " + FormatNumber(options_.horizon + options_.tolerance) +
                        ") m of the robot: replanned from " + PointText(robot));
      Replan(robot, Vec2::Zero(), query.time);
      report.global_replanned = true;
      report.global_time_s += plan_.total_time_s;
      if (!plan_.ok()) reasons.push_back("replan failed: " + plan_.message);
      pick = FindSubgoal(robot, &index);
    }
    if (pick != Pick::kNone) {
      if (!plan_.ok()) {
        report.fallbacks.push_back(
            {"partial_global_path", "subgoal on a global path that is not ok: " + plan_.message});
      }
      report.subgoal = GuardSubgoal(*planner_.base(), plan_.path[index], goal_,
                                    has_previous_ ? &previous_subgoal_ : nullptr, robot,
                                    "global path point " + std::to_string(index), &report);
      report.subgoal_is_goal = report.subgoal == plan_.path[index] &&
                               index == static_cast<int>(plan_.path.size()) - 1 &&
                               (plan_.path.back() - goal_).norm() < 1e-6;
      report.planning_failed = !plan_.ok();
      MarkChange(&report, &has_previous_, &previous_subgoal_);
      if (report.subgoal_changed) {
        reasons.push_back(std::string(pick == Pick::kAnnulus
                                          ? "furthest visible path point in the horizon annulus: "
                                          : "no visible path point in the annulus (corner); "
                                            "last visible point ahead: ") +
                          std::to_string(index) + "/" + std::to_string(plan_.path.size()));
      }
    } else {
      // Nothing qualifies (and no replan allowed yet, or the replan did not help): keep the
      // previous subgoal, or head for the goal.
      report.subgoal = has_previous_ ? previous_subgoal_ : goal_;
      report.subgoal_is_goal = (report.subgoal - goal_).norm() < 1e-9;
      report.planning_failed = true;
      report.fallbacks.push_back(
          {report.subgoal_is_goal ? "goal" : "previous_subgoal",
           "no path point ahead in the horizon annulus (" +
               (plan_.HasPath() ? std::to_string(plan_.path.size()) + " path points"
                                : "no global path: " + plan_.message) +
               ")"});
      MarkChange(&report, &has_previous_, &previous_subgoal_);
      reasons.push_back("no path point qualifies; kept " +
                        std::string(report.subgoal_is_goal ? "the goal" : "the previous subgoal"));
    }
  }
  for (std::size_t i = 0; i < reasons.size(); ++i) {
    report.reason += (i > 0 ? "; " : "") + reasons[i];
  }
  report.planned_path = plan_.path;
  report.wall_clock_caps = pending_caps_ + caps_;
  pending_caps_ = 0;
  caps_ = 0;
  // Wall time of this call, plus the plans made in Reset / OnNoProgress reported here.
  report.planning_time_s = watch.Seconds() + reset_time_reported;
  return report;
}

// --------------------------------------------------------------------------------------------
// goal-only

void GoalOnly::Reset(std::shared_ptr<const StaticMap> map, const Vec2& start, const Vec2& goal) {
  (void)map;
  (void)start;
  goal_ = goal;
  first_ = true;
}

WaypointReport GoalOnly::Update(const WaypointQuery& query) {
  (void)query;
  WaypointReport report;
  report.subgoal = goal_;
  report.subgoal_is_goal = true;
  report.subgoal_changed = first_;
  if (first_) report.reason = "the final goal";
  first_ = false;
  return report;
}

}  // namespace stwp
