#include "stwp/waypoints/st_wp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/backend/initial_path.hpp"
#include "stwp/backend/trajectory_check.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/waypoints/obstacle_layer.hpp"
#include "stwp/waypoints/waypoint_generators.hpp"

namespace stwp {

using backend::CeresRefiner;
using backend::CheckTrajectory;
using backend::IpoptRefiner;
using backend::RefineOptions;
using backend::RefineProblem;
using backend::RefineResult;
using backend::RefineStatus;
using backend::RestToRestLine;
using backend::SplineFromTimedPath;
using backend::TrajectoryCheck;
using backend::TrajectoryCheckOptions;


bool StwpBackendFromString(const std::string& name, StwpBackend* backend) {
  return FromName(name, kStwpBackendNames, backend);
}

SpatioTemporalWaypointsOptions::SpatioTemporalWaypointsOptions()
    : global(DefaultBaselinePlannerOptions()) {
  // The mid planner runs again within replan_interval: a refinement that needs more than a
  // couple of weight doublings or rebounds is better replaced by the next cycle.
  for (RefineOptions* r : {&ceres.refine, &ipopt.refine}) {
    r->max_weight_doublings = 2;
    r->max_rebounds = 5;
  }
  // The trajectory is timed against the obstacles' predictions: a subgoal at most 3 s ahead
  // on it keeps the local planner in step with that timing (the reference rule takes the
  // furthest sample 2-4 m away; docs/waypoints.md has both measured).
  subgoal.max_lead_time = 3.0;
}

bool SpatioTemporalWaypointsOptions::IsValid(std::string* error) const {
  const std::string p = "SpatioTemporalWaypointsOptions::";
  const char* self = "SpatioTemporalWaypointsOptions";
  if (!NestedValid(global, self, "global", error) ||
      !NestedValid(landmarks, self, "landmarks", error) ||
      !NestedValid(frontend, self, "frontend", error) ||
      !NestedValid(subgoal, self, "subgoal", error) || !NestedValid(layer, self, "layer", error)) {
    return false;
  }
  if (backend == StwpBackend::kCeres && !NestedValid(ceres, self, "ceres", error)) return false;
  if (backend == StwpBackend::kIpopt && !NestedValid(ipopt, self, "ipopt", error)) return false;
  return Positive(control_point_distance, p + "control_point_distance", error) &&
         Positive(clearance, p + "clearance", error) &&
         Positive(replan_interval, p + "replan_interval", error) &&
         Positive(landmark_reach_radius, p + "landmark_reach_radius", error) &&
         AtLeast(max_mid_failures, 1, p + "max_mid_failures", error) &&
         NonNegative(min_global_replan_interval, p + "min_global_replan_interval", error) &&
         NonNegative(keep_trajectory_s, p + "keep_trajectory_s", error) &&
         NonNegative(hold_distance, p + "hold_distance", error) &&
         Positive(global_budget_s, p + "global_budget_s", error) &&
         (global_max_expansions >= 1 ||
          Fail(error, p + "global_max_expansions", std::to_string(global_max_expansions),
                         ">= 1")) &&
         Positive(frontend_budget_s, p + "frontend_budget_s", error) &&
         Positive(backend_budget_s, p + "backend_budget_s", error) &&
         (backend_max_iterations >= 1 ||
          Fail(error, p + "backend_max_iterations",
                         std::to_string(backend_max_iterations), ">= 1"));
}

bool SpatioTemporalWaypointsOptions::IsValidFor(const RobotParams& robot,
                                                std::string* error) const {
  return IsValid(error) && frontend.IsValidFor(robot, error);
}

namespace {

std::vector<Vec2> SampleSpline(const UniformBspline& spline, double from, double dt) {
  std::vector<Vec2> out;
  if (spline.empty()) return out;
  for (double t = std::max(0.0, from); t < spline.duration(); t += dt) {
    out.push_back(spline.Evaluate(t));
  }
  out.push_back(spline.Evaluate(spline.duration()));
  return out;
}

// A copy of `spline` whose control points are all NaN (the injected kBackendNan fault).
UniformBspline NanCopy(const UniformBspline& spline) {
  UniformBspline out = spline;
  out.mutable_control_points().setConstant(std::numeric_limits<double>::quiet_NaN());
  return out;
}

SubgoalSelector MakeSelector(const SpatioTemporalWaypointsOptions& options,
                             const RobotParams& robot) {
  std::string error;
  if (!options.IsValidFor(robot, &error)) {
    throw InputError("<options>", "SpatioTemporalWaypointsOptions", "", error);
  }
  return SubgoalSelector(options.subgoal);
}

}  // namespace

bool FiniteSpline(const UniformBspline& spline) {
  return !spline.empty() && spline.control_points().allFinite();
}

SpatioTemporalWaypoints::SpatioTemporalWaypoints(const SpatioTemporalWaypointsOptions& options,
                                                 const RobotParams& robot)
    : options_(options), robot_(robot), selector_(MakeSelector(options, robot)) {
  if (options_.backend == StwpBackend::kCeres) {
    refiner_ = std::make_unique<CeresRefiner>(options_.ceres);
  } else if (options_.backend == StwpBackend::kIpopt) {
    refiner_ = std::make_unique<IpoptRefiner>(options_.ipopt);
  }
}

SpatioTemporalWaypoints::~SpatioTemporalWaypoints() = default;

void SpatioTemporalWaypoints::Reset(std::shared_ptr<const StaticMap> map, const Vec2& start,
                                    const Vec2& goal) {
  if (map == nullptr) throw InputError("<input>", "map", "null", "ST-WP needs a static map");
  map_ = std::move(map);
  if (planner_ == nullptr) {
    planner_ = std::make_unique<LayeredGlobalPlanner>(options_.global, options_.layer, robot_);
  }
  planner_->Reset(map_);
  caps_ = 0;
  pending_reason_.clear();
  fallbacks_.clear();
  goal_ = goal;
  has_episode_ = true;
  global_replans_ = 0;
  mid_failures_ = 0;
  has_trajectory_ = false;
  trajectory_ = UniformBspline();
  trajectory_time_ = -1e300;
  last_mid_time_ = -1e300;
  last_global_time_ = -1e300;
  mid_ = MidPlanReport();
  refine_ = RefineResult();
  frontend_ = FrontendResult();
  has_previous_subgoal_ = false;
  const Stopwatch watch;
  PlanGlobal(start, Vec2::Zero(), 0.0);
  pending_global_time_s_ = watch.Seconds();
  report_global_ = true;
}

void SpatioTemporalWaypoints::PlanGlobal(const Vec2& from, const Vec2& velocity, double time) {
  plan_ = planner_->Plan(from, goal_, velocity,
                         Budget(options_.global_budget_s, options_.global_max_expansions),
                         nullptr, &caps_, &faults_, time);
  if (plan_.HasPath() && !plan_.trajectory.empty()) {
    landmarks_ = ComputeLandmarks(plan_.trajectory, goal_, options_.landmarks);
    if (!plan_.ok()) {
      fallbacks_.push_back({"partial_global_path",
                            "landmarks on a global plan that is not ok: " + plan_.message});
    }
  } else {
    fallbacks_.push_back({"global_goal_only", "global plan failed (" + plan_.message +
                                                  "): the goal is the only mid target"});
    Landmark goal;
    goal.position = goal_;
    goal.reason = LandmarkReason::kGoal;
    landmarks_.assign(1, goal);
  }
  current_ = 0;
  last_global_time_ = time;
}

bool SpatioTemporalWaypoints::PlanMid(const WaypointQuery& query, const Vec2& target) {
  const RobotState& robot = query.robot;
  mid_ = MidPlanReport();
  mid_.ran = true;
  mid_.target = target;
  const double ts = knot_span();

  // Front-end: a timed path through the predicted crowd towards the mid target.
  const Stopwatch front_watch;
  UniformBspline initial;
  std::vector<Vec2> points;
  std::vector<double> times;
  std::string reason;
  if (options_.use_frontend) {
    FrontendQuery fq;
    fq.robot = robot;
    fq.target = target;
    fq.obstacles = query.obstacles;
    fq.map = map_.get();
    // Injected faults (test-only): a budget of 0 expansions, or no path at all.
    const bool starved = faults_.Active(FaultKind::kFrontendBudget, query.time);
    const Budget budget(options_.frontend_budget_s,
                        starved ? 0 : std::numeric_limits<std::int64_t>::max());
    if (faults_.Active(FaultKind::kFrontendNoPath, query.time)) {
      frontend_ = FrontendResult();
      frontend_.status = FrontendStatus::kNoPath;
      frontend_.message = "injected fault frontend_no_path";
    } else {
      frontend_ = PlanFrontend(fq, robot_, options_.frontend, budget);
      if (starved) frontend_.message = "injected fault frontend_budget: " + frontend_.message;
    }
    CountWallClockCap(budget, &caps_);
    mid_.frontend_status = frontend_.status;
    if (frontend_.ok()) {
      for (const TimedPoint& tp : frontend_.path) {
        points.push_back(tp.p);
        times.push_back(tp.t);
      }
      mid_.frontend_points = static_cast<int>(points.size());
      try {
        initial = SplineFromTimedPath(points, times, ts, robot.velocity, Vec2::Zero());
      } catch (const InputError&) {
        initial = UniformBspline();
      }
    }
    if (initial.empty()) {
      reason = std::string("front-end ") + ToString(frontend_.status) + ", straight line used";
      fallbacks_.push_back({"frontend_straight_line", std::string("front-end ") +
                                                          ToString(frontend_.status) + ": " +
                                                          frontend_.message});
      points.clear();
      times.clear();
    }
  }
  if (initial.empty()) {
    // Straight line to the target, clipped to the sensing range.
    Vec2 end = target;
    const Vec2 d = end - robot.position;
    const double range = robot_.sensing_range;
    if (d.norm() > range) end = robot.position + d * (range / d.norm());
    if ((end - robot.position).norm() < 0.05) end = robot.position + Vec2(0.05, 0.0);
    initial = RestToRestLine(robot.position, end, ts, robot_.v_max);
  }
  mid_.frontend_time_s = front_watch.Seconds();

  // Back-end: refinement against the walls and the predicted obstacles.
  const Stopwatch back_watch;
  RefineProblem problem;
  problem.map = map_;
  problem.initial = initial;
  problem.obstacles = query.obstacles;
  problem.limits = {robot_.v_max, robot_.a_max};
  problem.clearance = options_.clearance;
  for (size_t i = 0; i < points.size(); ++i) {
    if (times[i] > initial.duration()) break;
    problem.reference_points.push_back(points[i]);
    problem.reference_times.push_back(times[i]);
  }
  bool ok = false;
  UniformBspline result;
  const auto add_reason = [&reason](const std::string& text) {
    reason += (reason.empty() ? "" : "; ") + text;
  };
  const bool injected_failure = faults_.Active(FaultKind::kBackendFailure, query.time);
  if (injected_failure) {
    // Injected fault (test-only): the back-end fails without returning a trajectory.
    refine_ = RefineResult();
    refine_.status = RefineStatus::kFailed;
    refine_.fallback_reason = "injected fault backend_failure";
    mid_.refine_status = refine_.status;
    add_reason("back-end failed: " + refine_.fallback_reason);
  } else if (refiner_ == nullptr) {
    // Ablation without a back-end: the initial spline, checked only for the report.
    result = initial;
    const TrajectoryCheck check = CheckTrajectory(initial, problem, TrajectoryCheckOptions());
    ok = check.collision_free();
    if (!ok) add_reason("unrefined path: " + check.Describe());
  } else {
    const Budget budget(options_.backend_budget_s, options_.backend_max_iterations);
    refine_ = refiner_->Refine(problem, budget);
    CountWallClockCap(budget, &caps_);
    mid_.refine_status = refine_.status;
    mid_.refine_iterations = refine_.iterations;
    if (refine_.ok()) {
      result = refine_.spline;
      ok = true;
      if (refine_.status != RefineStatus::kSuccess) {
        add_reason("back-end fallback: " + refine_.fallback_reason);
        fallbacks_.push_back({refine_.status == RefineStatus::kFallbackInitial ? "backend_initial"
                                                                               : "backend_quintic",
                              refine_.fallback_reason});
      }
    } else {
      add_reason("back-end failed: " + refine_.fallback_reason);
    }
  }
  if (ok && faults_.Active(FaultKind::kBackendNan, query.time)) {
    result = NanCopy(result);  // injected fault (test-only): "success" with NaN control points
  }
  if (ok && !FiniteSpline(result)) {
    // Whatever the back-end says, a trajectory with non-finite control points is not used.
    ok = false;
    add_reason("back-end returned non-finite control points");
    fallbacks_.push_back({"backend_non_finite", "the back-end reported " +
                                                    std::string(ToString(mid_.refine_status)) +
                                                    " with non-finite control points"});
  }
  mid_.backend_time_s = back_watch.Seconds();

  if (ok) {
    trajectory_ = std::move(result);
    trajectory_time_ = query.time;
    has_trajectory_ = true;
  } else if (has_trajectory_ && query.time - trajectory_time_ <= options_.keep_trajectory_s) {
    reason += "; previous trajectory kept";
    fallbacks_.push_back({"previous_trajectory",
                          "mid plan failed; the trajectory of t = " +
                              FormatNumber(std::round(trajectory_time_ * 100.0) / 100.0) +
                              " s is kept"});
  } else {
    // Nothing checked to keep: the initial path, when it passes the dense check against the
    // walls (the front-end planned it around the obstacles it knows); else no trajectory,
    // and the subgoal is the mid target (Update).
    const TrajectoryCheck check = CheckTrajectory(initial, problem, TrajectoryCheckOptions());
    if (FiniteSpline(initial) && check.wall_free) {
      trajectory_ = initial;
      trajectory_time_ = query.time;
      has_trajectory_ = true;
      reason += "; initial path used";
      fallbacks_.push_back({"initial_path", "mid plan failed; the initial path passed the wall "
                                            "check"});
    } else {
      trajectory_ = UniformBspline();
      has_trajectory_ = false;
      reason += "; initial path rejected (" + check.Describe() + ")";
      fallbacks_.push_back({"no_trajectory", "mid plan failed and the initial path hits a wall: " +
                                                 check.Describe()});
    }
  }
  mid_.checked_trajectory = ok;
  mid_.reason = reason;
  last_mid_time_ = query.time;
  mid_failures_ = ok ? 0 : mid_failures_ + 1;
  return ok;
}

WaypointReport SpatioTemporalWaypoints::Update(const WaypointQuery& query) {
  if (!has_episode_) throw InputError("<input>", "ST-WP", "", "Update() before Reset()");
  const Stopwatch watch;
  WaypointReport report;
  const Vec2 robot = query.robot.position;
  std::string reason;
  if (report_global_) {
    report.global_replanned = true;
    report.global_time_s = pending_global_time_s_;
    reason = "initial global plan";
    report_global_ = false;
  }
  if (!pending_reason_.empty()) {
    report.global_replanned = true;
    reason += (reason.empty() ? "" : "; ") + pending_reason_;
    pending_reason_.clear();
  }
  if (planner_->Observe(query)) {
    // The layer changed: replan when it blocks the plan, when the plan went round parked
    // obstacles (one may have left), or when there is no plan.
    const bool detoured = planner_->map() != planner_->base();
    if (planner_->layer().Blocks(plan_.path, robot) || detoured || !plan_.ok()) {
      const Stopwatch global_watch;
      PlanGlobal(robot, query.robot.velocity, query.time);
      ++global_replans_;
      report.global_replanned = true;
      report.global_time_s += global_watch.Seconds();
      reason += (reason.empty() ? "" : "; ") +
                ("obstacle layer changed (" + planner_->layer().Describe() + "): global replan");
      mid_failures_ = 0;
      last_mid_time_ = -1e300;  // plan the mid term towards the new landmarks now
    }
  }

  // Mid target: advance when it is reached, or passed (the robot is nearer the next
  // landmark than this one is and sees it).
  bool advanced = false;
  const int last = static_cast<int>(landmarks_.size()) - 1;
  while (current_ < last) {
    const Vec2& here = landmarks_[current_].position;
    const Vec2& next = landmarks_[current_ + 1].position;
    const bool reached = (robot - here).norm() < options_.landmark_reach_radius;
    const bool passed =
        (robot - next).norm() < (here - next).norm() &&
        map_->SweepClear(robot, next, map_->robot_radius);
    if (!reached && !passed) break;
    ++current_;
    advanced = true;
  }
  const Vec2 target = landmarks_[current_].position;
  const bool goal_near = (robot - goal_).norm() <= options_.subgoal.goal_radius;
  const bool due = query.time - last_mid_time_ >= options_.replan_interval - 1e-9;
  const bool near_target = (robot - target).norm() < options_.landmark_reach_radius;
  if (!goal_near && (!has_trajectory_ || advanced || due || near_target)) {
    const bool had_trajectory = has_trajectory_;
    const bool ok = PlanMid(query, target);
    report.mid_replanned = true;
    report.planning_failed = !ok;
    report.frontend_time_s = mid_.frontend_time_s;
    report.backend_time_s = mid_.backend_time_s;
    const std::string why = !had_trajectory ? "no trajectory yet"
                            : advanced       ? "mid target advanced"
                            : near_target    ? "near the mid target"
                                             : "replan interval";
    reason += (reason.empty() ? "" : "; ") + ("mid replan (" + why + ")");
    if (!mid_.reason.empty()) reason += ": " + mid_.reason;
    if (!ok && mid_failures_ >= options_.max_mid_failures &&
        query.time - last_global_time_ >= options_.min_global_replan_interval) {
      const Stopwatch global_watch;
      PlanGlobal(robot, query.robot.velocity, query.time);
      ++global_replans_;
      report.global_replanned = true;
      report.global_time_s += global_watch.Seconds();
      reason += "; global replan after " + std::to_string(mid_failures_) + " mid failures";
      mid_failures_ = 0;
    }
  }

  const Stopwatch subgoal_watch;
  Subgoal subgoal;
  if (goal_near || !has_trajectory_) {
    subgoal.point = goal_near ? goal_ : target;
    subgoal.reason = goal_near ? SubgoalReason::kGoal : SubgoalReason::kLastSample;
    if (!goal_near) {
      fallbacks_.push_back({"landmark", "no checked mid-term trajectory: the subgoal is the mid "
                                        "target (landmark " +
                                            std::to_string(current_ + 1) + "/" +
                                            std::to_string(landmarks_.size()) + ")"});
    }
  } else {
    subgoal =
        selector_.Select(trajectory_, robot, goal_, query.time - trajectory_time_, map_.get());
  }
  // The last check: a finite subgoal where the robot fits, or a named fallback.
  const Vec2 checked = GuardSubgoal(
      *map_, subgoal.point, goal_, has_previous_subgoal_ ? &previous_subgoal_ : nullptr, robot,
      std::string("subgoal selection (") + ToString(subgoal.reason) + ")", &report);
  if (checked != subgoal.point) {
    subgoal.point = checked;
    subgoal.reason = SubgoalReason::kLastSample;
  }
  mid_.subgoal_time_s = subgoal_watch.Seconds();
  report.subgoal = subgoal.point;
  report.subgoal_is_goal = subgoal.reason == SubgoalReason::kGoal;
  // The timed plan stays near the robot for the lead time: it waits, so the robot waits.
  report.subgoal_hold = !report.subgoal_is_goal && has_trajectory_ &&
                        (subgoal.reason == SubgoalReason::kLastSample ||
                         subgoal.reason == SubgoalReason::kVisible) &&
                        (subgoal.point - robot).norm() <= options_.hold_distance;
  report.subgoal_changed =
      !has_previous_subgoal_ || (subgoal.point - previous_subgoal_).norm() > 1e-9;
  if (report.subgoal_changed) {
    reason += (reason.empty() ? "" : "; ") +
              ("subgoal: " + std::string(ToString(subgoal.reason)) + " (landmark " +
               std::to_string(current_ + 1) + "/" + std::to_string(landmarks_.size()) + ")");
  }
  previous_subgoal_ = subgoal.point;
  has_previous_subgoal_ = true;
  if (has_trajectory_) {
    report.planned_path = SampleSpline(trajectory_, query.time - trajectory_time_, 0.1);
  }
  report.reason = reason;
  report.fallbacks.insert(report.fallbacks.begin(), fallbacks_.begin(), fallbacks_.end());
  fallbacks_.clear();
  report.wall_clock_caps = caps_;
  caps_ = 0;
  report.planning_time_s = watch.Seconds();
  return report;
}

std::string SpatioTemporalWaypoints::OnNoProgress(const WaypointQuery& query) {
  if (!has_episode_) return "none: no episode";
  PlanGlobal(query.robot.position, query.robot.velocity, query.time);
  ++global_replans_;
  mid_failures_ = 0;
  last_mid_time_ = -1e300;  // the next Update plans the mid term on the new landmarks
  const Vec2& p = query.robot.position;
  std::string reaction = "global replan from (" + FormatNumber(std::round(p.x() * 100) / 100) +
                         ", " + FormatNumber(std::round(p.y() * 100) / 100) + "): " +
                         (plan_.ok() ? FormatNumber(std::round(plan_.length * 10) / 10) + " m, " +
                                           std::to_string(landmarks_.size()) + " landmarks"
                                     : "failed (" + plan_.message + ")");
  if (planner_->map() != planner_->base()) reaction += "; around " + planner_->layer().Describe();
  pending_reason_ = "no progress: " + reaction;
  return reaction;
}

}  // namespace stwp
