#pragma once
// Interval estimates of the main experiment's report: Wilson intervals for rates, Student-t
// intervals for means, and paired comparisons of two arms on the same scenarios (Newcombe's
// interval for the difference of paired proportions, McNemar's exact test). See
// docs/experiments.md, "Statistics".
#include <vector>

namespace stwp::experiments {

/// A two-sided interval; both ends NaN when it is undefined (no data).
struct Interval {
  double low = 0.0, high = 0.0;
};

/// z of a two-sided 95 % normal interval.
constexpr double kZ95 = 1.959963984540054;

/// Wilson score interval of k successes in n trials (z = 1.96); [0, 1] for n = 0.
Interval WilsonInterval(int k, int n, double z = kZ95);

/// Regularized incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
double RegularizedIncompleteBeta(double x, double a, double b);
/// CDF of Student's t distribution with df > 0 degrees of freedom.
double StudentTCdf(double t, double df);
/// The q-quantile of Student's t (q in (0, 1), df > 0), by bisection on StudentTCdf.
double StudentTQuantile(double q, double df);

/// A mean with its two-sided 95 % Student-t interval mean ± t(0.975, n - 1) s / sqrt(n).
/// n = 0: mean and interval NaN; n = 1: the interval is NaN (no spread to estimate).
struct MeanEstimate {
  int n = 0;
  double mean = 0.0;
  Interval ci;
};
MeanEstimate MeanWithInterval(const std::vector<double>& values);

/// Two arms A and B run on the same n scenarios: the 2 x 2 table of their outcomes.
struct PairedCounts {
  int both = 0;     ///< A and B succeeded
  int a_only = 0;   ///< A succeeded, B failed
  int b_only = 0;   ///< A failed, B succeeded
  int neither = 0;  ///< both failed
  int n() const { return both + a_only + b_only + neither; }
  void Add(bool a, bool b) { ++(a ? (b ? both : a_only) : (b ? b_only : neither)); }
};

/// The difference of the success rates p_A - p_B = (a_only - b_only) / n with Newcombe's
/// (1998) method 10 interval for paired proportions (Wilson intervals of both rates combined
/// with the phi correlation of the pairs, phi's numerator continuity-corrected), and the
/// two-sided exact McNemar p-value (binomial test of a_only against b_only at 1/2).
struct PairedComparison {
  PairedCounts counts;
  double rate_a = 0.0, rate_b = 0.0, difference = 0.0;
  Interval ci;  ///< NaN for n = 0
  double p_value = 1.0;
};
PairedComparison ComparePaired(const PairedCounts& counts, double z = kZ95);
/// Two-sided exact McNemar p-value for b and c discordant pairs: min(1, 2 P(X <= min(b, c)))
/// with X ~ Binomial(b + c, 1/2); 1 when b + c = 0.
double McNemarExactP(int b, int c);

}  // namespace stwp::experiments
