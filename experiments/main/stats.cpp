#include "stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp::experiments {

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}

Interval WilsonInterval(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

/// The continued fraction of I_x(a, b) (converges fast for x < (a + 1) / (a + b + 2)),
/// evaluated with the modified Lentz method.
double BetaContinuedFraction(double x, double a, double b) {
  const double tiny = 1e-300, eps = 1e-15;
  double f = tiny, c = f, d = 0.0;
  for (int j = 0; j < 10000; ++j) {
    // Numerators: 1, then d_1, d_2, ... with d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m))
    // and d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)); denominators all 1.
    double num = 1.0;
    if (j > 0) {
      const int m = j / 2;
      num = j % 2 == 0 ? m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
                       : -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
    }
    d = 1.0 + num * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = c * d;
    f *= delta;
    if (std::abs(delta - 1.0) < eps) break;
  }
  return f;
}

}  // namespace

double RegularizedIncompleteBeta(double x, double a, double b) {
  if (!(x > 0.0)) return 0.0;
  if (!(x < 1.0)) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0))
    return std::exp(log_front) * BetaContinuedFraction(x, a, b) / a;
  return 1.0 - std::exp(log_front) * BetaContinuedFraction(1.0 - x, b, a) / b;
}

double StudentTCdf(double t, double df) {
  if (std::isnan(t) || !(df > 0.0)) return kNaN;
  const double tail = 0.5 * RegularizedIncompleteBeta(df / (df + t * t), df / 2.0, 0.5);
  return t > 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double q, double df) {
  if (!(q > 0.0 && q < 1.0) || !(df > 0.0)) return kNaN;
  if (q == 0.5) return 0.0;
  if (q < 0.5) return -StudentTQuantile(1.0 - q, df);
  double lo = 0.0, hi = 1.0;
  while (StudentTCdf(hi, df) < q && hi < 1e12) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (StudentTCdf(mid, df) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

MeanEstimate MeanWithInterval(const std::vector<double>& values) {
  MeanEstimate m;
  m.n = static_cast<int>(values.size());
  if (m.n == 0) {
    m.mean = kNaN;
    m.ci = {kNaN, kNaN};
    return m;
  }
  double sum = 0.0;
  for (double x : values) sum += x;
  m.mean = sum / m.n;
  if (m.n == 1) {
    m.ci = {kNaN, kNaN};
    return m;
  }
  double ss = 0.0;
  for (double x : values) ss += (x - m.mean) * (x - m.mean);
  const double half = StudentTQuantile(0.975, m.n - 1.0) * std::sqrt(ss / (m.n - 1.0) / m.n);
  m.ci = {m.mean - half, m.mean + half};
  return m;
}

double McNemarExactP(int b, int c) {
  const int m = b + c;
  if (m <= 0) return 1.0;
  const int k = std::min(b, c);
  // P(X <= k) for X ~ Binomial(m, 1/2), summed in log space (m may be large).
  double tail = 0.0;
  for (int i = 0; i <= k; ++i) {
    tail += std::exp(std::lgamma(m + 1.0) - std::lgamma(i + 1.0) - std::lgamma(m - i + 1.0) -
                     m * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

PairedComparison ComparePaired(const PairedCounts& k, double z) {
  PairedComparison out;
  out.counts = k;
  const int n = k.n();
  out.p_value = McNemarExactP(k.a_only, k.b_only);
  if (n == 0) {
    out.rate_a = out.rate_b = out.difference = kNaN;
    out.ci = {kNaN, kNaN};
    return out;
  }
  const int succ_a = k.both + k.a_only, succ_b = k.both + k.b_only;
  out.rate_a = static_cast<double>(succ_a) / n;
  out.rate_b = static_cast<double>(succ_b) / n;
  out.difference = out.rate_a - out.rate_b;
  const Interval wa = WilsonInterval(succ_a, n, z), wb = WilsonInterval(succ_b, n, z);
  // phi of the 2 x 2 table, numerator corrected as in Newcombe (1998), method 10:
  // max(AD - BC - n/2, 0) when AD > BC, AD - BC when AD < BC; 0 when a margin is empty.
  const double ad_bc =
      static_cast<double>(k.both) * k.neither - static_cast<double>(k.a_only) * k.b_only;
  const double margins = static_cast<double>(succ_a) * (n - succ_a) * succ_b * (n - succ_b);
  double phi = 0.0;
  if (margins > 0.0) {
    const double num = ad_bc > 0.0 ? std::max(ad_bc - n / 2.0, 0.0) : ad_bc;
    phi = num / std::sqrt(margins);
  }
  const double da = out.rate_a - wa.low, ua = wa.high - out.rate_a;
  const double db = out.rate_b - wb.low, ub = wb.high - out.rate_b;
  const double lower = std::sqrt(std::max(0.0, da * da - 2.0 * phi * da * ub + ub * ub));
  const double upper = std::sqrt(std::max(0.0, db * db - 2.0 * phi * db * ua + ua * ua));
  out.ci = {std::max(-1.0, out.difference - lower), std::min(1.0, out.difference + upper)};
  return out;
}

}  // namespace stwp::experiments
