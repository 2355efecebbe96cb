#include "stwp/global/bspline_smoother.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <vector>

#include "stwp/bspline_ceres/term_cost_function.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/global/chain_least_squares.hpp"
#include "stwp/global/smoothing_terms.hpp"

namespace stwp {
namespace {

// The three control points that give position p, velocity v and acceleration a at an end of
// a cubic uniform B-spline with knot span ts (for the start, in order Q0, Q1, Q2; for the end,
// reversed time: Q_{n-1}, Q_{n-2}, Q_{n-3} with -v).
void BoundaryPoints(const Vec2& p, const Vec2& v, const Vec2& a, double ts, Vec2 out[3]) {
  const Vec2 q1 = p - a * ts * ts / 6.0;
  out[1] = q1;
  out[0] = q1 - (v * ts - 0.5 * a * ts * ts);
  out[2] = q1 + (v * ts + 0.5 * a * ts * ts);
}

void FixEnds(const Vec2& p0, const Vec2& v0, const Vec2& p1, const Vec2& v1, double ts,
             Eigen::Matrix2Xd* q) {
  const int n = static_cast<int>(q->cols());
  Vec2 start[3], end[3];
  BoundaryPoints(p0, v0, Vec2::Zero(), ts, start);
  BoundaryPoints(p1, v1, Vec2::Zero(), ts, end);  // end[0..2] = Q_{n-3}, Q_{n-2}, Q_{n-1}
  for (int i = 0; i < 3; ++i) {
    q->col(i) = start[i];
    q->col(n - 3 + i) = end[i];
  }
}

}  // namespace

bool BsplineSmootherOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "BsplineSmootherOptions::");
  if (!IsPositive(control_point_spacing)) {
    return fail("control_point_spacing", control_point_spacing, "> 0");
  }
  if (!IsNonNegative(lambda_smooth)) return fail("lambda_smooth", lambda_smooth, ">= 0");
  if (!IsPositive(lambda_clearance)) return fail("lambda_clearance", lambda_clearance, "> 0");
  if (!IsNonNegative(lambda_feasibility)) {
    return fail("lambda_feasibility", lambda_feasibility, ">= 0");
  }
  if (!IsNonNegative(min_clearance)) return fail("min_clearance", min_clearance, ">= 0");
  if (!(std::isfinite(shortcut_clearance) && shortcut_clearance >= min_clearance)) {
    return fail("shortcut_clearance", shortcut_clearance, ">= min_clearance");
  }
  if (!IsPositive(shortcut_max_length)) {
    return fail("shortcut_max_length", shortcut_max_length, "> 0");
  }
  if (!(std::isfinite(safe_distance) && safe_distance >= min_clearance)) {
    return fail("safe_distance", safe_distance, ">= min_clearance");
  }
  if (samples_per_span < 1) return fail("samples_per_span", samples_per_span, ">= 1");
  if (max_iterations < 1) return fail("max_iterations", max_iterations, ">= 1");
  if (!IsPositive(function_tolerance)) {
    return fail("function_tolerance", function_tolerance, "> 0");
  }
  if (max_rebounds < 0) return fail("max_rebounds", max_rebounds, ">= 0");
  return true;
}

