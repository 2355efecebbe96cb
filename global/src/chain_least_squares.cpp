#include "stwp/global/chain_least_squares.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace stwp {
namespace {

constexpr int kBand = 7;  // half-bandwidth in scalars: four consecutive 2-D points
constexpr int kStride = kBand + 1;

// Symmetric band matrix, upper part: (i, j) for i <= j <= i + kBand at i * kStride + j - i.
struct Band {
  int n = 0;
  std::vector<double> a;
  void Reset(int size) {
    n = size;
    a.assign(static_cast<std::size_t>(size) * kStride, 0.0);
  }
  double& at(int i, int j) { return a[static_cast<std::size_t>(i) * kStride + (j - i)]; }
  double at(int i, int j) const { return a[static_cast<std::size_t>(i) * kStride + (j - i)]; }
  // y = A x.
  void Multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
    y->setZero(n);
    for (int i = 0; i < n; ++i) {
      (*y)[i] += at(i, i) * x[i];
      for (int j = i + 1; j <= std::min(n - 1, i + kBand); ++j) {
        (*y)[i] += at(i, j) * x[j];
        (*y)[j] += at(i, j) * x[i];
      }
    }
  }
};

// In place: A = U^T U (U upper, same band). False when A is not positive definite. Rows with
// the whole band inside the matrix take a path with constant trip counts (unrolled by the
// compiler); the operations and their order are the same on both paths.
bool Factorise(Band* m) {
  const int n = m->n;
  double* a = m->a.data();
  auto at = [a](int i, int j) -> double& { return a[static_cast<std::size_t>(i) * kStride + (j - i)]; };
  for (int i = 0; i < n; ++i) {
    const bool interior = i >= kBand && i + kBand < n;
    double s = at(i, i);
    if (interior) {
      for (int t = 0; t < kBand; ++t) {
        const int k = i - kBand + t;
        s -= at(k, i) * at(k, i);
      }
    } else {
      for (int k = std::max(0, i - kBand); k < i; ++k) s -= at(k, i) * at(k, i);
    }
    if (!(s > 0.0) || !std::isfinite(s)) return false;
    const double d = std::sqrt(s), inverse = 1.0 / d;
    at(i, i) = d;
    if (interior) {
      for (int o = 1; o <= kBand; ++o) {
        const int j = i + o;
        double t = at(i, j);
        for (int q = 0; q < kBand - o; ++q) {
          const int k = j - kBand + q;
          t -= at(k, i) * at(k, j);
        }
        at(i, j) = t * inverse;
      }
    } else {
      for (int j = i + 1; j <= std::min(n - 1, i + kBand); ++j) {
        double t = at(i, j);
        for (int k = std::max(0, j - kBand); k < i; ++k) t -= at(k, i) * at(k, j);
        at(i, j) = t * inverse;
      }
    }
  }
  return true;
}

