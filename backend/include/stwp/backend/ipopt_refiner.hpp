#pragma once
// The Ipopt twin of the Ceres refinement (docs/backend.md#ipoptrefiner): the same objective
// (smoothness + fitness) with the collision and limit terms as hard constraints: pairs (Q - p) . v
// >= s_f (linear), predicted-obstacle clearance |Q_j - o_i(t_j)|^2 >= D^2, ESDF clearance (kEsdf
// model) and |velocity / acceleration control-point difference|^2 <= limit^2. Ipopt 3.11, MUMPS.
#include <memory>
#include <string>

#include "stwp/backend/bspline_refiner.hpp"

namespace stwp::backend {

struct IpoptRefinerOptions {
  RefineOptions refine;  ///< the problem (shared with Ceres)
  /// false: hessian_approximation limited-memory. The kEsdf model always uses
  /// limited-memory (the bilinear ESDF has no second derivative).
  bool exact_hessian = true;
  int max_iterations = 200;            ///< per solve; >= 1
  double tolerance = 1e-6;             ///< Ipopt `tol`; > 0
  double acceptable_tolerance = 1e-4;  ///< Ipopt `acceptable_tol`; > 0
  int print_level = 0;                 ///< Ipopt `print_level`, 0..12

  bool IsValid(std::string* error) const;
};

class IpoptRefiner : public BsplineRefiner {
 public:
  using Options = IpoptRefinerOptions;

  explicit IpoptRefiner(const Options& options = Options());
  ~IpoptRefiner() override;
  std::string name() const override { return "ipopt"; }
  std::string solver_name() const override;
  const Options& options() const { return options_; }

 protected:
  bool SolverOptionsValid(std::string* error) const override { return options_.IsValid(error); }
  int max_iterations_per_solve() const override { return options_.max_iterations; }
  bool uses_penalty_weights() const override { return false; }
  SolveReport Solve(const SolveInput& input, Eigen::Matrix2Xd* q) override;

 private:
  struct Application;  // the Ipopt application, created once and reused between solves
  Options options_;
  std::unique_ptr<Application> app_;
};

}  // namespace stwp::backend
