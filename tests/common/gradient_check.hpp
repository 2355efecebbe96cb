#pragma once
// The one gradient check of the B-spline optimisation terms (core/bspline_terms.hpp), for the
// global smoother's residuals and the back-end's cost functions alike: ceres::GradientChecker
// (Ridders' numeric derivatives) at given parameter blocks, with a table of analytic vs
// central-difference Jacobians as the failure message.
#include <ceres/cost_function.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace stwp::test {

/// Step sizes and tolerance of a check. Small steps: the checker's default initial step (1e-2
/// relative) would straddle many ESDF cells, whose bilinear pieces meet with kinks.
struct GradientCheckOptions {
  double relative_step = 1e-7;    ///< NumericDiffOptions::relative_step_size
  double ridders_initial = 1e-5;  ///< NumericDiffOptions::ridders_relative_initial_step_size
  double tolerance = 1e-5;        ///< relative precision passed to Probe
};

/// Analytic vs central-difference (step 1e-7) Jacobians of f at `params` (one pointer per
/// parameter block, sizes from f), one line per block, coordinate and residual.
inline std::string JacobianTable(const ceres::CostFunction& f,
                                 const std::vector<const double*>& params) {
  const int m = f.num_residuals();
  const std::vector<int>& sizes = f.parameter_block_sizes();
  const int blocks = static_cast<int>(sizes.size());
  std::vector<std::vector<double>> x(blocks), jac(blocks);
  std::vector<double*> xp(blocks), jac_ptr(blocks);
  for (int b = 0; b < blocks; ++b) {
    x[b].assign(params[b], params[b] + sizes[b]);
    xp[b] = x[b].data();
    jac[b].assign(static_cast<std::size_t>(m) * sizes[b], 0.0);
    jac_ptr[b] = jac[b].data();
  }
  std::vector<double> r(m), rp(m), rm(m);
  f.Evaluate(xp.data(), r.data(), jac_ptr.data());
  std::string out;
  for (int b = 0; b < blocks; ++b) {
    for (int d = 0; d < sizes[b]; ++d) {
      const double h = 1e-7;
      x[b][d] += h;
      f.Evaluate(xp.data(), rp.data(), nullptr);
      x[b][d] -= 2 * h;
      f.Evaluate(xp.data(), rm.data(), nullptr);
      x[b][d] += h;
      for (int i = 0; i < m; ++i) {
        out += "block " + std::to_string(b) + " dim " + std::to_string(d) + " residual " +
               std::to_string(i) + ": analytic " + std::to_string(jac[b][i * sizes[b] + d]) +
               " numeric " + std::to_string((rp[i] - rm[i]) / (2 * h)) + "\n";
      }
    }
  }
  return out;
}

/// ceres::GradientChecker's verdict on f at `params`. No ProbeResults is passed back: its Eigen
/// members are allocated inside the Ceres library and freeing them here is an allocator
/// mismatch under the sanitizers.
inline ::testing::AssertionResult JacobiansMatch(const ceres::CostFunction& f,
                                                 const std::vector<const double*>& params,
                                                 const GradientCheckOptions& options = {}) {
  ceres::NumericDiffOptions numeric;
  numeric.relative_step_size = options.relative_step;
  numeric.ridders_relative_initial_step_size = options.ridders_initial;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&f, no_manifolds, numeric);
  if (checker.Probe(params.data(), options.tolerance, nullptr)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "analytic and numeric Jacobians differ:\n"
                                       << JacobianTable(f, params);
}

}  // namespace stwp::test
