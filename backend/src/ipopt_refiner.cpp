#include "stwp/backend/ipopt_refiner.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <mutex>
#include <string>

#include "stwp/backend/refine_nlp.hpp"
#include "validation.hpp"

namespace stwp::backend {

using internal::AtLeast;
using internal::Fail;
using internal::Positive;
using internal::Str;

bool IpoptRefinerOptions::IsValid(std::string* error) const {
  if (!internal::NestedValid(refine, "IpoptRefinerOptions", "refine", error) ||
      !AtLeast(max_iterations, 1, "IpoptRefinerOptions::max_iterations", error) ||
      !Positive(tolerance, "IpoptRefinerOptions::tolerance", error) ||
      !Positive(acceptable_tolerance, "IpoptRefinerOptions::acceptable_tolerance", error)) {
    return false;
  }
  if (print_level < 0 || print_level > 12) {
    return Fail(error, "IpoptRefinerOptions::print_level", Str(print_level), "in [0, 12]");
  }
  return true;
}

namespace {

constexpr double kInf = 2e19;  // beyond Ipopt's nlp_{lower,upper}_bound_inf (1e19)

/// Ipopt's view of a RefineNlp. Stores the last iterate Ipopt reports.
class RefineTnlp final : public Ipopt::TNLP {
 public:
  explicit RefineTnlp(const RefineNlp* nlp) : nlp_(nlp), x_(nlp->num_variables()) {
    nlp->StartingPoint(x_.data());
  }
  const std::vector<double>& solution() const { return x_; }
  bool finalized() const { return finalized_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = nlp_->num_variables();
    m = nlp_->num_constraints();
    nnz_jac_g = nlp_->jacobian_nonzeros();
    nnz_h_lag = nlp_->hessian_nonzeros();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    nlp_->Bounds(kInf, x_l, x_u, g_l, g_u);
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda) return false;  // no warm start offered
    if (init_x) nlp_->StartingPoint(x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    return nlp_->Objective(x, &f);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    return nlp_->Gradient(x, g);
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    return nlp_->Constraints(x, g);
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      nlp_->JacobianStructure(rows, cols);
      return true;
    }
    return nlp_->JacobianValues(x, values);
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      nlp_->HessianStructure(rows, cols);
      return true;
    }
    return nlp_->HessianValues(x, obj_factor, lambda, values);
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (x == nullptr) return;
    bool finite = true;
    for (Ipopt::Index i = 0; i < n; ++i) finite = finite && std::isfinite(x[i]);
    if (!finite) return;
    std::copy(x, x + n, x_.begin());
    finalized_ = true;
  }

 private:
  const RefineNlp* nlp_;
  std::vector<double> x_;
  bool finalized_ = false;
};

SolverStatus MapStatus(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return SolverStatus::kConverged;
    case Ipopt::Infeasible_Problem_Detected:
      return SolverStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolverStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolverStatus::kTimeLimit;
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::Diverging_Iterates:
    case Ipopt::Restoration_Failed:
    case Ipopt::Error_In_Step_Computation:
    case Ipopt::Invalid_Number_Detected:
      return SolverStatus::kNumericalFailure;
    case Ipopt::User_Requested_Stop:
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Option:
    case Ipopt::Unrecoverable_Exception:
    case Ipopt::NonIpopt_Exception_Thrown:
    case Ipopt::Insufficient_Memory:
    case Ipopt::Internal_Error:
      return SolverStatus::kError;
  }
  return SolverStatus::kError;
}

const char* StatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown";
}

}  // namespace

namespace {
// MUMPS, the linear solver of Debian's Ipopt, is not thread-safe: two solves at the same time
// in one process crash (stwp-experiment --jobs 2 --backend ipopt did). Every Ipopt call of
// every IpoptRefiner is therefore serialised process-wide; Ceres refiners are unaffected.
std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

struct IpoptRefiner::Application {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::ApplicationReturnStatus init_status = Ipopt::Internal_Error;
};

IpoptRefiner::IpoptRefiner(const Options& options)
    : BsplineRefiner(options.refine), options_(options) {}

IpoptRefiner::~IpoptRefiner() {
  // Releasing the application frees MUMPS' data too: not while another refiner solves.
  const std::lock_guard<std::mutex> lock(IpoptMutex());
  app_.reset();
}

std::string IpoptRefiner::solver_name() const {
  return options_.exact_hessian ? "ipopt-mumps-exact" : "ipopt-mumps-lbfgs";
}

SolveReport IpoptRefiner::Solve(const SolveInput& input, Eigen::Matrix2Xd* q) {
  const std::lock_guard<std::mutex> lock(IpoptMutex());
  SolveReport report;
  if (app_ == nullptr) {
    app_ = std::make_unique<Application>();
    app_->app = IpoptApplicationFactory();
    Ipopt::OptionsList& o = *app_->app->Options();
    o.SetStringValue("sb", "yes");  // no banner
    o.SetIntegerValue("print_level", options_.print_level);
    o.SetStringValue("linear_solver", "mumps");
    o.SetNumericValue("tol", options_.tolerance);
    o.SetNumericValue("acceptable_tol", options_.acceptable_tolerance);
    // An empty file name: a stray ipopt.opt in the working directory cannot change results.
    app_->init_status = app_->app->Initialize("");
  }
  if (app_->init_status != Ipopt::Solve_Succeeded) {
    report.status = SolverStatus::kError;
    report.message = std::string("Ipopt initialisation: ") + StatusName(app_->init_status);
    return report;
  }
  Ipopt::OptionsList& o = *app_->app->Options();
  o.SetIntegerValue("max_iter", input.max_iterations);
  // The ESDF constraints have no usable second derivative (bilinear field): their Hessian
  // would be zero, which misleads the Newton steps, so that model is always quasi-Newton.
  const bool exact =
      options_.exact_hessian && input.options->static_model == StaticCollisionModel::kPairs;
  o.SetStringValue("hessian_approximation", exact ? "exact" : "limited-memory");
  o.SetNumericValue("max_cpu_time", std::max(1e-3, std::min(input.max_seconds, 1e6)));

  const RefineNlp nlp(*input.terms, input.problem->map.get(), *q, input.layout);
  Ipopt::SmartPtr<RefineTnlp> tnlp = new RefineTnlp(&nlp);
  const Ipopt::ApplicationReturnStatus status = app_->app->OptimizeTNLP(tnlp);
  report.status = MapStatus(status);
  if (report.status != SolverStatus::kConverged) report.message = StatusName(status);
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app_->app->Statistics();
  if (Ipopt::IsValid(stats)) report.iterations = stats->IterationCount();
  if (tnlp->finalized()) {
    *q = nlp.ControlPoints(tnlp->solution().data());
  } else if (report.status == SolverStatus::kConverged) {
    report.status = SolverStatus::kError;
    report.message = "no solution reported";
  }
  return report;
}

}  // namespace stwp::backend