int BsplineSmoother::ShortcutSamples(const PolynomialTrajectory& trajectory,
                                     std::vector<Vec2>* points) const {
  // Raw path by arc length (fine time samples).
  const double duration = trajectory.duration();
  const int fine = std::max(2, static_cast<int>(std::ceil(duration / 0.02)));
  std::vector<Vec2> raw(fine + 1);
  std::vector<double> raw_arc(fine + 1, 0.0);
  for (int k = 0; k <= fine; ++k) {
    raw[k] = trajectory.Position(duration * k / fine);
    if (k > 0) raw_arc[k] = raw_arc[k - 1] + (raw[k] - raw[k - 1]).norm();
  }
  const double raw_length = raw_arc.back();
  if (raw_length < 1e-9) return 0;
  // Greedy string pulling over points ~0.1 m apart: from each anchor, the furthest point
  // (within shortcut_max_length of path) reachable by a straight segment that keeps
  // shortcut_clearance; where the path itself runs closer to the walls, its own next point.
  std::vector<int> candidates = {0};
  for (int k = 1; k < fine; ++k) {
    if (raw_arc[k] - raw_arc[candidates.back()] >= 0.1) candidates.push_back(k);
  }
  candidates.push_back(fine);
  const int m = static_cast<int>(candidates.size());
  std::vector<Vec2> polyline = {raw[0]};
  const double shortcut_radius = map_->robot_radius + options_.shortcut_clearance;
  int anchor = 0;
  while (anchor < m - 1) {
    int best = anchor + 1;
    for (int j = anchor + 2; j < m; ++j) {
      if (raw_arc[candidates[j]] - raw_arc[candidates[anchor]] > options_.shortcut_max_length) {
        break;
      }
      if (map_->SweepClear(raw[candidates[anchor]], raw[candidates[j]], shortcut_radius)) {
        best = j;
      }
    }
    polyline.push_back(raw[candidates[best]]);
    anchor = best;
  }
  // Keep the timing: the sample at raw arc fraction f moves to arc fraction f of the polyline.
  std::vector<double> arc(polyline.size(), 0.0);
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    arc[i] = arc[i - 1] + (polyline[i] - polyline[i - 1]).norm();
  }
  const int samples = static_cast<int>(points->size()) - 1;
  std::size_t r = 0, seg = 1;
  for (int k = 0; k <= samples; ++k) {
    const double t = duration * k / samples;
    const double target_raw = t >= duration ? raw_length : 0.0;
    double raw_s = target_raw;
    if (t < duration) {
      // Arc length of the raw path at time t (fine samples are uniform in time).
      const double x = t / duration * fine;
      r = std::min<std::size_t>(static_cast<std::size_t>(x), fine - 1);
      raw_s = raw_arc[r] + (x - r) * (raw_arc[r + 1] - raw_arc[r]);
    }
    const double s_poly = raw_s / raw_length * arc.back();
    while (seg + 1 < arc.size() && arc[seg] < s_poly) ++seg;
    const double len = arc[seg] - arc[seg - 1];
    const double f = len > 0.0 ? std::clamp((s_poly - arc[seg - 1]) / len, 0.0, 1.0) : 0.0;
    (*points)[k] = polyline[seg - 1] + f * (polyline[seg] - polyline[seg - 1]);
  }
  return static_cast<int>(polyline.size());
}

double MinSplineDistance(const StaticMap& map, const UniformBspline& spline, double margin) {
  if (spline.empty()) return -std::numeric_limits<double>::infinity();
  // Points at most `spacing` apart along the curve (control-polygon speed bound); between two
  // of them the exact clearance (1-Lipschitz) is at most spacing / 2 below the smaller value.
  const double spacing = std::min(0.5 * map.raw.resolution(), std::max(margin, 0.01));
  const double cutoff = map.robot_radius + std::max(margin, 0.0) + 0.5 * spacing;
  const double speed = std::max(spline.MaxVelocityControlNorm(), 1e-9);
  const double duration = spline.duration();
  const int n = std::max(1, static_cast<int>(std::ceil(duration * speed / spacing)));
  double min_distance = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= n; ++k) {
    const Vec2 p = spline.Evaluate(duration * k / n);
    if (!map.raw.InBoundsWorld(p)) return -std::numeric_limits<double>::infinity();
    min_distance = std::min(min_distance, map.SquareDistance(p, cutoff));
  }
  return min_distance - map.robot_radius - 0.5 * spacing;
}

BsplineSmoother::BsplineSmoother(std::shared_ptr<const StaticMap> map, const RobotParams& robot,
                                 const BsplineSmootherOptions& options)
    : map_(std::move(map)), options_(options), robot_(robot) {
  if (map_ == nullptr || map_->esdf.empty()) {
    throw InputError("<input>", "BsplineSmoother::map", "empty",
                     "needs a StaticMap with a raw grid and its ESDF");
  }
  ValidateOrThrow(options_, "<input>", "BsplineSmootherOptions", "invalid");
  ValidateOrThrow(robot_, "<input>", "BsplineSmoother robot", "invalid");
}

