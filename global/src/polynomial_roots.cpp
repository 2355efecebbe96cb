#include "stwp/global/polynomial_roots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp {
namespace {

// Horner evaluation of c[0..n] at x, with the magnitude sum |c_i||x|^i for a rounding scale.
double Evaluate(const double* c, int n, double x, double* scale) {
  double value = c[n];
  double magnitude = std::abs(c[n]);
  const double ax = std::abs(x);
  for (int i = n - 1; i >= 0; --i) {
    value = value * x + c[i];
    magnitude = magnitude * ax + std::abs(c[i]);
  }
  if (scale != nullptr) *scale = magnitude;
  return value;
}

double EvaluateDerivative(const double* c, int n, double x) {
  double value = n * c[n];
  for (int i = n - 1; i >= 1; --i) value = value * x + i * c[i];
  return value;
}

// One root of c in [lo, hi], where c(lo) and c(hi) have strictly opposite signs.
double BracketedRoot(const double* c, int n, double lo, double hi, double f_lo) {
  double x = 0.5 * (lo + hi);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double f = Evaluate(c, n, x, nullptr);
    if (f == 0.0) return x;
    if ((f < 0.0) == (f_lo < 0.0)) {
      lo = x;
      f_lo = f;
    } else {
      hi = x;
    }
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(x))) {
      break;
    }
    const double df = EvaluateDerivative(c, n, x);
    double next = (df != 0.0) ? x - f / df : lo - 1.0;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    x = next;
  }
  return x;
}

int Roots(const double* c_in, int degree, double* roots) {
  // Drop leading zeros.
  int n = degree;
  double max_abs = 0.0;
  for (int i = 0; i <= degree; ++i) max_abs = std::max(max_abs, std::abs(c_in[i]));
  if (max_abs == 0.0) return 0;
  while (n > 0 && std::abs(c_in[n]) <= 1e-14 * max_abs) --n;
  if (n == 0) return 0;
  // Normalise so the leading coefficient is 1 (keeps the scale test meaningful).
  double c[kMaxRootFinderDegree + 1];
  for (int i = 0; i <= n; ++i) c[i] = c_in[i] / c_in[n];
  if (n == 1) {
    roots[0] = -c[0];
    return 1;
  }
  if (n == 2) {
    const double b = c[1], q = c[0];
    const double disc = b * b - 4.0 * q;
    // Rounding in the discriminant is about eps (b^2 + 4|q|): within it, a double root.
    const double disc_tol =
        16.0 * std::numeric_limits<double>::epsilon() * (b * b + 4.0 * std::abs(q));
    if (disc < -disc_tol) return 0;
    if (disc <= disc_tol) {
      roots[0] = -0.5 * b;
      return 1;
    }
    // Numerically stable pair.
    const double s = std::sqrt(disc);
    const double t = -0.5 * (b + (b >= 0.0 ? s : -s));
    double r0 = t, r1 = (t != 0.0) ? q / t : 0.0;
    if (r0 > r1) std::swap(r0, r1);
    roots[0] = r0;
    roots[1] = r1;
    return r0 == r1 ? 1 : 2;
  }
  // Critical points from the derivative.
  double d[kMaxRootFinderDegree];
  for (int i = 1; i <= n; ++i) d[i - 1] = i * c[i];
  double critical[kMaxRootFinderDegree];
  const int num_critical = Roots(d, n - 1, critical);
  // Cauchy bound on the roots' magnitude.
  double bound = 0.0;
  for (int i = 0; i < n; ++i) bound = std::max(bound, std::abs(c[i]));
  bound += 1.0;
  double points[kMaxRootFinderDegree + 2];
  int num_points = 0;
  points[num_points++] = -bound;
  for (int i = 0; i < num_critical; ++i) {
    if (critical[i] > -bound && critical[i] < bound) points[num_points++] = critical[i];
  }
  points[num_points++] = bound;

  int count = 0;
  // A root next to the previous one is the same (multiple) root when the polynomial is zero
  // to rounding half-way between them too.
  auto add = [&](double r) {
    if (count > 0) {
      const double previous = roots[count - 1];
      if (std::abs(r - previous) <= 1e-12 * std::max(1.0, std::abs(r))) return;
      double mid_scale = 0.0;
      const double mid = Evaluate(c, n, 0.5 * (r + previous), &mid_scale);
      if (std::abs(mid) <= 64.0 * std::numeric_limits<double>::epsilon() * mid_scale) {
        roots[count - 1] = 0.5 * (r + previous);
        return;
      }
    }
    roots[count++] = r;
  };
  double scale = 0.0;
  double f_prev = Evaluate(c, n, points[0], &scale);
  for (int k = 1; k < num_points; ++k) {
    const double x = points[k];
    const double f = Evaluate(c, n, x, &scale);
    const bool is_critical = k < num_points - 1;
    const bool touches =
        is_critical && std::abs(f) <= 64.0 * std::numeric_limits<double>::epsilon() * scale;
    if (!touches && f_prev != 0.0 && (f < 0.0) != (f_prev < 0.0)) {
      add(BracketedRoot(c, n, points[k - 1], x, f_prev));
    }
    if (touches || f == 0.0) {
      add(x);
      // Treat the value as exactly zero so the next piece's sign test starts cleanly.
      f_prev = 0.0;
      continue;
    }
    f_prev = f;
  }
  return count;
}

}  // namespace

int RealPolynomialRoots(const double* coefficients, int degree, double* roots) {
  if (degree < 0 || degree > kMaxRootFinderDegree) return -1;
  for (int i = 0; i <= degree; ++i) {
    if (!std::isfinite(coefficients[i])) return -1;
  }
  return Roots(coefficients, degree, roots);
}

std::vector<double> RealPolynomialRoots(const std::vector<double>& coefficients) {
  if (coefficients.empty()) return {};
  double roots[kMaxRootFinderDegree];
  const int n =
      RealPolynomialRoots(coefficients.data(), static_cast<int>(coefficients.size()) - 1, roots);
  if (n <= 0) return {};
  return std::vector<double>(roots, roots + n);
}

}  // namespace stwp