// Solves U^T U x = b for the factor of Factorise.
void Solve(const Band& u, Eigen::VectorXd* x) {
  const int n = u.n;
  double* v = x->data();
  for (int i = 0; i < n; ++i) {
    double s = v[i];
    if (i >= kBand) {
      for (int t = 0; t < kBand; ++t) {
        const int k = i - kBand + t;
        s -= u.at(k, i) * v[k];
      }
    } else {
      for (int k = 0; k < i; ++k) s -= u.at(k, i) * v[k];
    }
    v[i] = s / u.at(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = v[i];
    if (i + kBand < n) {
      for (int o = 1; o <= kBand; ++o) s -= u.at(i, i + o) * v[i + o];
    } else {
      for (int j = i + 1; j < n; ++j) s -= u.at(i, j) * v[j];
    }
    v[i] = s / u.at(i, i);
  }
}

class Problem {
 public:
  Problem(const std::vector<ChainTerm>& terms, int free_begin, int free_end)
      : terms_(terms), free_begin_(free_begin), free_end_(free_end) {}

  int size() const { return 2 * (free_end_ - free_begin_); }

  // Cost 1/2 |r|^2 at `points`; with `gradient` and `normal` also J^T r and J^T J (unscaled).
  // False when a term cannot be evaluated or is not finite.
  bool Evaluate(const Eigen::Matrix2Xd& points, double* cost, Eigen::VectorXd* gradient,
                Band* normal) const {
    *cost = 0.0;
    const bool with_jacobian = gradient != nullptr;
    const bool have_linear = !linear_.a.empty();
    if (with_jacobian) {
      gradient->setZero(size());
      if (have_linear) {
        *normal = linear_;
      } else {
        normal->Reset(size());
        linear_.Reset(size());
      }
    }
    double residuals[4];
    double jacobian_storage[4][8];
    for (const ChainTerm& term : terms_) {
      const ceres::CostFunction& f = *term.function;
      const int blocks = static_cast<int>(f.parameter_block_sizes().size());
      const int m = f.num_residuals();
      const double* q[4];
      double* jacobians[4];
      for (int k = 0; k < blocks; ++k) {
        const int index = term.first + k;
        q[k] = points.col(index).data();
        jacobians[k] = index >= free_begin_ && index < free_end_ ? jacobian_storage[k] : nullptr;
      }
      if (!f.Evaluate(q, residuals, with_jacobian ? jacobians : nullptr)) return false;
      for (int r = 0; r < m; ++r) {
        if (!std::isfinite(residuals[r])) return false;
        *cost += 0.5 * residuals[r] * residuals[r];
      }
      if (!with_jacobian) continue;
      for (int r = 0; r < m; ++r) {
        int index[8];
        double value[8];
        int count = 0;
        for (int k = 0; k < blocks; ++k) {
          if (jacobians[k] == nullptr) continue;
          const int base = 2 * (term.first + k - free_begin_);
          for (int d = 0; d < 2; ++d) {
            const double v = jacobians[k][r * 2 + d];
            if (!std::isfinite(v)) return false;
            if (v == 0.0) continue;  // inactive hinge terms: nothing to add
            index[count] = base + d;
            value[count] = v;
            ++count;
          }
        }
        for (int a = 0; a < count; ++a) (*gradient)[index[a]] += value[a] * residuals[r];
        if (term.linear && have_linear) continue;  // already in linear_
        Band* target = term.linear ? &linear_ : normal;
        for (int a = 0; a < count; ++a) {
          for (int b = a; b < count; ++b) target->at(index[a], index[b]) += value[a] * value[b];
        }
      }
    }
    if (with_jacobian && !have_linear) {
      for (std::size_t k = 0; k < linear_.a.size(); ++k) normal->a[k] += linear_.a[k];
      if (linear_.a.empty()) linear_.a.assign(1, 0.0);  // (no linear terms: mark as done)
    }
    return std::isfinite(*cost);
  }

 private:
  const std::vector<ChainTerm>& terms_;
  int free_begin_, free_end_;
  mutable Band linear_;  // J^T J of the linear terms, from the first Jacobian evaluation
};

}  // namespace

