#include "stwp/backend/ceres_refiner.hpp"

#include <ceres/ceres.h>

#include <cctype>
#include <memory>
#include <vector>

#include "stwp/backend/ceres_cost_functions.hpp"
#include "validation.hpp"

namespace stwp::backend {

using internal::AtLeast;
using internal::Positive;

namespace {
std::string UpperCase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

bool CeresMethodFromString(const std::string& name, CeresMethod* method) {
  return internal::FromName(name, kCeresMethodNames, method);
}

bool CeresRefinerOptions::IsValid(std::string* error) const {
  ceres::SparseLinearAlgebraLibraryType lib;
  if (!ceres::StringToSparseLinearAlgebraLibraryType(UpperCase(sparse_library), &lib) ||
      !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(lib)) {
    return internal::Fail(error, "CeresRefinerOptions::sparse_library", sparse_library,
                          "suite_sparse | cx_sparse | eigen_sparse, compiled into Ceres");
  }
  return internal::NestedValid(refine, "CeresRefinerOptions", "refine", error) &&
         AtLeast(max_iterations, 1, "CeresRefinerOptions::max_iterations", error) &&
         Positive(function_tolerance, "CeresRefinerOptions::function_tolerance", error) &&
         Positive(gradient_tolerance, "CeresRefinerOptions::gradient_tolerance", error) &&
         Positive(parameter_tolerance, "CeresRefinerOptions::parameter_tolerance", error) &&
         AtLeast(lbfgs_rank, 1, "CeresRefinerOptions::lbfgs_rank", error) &&
         AtLeast(group_points, 1, "CeresRefinerOptions::group_points", error) &&
         (group_points <= 8 ||
          internal::Fail(error, "CeresRefinerOptions::group_points", group_points, "<= 8"));
}

CeresRefiner::CeresRefiner(const Options& options)
    : BsplineRefiner(options.refine), options_(options) {}

std::string CeresRefiner::solver_name() const {
  std::string name = ToString(options_.method);
  if (options_.method == CeresMethod::kSparseNormalCholesky &&
      options_.sparse_library != "suite_sparse") {
    name += "/" + options_.sparse_library;
  }
  return name;
}

namespace {

/// The whole objective as one function of the free control points, for L-BFGS.
class RefineFirstOrderFunction final : public ceres::FirstOrderFunction {
 public:
  RefineFirstOrderFunction(const TermList* terms, const Eigen::Matrix2Xd& q,
                           const ControlLayout& layout)
      : terms_(terms), layout_(layout), q_(q), g_(2, q.cols()) {}
  int NumParameters() const override { return 2 * layout_.num_free(); }
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    std::copy(x, x + NumParameters(), q_.data() + 2 * layout_.first_free);
    if (!EvaluateObjective(*terms_, q_, cost, gradient != nullptr ? &g_ : nullptr)) return false;
    if (gradient != nullptr) {
      const double* g = g_.data() + 2 * layout_.first_free;
      std::copy(g, g + NumParameters(), gradient);
    }
    return true;
  }

 private:
  const TermList* terms_;
  ControlLayout layout_;
  mutable Eigen::Matrix2Xd q_;
  mutable Eigen::Matrix2Xd g_;
};

}  // namespace

SolveReport CeresRefiner::Solve(const SolveInput& input, Eigen::Matrix2Xd* q) {
  if (options_.method == CeresMethod::kGradientLbfgs) return SolveGradient(input, q);
  return SolveLeastSquares(input, q);
}

SolveReport CeresRefiner::SolveLeastSquares(const SolveInput& input, Eigen::Matrix2Xd* q) {
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  // Every block is built here from finite, correctly sized terms.
  problem_options.disable_all_safety_checks = true;
  ceres::Problem problem(problem_options);
  const TermList& terms = *input.terms;
  AddTermBlocks(terms, input.layout, options_.block_layout, options_.group_points, q, &problem);

  ceres::Solver::Options so;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.max_num_iterations = input.max_iterations;
  so.max_solver_time_in_seconds = input.max_seconds;
  so.function_tolerance = options_.function_tolerance;
  so.gradient_tolerance = options_.gradient_tolerance;
  so.parameter_tolerance = options_.parameter_tolerance;
  so.jacobi_scaling = options_.jacobi_scaling;
  switch (options_.method) {
    case CeresMethod::kDenseQr:
      so.linear_solver_type = ceres::DENSE_QR;
      break;
    case CeresMethod::kDenseNormalCholesky:
      so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
      break;
    case CeresMethod::kSparseNormalCholesky:
      so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      ceres::StringToSparseLinearAlgebraLibraryType(UpperCase(options_.sparse_library),
                                                    &so.sparse_linear_algebra_library_type);
      break;
    case CeresMethod::kLineSearchLbfgs:
      so.minimizer_type = ceres::LINE_SEARCH;
      so.line_search_direction_type = ceres::LBFGS;
      so.max_lbfgs_rank = options_.lbfgs_rank;
      break;
    case CeresMethod::kGradientLbfgs:
      break;  // handled by SolveGradient
  }
  ceres::Solver::Summary summary;
  const Eigen::Matrix2Xd before = *q;
  ceres::Solve(so, &problem, &summary);
  SolveReport report;
  report.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  report.status =
      SolverStatusFromCeres(summary.termination_type, report.iterations, input.max_iterations);
  if (report.status != SolverStatus::kConverged) report.message = summary.message;
  if (!q->allFinite()) {
    *q = before;
    report.status = SolverStatus::kNumericalFailure;
    report.message = "non-finite control points";
  }
  return report;
}

SolveReport CeresRefiner::SolveGradient(const SolveInput& input, Eigen::Matrix2Xd* q) {
  const ControlLayout& layout = input.layout;
  ceres::GradientProblem problem(new RefineFirstOrderFunction(input.terms, *q, layout));
  Eigen::VectorXd x(2 * layout.num_free());
  std::copy(q->data() + 2 * layout.first_free, q->data() + 2 * (layout.last_free + 1), x.data());
  ceres::GradientProblemSolver::Options so;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_lbfgs_rank = options_.lbfgs_rank;
  so.max_num_iterations = input.max_iterations;
  so.max_solver_time_in_seconds = input.max_seconds;
  so.function_tolerance = options_.function_tolerance;
  so.gradient_tolerance = options_.gradient_tolerance;
  so.parameter_tolerance = options_.parameter_tolerance;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(so, problem, x.data(), &summary);
  SolveReport report;
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  if (report.iterations < 0) report.iterations = 0;
  report.status =
      SolverStatusFromCeres(summary.termination_type, report.iterations, input.max_iterations);
  if (report.status != SolverStatus::kConverged) report.message = summary.message;
  if (!x.allFinite()) {
    report.status = SolverStatus::kNumericalFailure;
    report.message = "non-finite control points";
    return report;
  }
  std::copy(x.data(), x.data() + x.size(), q->data() + 2 * layout.first_free);
  return report;
}

}  // namespace stwp::backend
