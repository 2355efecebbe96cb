#include "stwp/backend/bspline_refiner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "stwp/backend/collision_pairs.hpp"
#include "stwp/backend/trajectory_check.hpp"

namespace stwp::backend {

ConstraintViolation MeasureViolation(const RefineProblem& problem, const RefineOptions& options,
                                     const ActiveConstraints& active, const Eigen::Matrix2Xd& q) {
  ConstraintViolation v;
  const int n = static_cast<int>(q.cols());
  const double ts = problem.initial.ts();
  const ControlLayout layout(n);
  if (options.static_model == StaticCollisionModel::kPairs) {
    for (const CollisionPair& pair : active.pairs) {
      if (!layout.IsFree(pair.control_index)) continue;
      v.pair = std::max(v.pair, problem.clearance - PairGap(pair, q.col(pair.control_index)));
    }
  } else {
    for (int j = layout.first_free; j <= layout.last_free; ++j) {
      const double clearance = problem.map->esdf.Distance(q.col(j)) - problem.map->robot_radius;
      v.pair = std::max(v.pair, problem.clearance - clearance);
    }
  }
  for (const DynamicLink& link : active.dynamic) {
    const SplineSample s = SampleAt(link.sample, n, ts, options.DynamicSamplesPerSpan(ts));
    const std::array<double, 4> b = CubicBasis(s.u);
    Vec2 x = Vec2::Zero();
    for (int k = 0; k < 4; ++k) x += b[k] * Vec2(q.col(s.segment + k));
    const double d = (x - problem.obstacles[link.obstacle_index].PositionAt(s.time)).norm();
    v.dynamic = std::max(v.dynamic, SafeDistance(problem, options, link.obstacle_index) - d);
  }
  for (int i = 0; i + 1 < n; ++i) {
    v.velocity = std::max(v.velocity, (q.col(i + 1) - q.col(i)).norm() / ts - problem.limits.v_max);
  }
  for (int i = 0; i + 2 < n; ++i) {
    v.acceleration =
        std::max(v.acceleration, (q.col(i + 2) - 2.0 * q.col(i + 1) + q.col(i)).norm() / (ts * ts) -
                                     problem.limits.a_max);
  }
  return v;
}

UniformBspline QuinticToTarget(const UniformBspline& initial, const KinematicLimits& limits) {
  const double duration0 = initial.duration();
  const Vec2 p0 = initial.Evaluate(0.0);
  const Vec2 v0 = initial.Velocity(0.0);
  const Vec2 a0 = initial.Acceleration(0.0);
  const Vec2 p1 = initial.Evaluate(duration0);
  const Vec2 h = p1 - p0;
  const double length = h.norm();
  // Rest-to-rest quintic peaks at 1.875 L / T in speed and 5.77 L / T^2 in acceleration.
  const double t_min =
      std::max(1.875 * length / limits.v_max, std::sqrt(5.7735 * length / limits.a_max));
  const double ts0 = initial.ts();
  const double duration = std::max({duration0, t_min, 2.0 * ts0});
  const int segments = std::max(2, static_cast<int>(std::ceil(duration / ts0)));
  const double ts = duration / segments;
  const double T = duration, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  // Quintic with x(0)=p0, x'(0)=v0, x''(0)=a0, x(T)=p1, x'(T)=x''(T)=0.
  const Vec2 c3 = (20.0 * h - 12.0 * v0 * T - 3.0 * a0 * T2) / (2.0 * T3);
  const Vec2 c4 = (-30.0 * h + 16.0 * v0 * T + 3.0 * a0 * T2) / (2.0 * T4);
  const Vec2 c5 = (12.0 * h - 6.0 * v0 * T - a0 * T2) / (2.0 * T5);
  std::vector<Vec2> points;
  points.reserve(segments + 1);
  for (int k = 0; k <= segments; ++k) {
    const double t = k * ts;
    points.push_back(p0 + v0 * t + 0.5 * a0 * t * t + c3 * t * t * t + c4 * t * t * t * t +
                     c5 * t * t * t * t * t);
  }
  return UniformBspline::FitCubic(points, ts, v0, Vec2::Zero(), a0, Vec2::Zero());
}

namespace {

bool IsFailure(SolverStatus s) {
  return s == SolverStatus::kNumericalFailure || s == SolverStatus::kError;
}

}  // namespace

RefineResult BsplineRefiner::Refine(const RefineProblem& problem, const Budget& budget) {
  Stopwatch total;
  RefineResult res;
  res.backend = name();
  res.solver = solver_name();
  std::string error;
  if (!problem.IsValid(&error) || !refine_options_.IsValid(&error) || !SolverOptionsValid(&error)) {
    res.status = RefineStatus::kInvalidInput;
    res.message = error;
    res.total_time_s = total.Seconds();
    return res;
  }
  const RefineOptions& opt = refine_options_;
  const bool use_pairs = opt.static_model == StaticCollisionModel::kPairs;
  const int n = problem.initial.num_control_points();
  const double ts = problem.initial.ts();
  const ControlLayout layout(n);
  Eigen::Matrix2Xd q = problem.initial.control_points();

  ActiveConstraints active;
  CollisionPairBuilder builder(problem.map.get(), opt.pairs, &pair_search_);
  Stopwatch pair_watch;
  if (use_pairs) builder.AddPairs(q, layout, &active.pairs);
  res.pairs_time_s += pair_watch.Seconds();
  AddDynamicLinks(problem, opt, q, opt.dynamic_activation, &active.dynamic);
  res.initial_cost = EvaluateTermCosts(BuildTermList(problem, opt, opt.weights, active, false), q);

  CostWeights weights = opt.weights;
  RefineOptions solve_options = opt;
  SolveReport last;
  std::int64_t iterations_used = 0;
  bool have_check = false;  // `check_of_q` describes the current q
  TrajectoryCheck check_of_q;
  bool stop = false;  // budget out or solver failure: no more solves
  double previous_violation = std::numeric_limits<double>::infinity();
  if (layout.num_free() > 0) {
    for (int attempt = 0; !stop; ++attempt) {
      for (int rebound = 0;; ++rebound) {
        if (budget.Exhausted(iterations_used)) {
          last.status = budget.IterationsExhausted(iterations_used) ? SolverStatus::kIterationLimit
                                                                    : SolverStatus::kTimeLimit;
          last.message = "budget exhausted before the solve";
          stop = true;
          break;
        }
        solve_options.weights = weights;
        const TermList terms = BuildTermList(problem, solve_options, weights, active, true);
        SolveInput input;
        input.problem = &problem;
        input.options = &solve_options;
        input.terms = &terms;
        input.layout = layout;
        input.max_iterations = static_cast<int>(std::min<std::int64_t>(
            max_iterations_per_solve(), budget.max_iterations() - iterations_used));
        input.max_seconds = budget.max_seconds() - budget.ElapsedSeconds();
        Stopwatch sw;
        last = Solve(input, &q);
        res.solve_time_s += sw.Seconds();
        have_check = false;
        ++res.solves;
        iterations_used += last.iterations;
        if (IsFailure(last.status) || last.status == SolverStatus::kTimeLimit ||
            budget.Exhausted(iterations_used)) {
          stop = true;
          break;
        }
        int added = 0;
        pair_watch.Restart();
        if (use_pairs) added += builder.AddPairs(q, layout, &active.pairs);
        res.pairs_time_s += pair_watch.Seconds();
        // New links within the activation distance join the next solve; only those already
        // violated force a restart now.
        int violated = 0;
        AddDynamicLinks(problem, opt, q, opt.dynamic_activation, &active.dynamic, &violated);
        added += violated;
        if (added == 0 || rebound >= opt.max_rebounds) break;
        ++res.rebounds;
      }
      if (stop || attempt >= opt.max_weight_doublings) break;
      const UniformBspline current(q, 3, ts);
      Stopwatch check_watch;
      const TrajectoryCheck check = CheckTrajectory(current, problem, opt.check);
      res.check_time_s += check_watch.Seconds();
      have_check = true;
      check_of_q = check;
      // Too fast is fixed by re-timing afterwards, which is harmless without moving
      // obstacles; with them, re-timing shifts the curve in time against their predictions,
      // so the limits are enforced here when the re-timed curve would collide.
      bool limits_first = false;
      if (check.collision_free() && !check.within_limits() && opt.retime &&
          !active.dynamic.empty()) {
        UniformBspline retimed = current;
        retimed.RetimeToLimits(problem.limits.v_max, problem.limits.a_max);
        check_watch.Restart();
        limits_first = !CheckTrajectory(retimed, problem, opt.check).ok();
        res.check_time_s += check_watch.Seconds();
      }
      if (check.collision_free() && (check.within_limits() || !limits_first)) break;
      // Hopeless (an obstacle over a fixed end point, a trap between a wall and an
      // obstacle): stop when a doubling removed less than a fifth of the collision depth.
      const double violation =
          std::max(0.0, opt.check.wall_margin - check.min_wall_clearance) +
          std::max(0.0, opt.check.obstacle_margin - check.min_obstacle_clearance);
      if (violation > 0.0 && violation > 0.8 * previous_violation) break;
      previous_violation = violation;
      // The curve (not the polygon) still collides or is too fast: pairs from the curve,
      // heavier weights.
      int added = 0;
      if (!check.wall_free && use_pairs) {
        added +=
            builder.AddPairsFromCurve(current, layout, opt.check.max_sample_spacing, &active.pairs);
      }
      if (uses_penalty_weights()) {
        if (!check.wall_free) {
          weights.static_collision *= 2.0;
          weights.esdf_clearance *= 2.0;
        }
        if (!check.obstacle_free) weights.dynamic_clearance *= 2.0;
        if (limits_first && !check.velocity_ok) weights.velocity *= 2.0;
        if (limits_first && !check.acceleration_ok) weights.acceleration *= 2.0;
      } else if (added == 0) {
        break;  // hard constraints and nothing new: another solve would change nothing
      }
      ++res.weight_doublings;
    }
  }
  res.solver_status = last.status;
  res.iterations = static_cast<int>(iterations_used);
  res.num_pairs = static_cast<int>(active.pairs.size());
  res.num_dynamic_links = static_cast<int>(active.dynamic.size());
  res.constraints = active;
  res.refined = UniformBspline(q, 3, ts);
  res.final_cost = EvaluateTermCosts(BuildTermList(problem, opt, opt.weights, active, false), q);
  res.violation = MeasureViolation(problem, opt, active, q);

  // Dense check, re-timing, fallbacks: nothing leaves unchecked.
  auto finalize = [&](UniformBspline spline, RefineResult* out, const TrajectoryCheck* known) {
    Stopwatch check_watch;
    out->check = known != nullptr ? *known : CheckTrajectory(spline, problem, opt.check);
    out->retimed = false;
    out->retime_factor = 1.0;
    if (out->check.collision_free() && !out->check.within_limits() && opt.retime) {
      out->retime_factor = spline.RetimeToLimits(problem.limits.v_max, problem.limits.a_max);
      out->retimed = out->retime_factor > 1.0;
      out->check = CheckTrajectory(spline, problem, opt.check);
    }
    res.check_time_s += check_watch.Seconds();
    out->spline = std::move(spline);
    return out->check.ok();
  };
  std::ostringstream msg;
  msg << "solver " << ToString(last.status);
  if (!last.message.empty()) msg << " (" << last.message << ")";
  msg << ", " << res.iterations << " iterations, " << res.solves << " solves, " << res.rebounds
      << " rebounds, " << res.weight_doublings << " weight doublings";
  // With free control points but no solve (budget exhausted first) there is no refined
  // spline to hand out, only fallbacks.
  const bool solved = layout.num_free() == 0 || res.solves > 0;
  if (solved && finalize(res.refined, &res, have_check ? &check_of_q : nullptr)) {
    res.status = RefineStatus::kSuccess;
  } else if (!solved) {
    res.check = CheckTrajectory(res.refined, problem, opt.check);
    res.spline = res.refined;
  }
  if (res.status != RefineStatus::kSuccess) {
    const TrajectoryCheck refined_check = res.check;
    const UniformBspline refined_spline = res.spline;
    const bool refined_retimed = res.retimed;
    const double refined_factor = res.retime_factor;
    res.fallback_reason = solved ? "refined spline rejected: " + refined_check.Describe()
                                 : std::string("no solve: ") + last.message;
    if (layout.num_free() > 0 &&
        (IsFailure(last.status) || last.status == SolverStatus::kTimeLimit ||
         last.status == SolverStatus::kInfeasible)) {
      res.fallback_reason += std::string(" (solver ") + ToString(last.status) + ")";
    }
    bool done = false;
    if (opt.fallback_to_initial && finalize(problem.initial, &res, nullptr)) {
      res.status = RefineStatus::kFallbackInitial;
      done = true;
    }
    if (!done && opt.fallback_to_quintic) {
      UniformBspline quintic;
      try {
        quintic = QuinticToTarget(problem.initial, problem.limits);
      } catch (const InputError&) {
        quintic = UniformBspline();
      }
      if (!quintic.empty() && finalize(quintic, &res, nullptr)) {
        res.status = RefineStatus::kFallbackQuintic;
        done = true;
      }
    }
    if (!done) {
      res.status = RefineStatus::kFailed;
      res.check = refined_check;
      res.spline = refined_spline;
      res.retimed = refined_retimed;
      res.retime_factor = refined_factor;
      res.fallback_reason += "; no fallback passed the check";
    }
    msg << "; " << res.fallback_reason;
  }
  msg << "; returned: " << ToString(res.status) << ", check " << res.check.Describe();
  res.message = msg.str();
  res.total_time_s = total.Seconds();
  return res;
}

}  // namespace stwp::backend
