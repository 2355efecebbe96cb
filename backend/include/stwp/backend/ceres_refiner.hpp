#pragma once
// B-spline refinement as a Ceres problem (docs/backend.md#ceresrefiner): the shared terms as
// residual blocks over the control points (a banded Jacobian; per term, per window or per group of
// points, see CeresBlockLayout), analytic Jacobians from the shared term definitions, the first and
// last three control points held constant.
#include <string>

#include "stwp/backend/bspline_refiner.hpp"
#include "stwp/backend/ceres_cost_functions.hpp"
#include "stwp/core/enum_names.hpp"

namespace stwp::backend {

/// Which Ceres method solves the subproblem.
enum class CeresMethod {
  kDenseQr,               ///< trust region (Levenberg-Marquardt), DENSE_QR
  kDenseNormalCholesky,   ///< trust region, DENSE_NORMAL_CHOLESKY
  kSparseNormalCholesky,  ///< trust region, SPARSE_NORMAL_CHOLESKY through SuiteSparse
  kLineSearchLbfgs,       ///< ceres::Problem with the line-search minimiser, L-BFGS
  kGradientLbfgs,         ///< ceres::GradientProblem (one objective), L-BFGS as EGO-Planner
};
/// The names of CeresMethod's values: ToString and FromName read only this table.
inline constexpr EnumName<CeresMethod> kCeresMethodNames[] = {
    {CeresMethod::kDenseQr, "dense_qr"},
    {CeresMethod::kDenseNormalCholesky, "dense_normal_cholesky"},
    {CeresMethod::kSparseNormalCholesky, "sparse_normal_cholesky"},
    {CeresMethod::kLineSearchLbfgs, "lbfgs"},
    {CeresMethod::kGradientLbfgs, "gradient_lbfgs"},
};
inline const char* ToString(CeresMethod value) { return NameOf(kCeresMethodNames, value); }
/// "dense_qr" | "dense_normal_cholesky" | "sparse_normal_cholesky" | "lbfgs" |
/// "gradient_lbfgs"; false otherwise.
bool CeresMethodFromString(const std::string& name, CeresMethod* method);

struct CeresRefinerOptions {
  RefineOptions refine;  ///< the problem (shared with Ipopt)
  /// Solver choice, reported in the result. Trust region with SuiteSparse is the fastest at
  /// full quality here (DENSE_QR is ~20x slower on these banded problems; docs/backend.md).
  CeresMethod method = CeresMethod::kSparseNormalCholesky;
  int max_iterations = 50;            ///< per solve; >= 1
  /// Relative cost change to stop; > 0. At 1e-4 the 200 map1 problems end 2 iterations
  /// earlier (median) than at Ceres' 1e-6 with the same final smoothness; the tail between
  /// them changes the cost by less than 0.01 %.
  double function_tolerance = 1e-4;
  double gradient_tolerance = 1e-8;   ///< max-norm of the projected gradient; > 0
  double parameter_tolerance = 1e-8;  ///< relative step size to stop; > 0
  int lbfgs_rank = 16;                ///< L-BFGS memory (EGO-Planner: 16); >= 1
  /// Library behind SPARSE_NORMAL_CHOLESKY: "suite_sparse" | "cx_sparse" | "eigen_sparse"
  /// (must be compiled into Ceres).
  std::string sparse_library = "suite_sparse";
  /// Least-squares methods: how the terms become residual and parameter blocks (the
  /// objective is the same in every layout).
  CeresBlockLayout block_layout = CeresBlockLayout::kPerGroup;
  /// kPerGroup: free control points per parameter block; >= 1.
  int group_points = 3;
  /// Trust region: scale the columns of the Jacobian by their norms (Ceres' default). Off:
  /// every parameter is a control-point coordinate in metres, so there is nothing to
  /// equalise, and Levenberg-Marquardt damps with diag(J^T J) either way. On the map1
  /// problems: the same iteration counts and final costs, 4 % fewer instructions.
  bool jacobi_scaling = false;

  bool IsValid(std::string* error) const;
};

class CeresRefiner : public BsplineRefiner {
 public:
  using Options = CeresRefinerOptions;

  explicit CeresRefiner(const Options& options = Options());
  std::string name() const override { return "ceres"; }
  /// The method, plus the sparse library when it is not SuiteSparse.
  std::string solver_name() const override;
  const Options& options() const { return options_; }

 protected:
  bool SolverOptionsValid(std::string* error) const override { return options_.IsValid(error); }
  int max_iterations_per_solve() const override { return options_.max_iterations; }
  bool uses_penalty_weights() const override { return true; }
  SolveReport Solve(const SolveInput& input, Eigen::Matrix2Xd* q) override;

 private:
  SolveReport SolveLeastSquares(const SolveInput& input, Eigen::Matrix2Xd* q);
  SolveReport SolveGradient(const SolveInput& input, Eigen::Matrix2Xd* q);

  Options options_;
};

}  // namespace stwp::backend