ChainLeastSquaresSummary SolveChainLeastSquares(const std::vector<ChainTerm>& terms,
                                                int free_begin, int free_end,
                                                const ChainLeastSquaresOptions& options,
                                                Eigen::Matrix2Xd* points) {
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  ChainLeastSquaresSummary summary;
  free_begin = std::max(free_begin, 0);
  free_end = std::min(free_end, static_cast<int>(points->cols()));
  const Problem problem(terms, free_begin, std::max(free_begin, free_end));
  const int n = problem.size();
  Eigen::Matrix2Xd& x = *points;
  double cost = 0.0;
  Eigen::VectorXd gradient;
  Band normal;
  summary.iterations = 1;
  if (!problem.Evaluate(x, &cost, &gradient, &normal)) {
    summary.status = SolverStatus::kNumericalFailure;
    summary.message = "a residual is not finite at the start";
    return summary;
  }
  summary.initial_cost = summary.final_cost = cost;
  summary.status = SolverStatus::kIterationLimit;
  if (n == 0) {
    summary.status = SolverStatus::kNotRun;
    summary.message = "no free points";
    return summary;
  }
  // Jacobi scaling, fixed at the start.
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale[i] = 1.0 / (1.0 + std::sqrt(std::max(0.0, normal.at(i, i))));
  auto scaled = [&](Band* h, Eigen::VectorXd* g) {
    for (int i = 0; i < n; ++i) {
      (*g)[i] *= scale[i];
      for (int j = i; j <= std::min(n - 1, i + kBand); ++j) h->at(i, j) *= scale[i] * scale[j];
    }
  };
  scaled(&normal, &gradient);
  double radius = 1e4, decrease = 2.0;
  Band system;
  Eigen::VectorXd step(n), model(n);
  Eigen::Matrix2Xd candidate = x;
  summary.message = "maximum iterations";
  for (int trial = 0; trial < options.max_iterations; ++trial) {
    // Gradient of F in the original variables: J^T r = scaled gradient / scale.
    double gradient_max = 0.0;
    for (int i = 0; i < n; ++i) gradient_max = std::max(gradient_max, std::abs(gradient[i] / scale[i]));
    if (gradient_max <= options.gradient_tolerance) {
      summary.status = SolverStatus::kConverged;
      summary.message = "gradient tolerance";
      break;
    }
    if (elapsed() > options.max_seconds) {
      summary.status = SolverStatus::kTimeLimit;
      summary.message = "time limit";
      break;
    }
    ++summary.iterations;
    system = normal;
    for (int i = 0; i < n; ++i) {
      system.at(i, i) += std::clamp(normal.at(i, i), 1e-6, 1e32) / radius;
    }
    bool valid = Factorise(&system);
    double model_decrease = 0.0;
    if (valid) {
      step = -gradient;
      Solve(system, &step);
      normal.Multiply(step, &model);
      model_decrease = -(gradient.dot(step) + 0.5 * step.dot(model));
      valid = step.allFinite() && model_decrease > 0.0;
    }
    double candidate_cost = 0.0;
    if (valid) {
      double step_norm = 0.0, x_norm = 0.0;
      candidate = x;
      for (int i = 0; i < n; ++i) {
        const int col = free_begin + i / 2, row = i % 2;
        const double dx = scale[i] * step[i];
        candidate(row, col) += dx;
        step_norm += dx * dx;
        x_norm += x(row, col) * x(row, col);
      }
      if (std::sqrt(step_norm) <= 1e-8 * (std::sqrt(x_norm) + 1e-8)) {
        summary.status = SolverStatus::kConverged;
        summary.message = "parameter tolerance";
        break;
      }
      valid = problem.Evaluate(candidate, &candidate_cost, nullptr, nullptr);
    }
    const double gain = valid ? (cost - candidate_cost) / model_decrease : -1.0;
    if (valid && gain > 1e-3) {
      const double change = cost - candidate_cost;
      x = candidate;
      ++summary.steps_taken;
      const bool converged = std::abs(change) <= options.function_tolerance * cost;
      cost = candidate_cost;
      if (converged) {
        summary.status = SolverStatus::kConverged;
        summary.message = "function tolerance";
        break;
      }
      if (!problem.Evaluate(x, &cost, &gradient, &normal)) {  // not expected: cost was finite
        summary.status = SolverStatus::kNumericalFailure;
        summary.message = "a Jacobian is not finite";
        break;
      }
      scaled(&normal, &gradient);
      radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3)));
      decrease = 2.0;
    } else {
      radius /= decrease;
      decrease *= 2.0;
      if (radius < 1e-32) {
        summary.status = SolverStatus::kConverged;
        summary.message = "trust region collapsed";
        break;
      }
    }
  }
  summary.final_cost = cost;
  return summary;
}

}  // namespace stwp