UniformBspline BsplineSmoother::Smooth(const PolynomialTrajectory& trajectory, const Budget& budget,
                                       SmoothingSummary* summary) const {
  Stopwatch watch;
  SmoothingSummary local;
  SmoothingSummary& s = summary != nullptr ? *summary : local;
  s = SmoothingSummary();
  if (trajectory.empty()) {
    s.message = "empty trajectory";
    s.time_s = watch.Seconds();
    return UniformBspline();
  }
  const double duration = trajectory.duration();
  const Vec2 p0 = trajectory.Position(0.0), v0 = trajectory.Velocity(0.0);
  const Vec2 p1 = trajectory.Position(duration), v1 = trajectory.Velocity(duration);

  // 1. Uniform-time samples and the least-squares fit.
  const double ts_target = options_.control_point_spacing / robot_.v_max;
  const int segments = std::max(1, static_cast<int>(std::ceil(duration / ts_target)));
  const double ts = std::max(duration, 1e-6) / segments;
  std::vector<Vec2> points(segments + 1);
  for (int k = 0; k <= segments; ++k) points[k] = trajectory.Position(duration * k / segments);
  if (options_.shortcut) {
    const int vertices = ShortcutSamples(trajectory, &points);
    s.shortcut_vertices = vertices;
  }
  UniformBspline fitted = UniformBspline::FitCubic(points, ts, v0, v1, Vec2::Zero(), Vec2::Zero());
  Eigen::Matrix2Xd q = fitted.control_points();
  FixEnds(p0, v0, p1, v1, ts, &q);
  fitted = UniformBspline(q, 3, ts);
  const int n = fitted.num_control_points();

  auto accept = [&](UniformBspline spline, SmoothingOutcome outcome) {
    s.retime_factor = spline.RetimeToLimits(robot_.v_max, robot_.a_max);
    s.outcome = outcome;
    s.time_s = watch.Seconds();
    return spline;
  };

  // 2-3. Optimise, check, rebound.
  const int free_begin = 3, free_end = n - 3;  // free control points [free_begin, free_end)
  double lambda_clearance = options_.lambda_clearance;
  if (options_.optimize && free_end > free_begin) {
    for (int attempt = 0; attempt <= options_.max_rebounds; ++attempt) {
      Eigen::Matrix2Xd x = fitted.control_points();
      // The residual terms, one per window (owned here; the Ceres problem only borrows them).
      std::vector<std::unique_ptr<ceres::CostFunction>> functions;
      std::vector<ChainTerm> terms;
      auto add = [&](ceres::CostFunction* f, int first, bool linear = false) {
        functions.emplace_back(f);
        terms.push_back({f, first, linear});
      };
      auto any_free = [&](int first, int count) {
        return first + count - 1 >= free_begin && first < free_end;
      };
      if (options_.lambda_smooth > 0.0) {
        for (int i = 0; i + 3 < n; ++i) {
          if (any_free(i, 4)) add(MakeJerkResidual(options_.lambda_smooth).release(), i, true);
        }
      }
      // The cost only needs a smooth approximation of the disc's clearance (the check below
      // is exact): the inflated ESDF where the inflation is faithful (>= 4 cells per robot
      // radius); on coarser maps the exact distance to the blocked squares (the cell-centre
      // ESDF misses corners there by up to 0.2 cells, and splines it accepts fail the check).
      const bool fine = map_->raw.resolution() <= 0.25 * map_->robot_radius;
      const int m = options_.samples_per_span;
      for (int k = 0; k + 3 < n; ++k) {
        if (!any_free(k, 4)) continue;
        for (int j = 0; j < m; ++j) {
          const double u = (j + 0.5) / m;
          if (fine) {
            add(new ClearanceResidual(&map_->esdf_inflated, u, options_.safe_distance,
                                      lambda_clearance),
                k);
          } else {
            add(new SquareClearanceResidual(map_.get(), u,
                                            options_.safe_distance + map_->robot_radius,
                                            lambda_clearance),
                k);
          }
        }
      }
      if (options_.lambda_feasibility > 0.0) {
        for (int i = 0; i + 1 < n; ++i) {
          if (any_free(i, 2)) {
            add(MakeVelocityLimitResidual(ts, robot_.v_max, options_.lambda_feasibility).release(),
                i);
          }
        }
        for (int i = 0; i + 2 < n; ++i) {
          if (any_free(i, 3)) {
            add(MakeAccelerationLimitResidual(ts, robot_.a_max, options_.lambda_feasibility)
                    .release(),
                i);
          }
        }
      }
      const double remaining = budget.max_seconds() - budget.ElapsedSeconds();
      bool usable = false;
      if (options_.linear_solver == SmootherLinearSolver::kBandedLevenbergMarquardt) {
        ChainLeastSquaresOptions lm;
        lm.max_iterations = options_.max_iterations;
        lm.function_tolerance = options_.function_tolerance;
        if (std::isfinite(remaining)) lm.max_seconds = std::max(1e-3, remaining);
        const ChainLeastSquaresSummary solved =
            SolveChainLeastSquares(terms, free_begin, free_end, lm, &x);
        ++s.solves;
        s.iterations += solved.iterations;
        if (attempt == 0) s.initial_cost = solved.initial_cost;
        s.final_cost = solved.final_cost;
        s.solver_status = solved.status;
        usable = solved.ok();
        if (!usable) s.message = "banded LM: " + solved.message;
      } else {
        ceres::Problem::Options problem_options;
        problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
        ceres::Problem problem(problem_options);
        std::vector<double*> block(n);
        for (int i = 0; i < n; ++i) {
          block[i] = x.col(i).data();
          problem.AddParameterBlock(block[i], 2);
          if (i < free_begin || i >= free_end) problem.SetParameterBlockConstant(block[i]);
        }
        for (const ChainTerm& term : terms) {
          std::vector<double*> blocks;
          const int count = static_cast<int>(term.function->parameter_block_sizes().size());
          for (int k = 0; k < count; ++k) blocks.push_back(block[term.first + k]);
          problem.AddResidualBlock(const_cast<ceres::CostFunction*>(term.function), nullptr,
                                   blocks);
        }
        ceres::Solver::Options solver_options;
        solver_options.minimizer_type = ceres::TRUST_REGION;
        switch (options_.linear_solver) {
          case SmootherLinearSolver::kBandedLevenbergMarquardt:  // handled above
          case SmootherLinearSolver::kEigenSparseCholesky:
            solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
            solver_options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
            break;
          case SmootherLinearSolver::kSuiteSparseCholesky:
            solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
            solver_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
            break;
          case SmootherLinearSolver::kDenseQr:
            solver_options.linear_solver_type = ceres::DENSE_QR;
            break;
        }
        solver_options.max_num_iterations = options_.max_iterations;
        solver_options.function_tolerance = options_.function_tolerance;
        solver_options.num_threads = 1;
        solver_options.logging_type = ceres::SILENT;
        solver_options.minimizer_progress_to_stdout = false;
        if (std::isfinite(remaining)) {
          solver_options.max_solver_time_in_seconds = std::max(1e-3, remaining);
        }
        ceres::Solver::Summary ceres_summary;
        ceres::Solve(solver_options, &problem, &ceres_summary);
        ++s.solves;
        s.iterations += static_cast<int>(ceres_summary.iterations.size());
        if (attempt == 0) s.initial_cost = ceres_summary.initial_cost;
        s.final_cost = ceres_summary.final_cost;
        s.solver_status =
            SolverStatusFromCeres(ceres_summary.termination_type,
                                  static_cast<int>(ceres_summary.iterations.size()) - 1,
                                  options_.max_iterations);
        usable = ceres_summary.IsSolutionUsable();
        if (!usable) s.message = "ceres: " + ceres_summary.message;
      }
      if (!usable || !x.allFinite()) {
        if (usable) s.message = "smoother: non-finite control points";
        break;
      }
      UniformBspline smoothed(x, 3, ts);
      const double d = MinSplineDistance(*map_, smoothed, options_.min_clearance);
      if (d >= options_.min_clearance) {
        s.min_distance = d;
        s.message = "smoothed in " + std::to_string(s.solves) + " solve(s), " +
                    std::to_string(s.iterations) + " iterations";
        return accept(smoothed, SmoothingOutcome::kSmoothed);
      }
      s.message = "smoothed spline comes within " + FormatNumber(d) + " m of the walls (robot disc)";
      lambda_clearance *= 2.0;
    }
  } else if (!options_.optimize) {
    s.message = "optimisation disabled";
  }

  // Fallbacks.
  const double d_fit = MinSplineDistance(*map_, fitted, options_.min_clearance);
  if (d_fit >= options_.min_clearance) {
    s.min_distance = d_fit;
    s.message += (s.message.empty() ? "" : "; ") + std::string("kept the least-squares fit");
    return accept(fitted, options_.optimize && free_end > free_begin ? SmoothingOutcome::kFitted
                                                                     : SmoothingOutcome::kSmoothed);
  }
  // Dense control points: the curve stays within a few centimetres of the trajectory.
  const double spacing = std::min(0.5 * map_->esdf.resolution(), 0.1);
  double speed_bound = 0.0;
  for (int k = 0; k <= 100; ++k) {
    speed_bound = std::max(speed_bound, trajectory.Velocity(duration * k / 100).norm());
  }
  const int dense_segments =
      std::max(1, static_cast<int>(std::ceil(duration * std::max(speed_bound, 1e-3) / spacing)));
  const double ts_dense = std::max(duration, 1e-6) / dense_segments;
  Eigen::Matrix2Xd qd(2, dense_segments + 3);
  for (int k = 0; k <= dense_segments; ++k) {
    qd.col(k + 1) = trajectory.Position(duration * k / dense_segments);
  }
  qd.col(0) = qd.col(1);
  qd.col(dense_segments + 2) = qd.col(dense_segments + 1);
  FixEnds(p0, v0, p1, v1, ts_dense, &qd);
  UniformBspline dense(qd, 3, ts_dense);
  const double d_dense = MinSplineDistance(*map_, dense, options_.min_clearance);
  s.min_distance = d_dense;
  if (d_dense >= options_.min_clearance) {
    s.message += "; kept dense-sample control points";
    return accept(dense, SmoothingOutcome::kDenseFallback);
  }
  s.message += "; no spline passed the clearance check (dense fallback within " +
               FormatNumber(d_dense) + " m)";
  return accept(dense, SmoothingOutcome::kFailed);
}

}  // namespace stwp
