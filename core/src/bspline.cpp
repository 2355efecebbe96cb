#include "stwp/core/bspline.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseQR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

constexpr const char* kSource = "<bspline>";
constexpr int kStackPoints = 16;  // de Boor work buffer on the stack up to degree 15

void RequireFinitePositive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw InputError(kSource, field, FormatNumber(value), "must be finite and > 0");
  }
}

std::string FormatVec(const Vec2& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + "]";
}

void RequireFiniteVec(const Vec2& v, const std::string& field) {
  if (!v.allFinite()) throw InputError(kSource, field, FormatVec(v), "must be finite");
}

// The `order`-th derivative, at local parameter u in [0, 1] of segment k, of the degree-p
// spline with control points q and knot span ts. Derivative control points of order d are the
// d-th forward differences divided by ts^d; segment k of the derivative spline uses
// Q_k..Q_{k+p} of the original, so only those p+1 points are touched.
Vec2 EvaluateSegment(const Eigen::Matrix2Xd& q, int p, double ts, int k, double u, int order) {
  Vec2 stack_buf[kStackPoints];
  std::vector<Vec2> heap_buf;
  Vec2* d = stack_buf;
  if (p + 1 > kStackPoints) {
    heap_buf.resize(p + 1);
    d = heap_buf.data();
  }
  // Copy Q_k..Q_{k+p}; d[0] is written first on every path (p >= 0), which GCC cannot see.
  d[0] = q.col(k);
  for (int j = 1; j <= p; ++j) d[j] = q.col(k + j);
  // Forward differences: after `order` passes d[0..p-order] hold the derivative's points.
  for (int r = 1; r <= order; ++r) {
    for (int j = 0; j <= p - r; ++j) d[j] = (d[j + 1] - d[j]) / ts;
  }
  const int deg = p - order;
  if (deg == 3) {
    // Closed-form uniform cubic basis (the matrix form of the de Boor recursion).
    const double u2 = u * u, u3 = u2 * u, w = 1.0 - u;
    return (w * w * w * d[0] + (3.0 * u3 - 6.0 * u2 + 4.0) * d[1] +
            (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) * d[2] + u3 * d[3]) /
           6.0;
  }
  // de Boor on uniform knots: with local knots t_m = m - deg (segment [0, 1]) the blend
  // factor of level r for point j is (u + deg - j) / (deg + 1 - r).
  for (int r = 1; r <= deg; ++r) {
    for (int j = deg; j >= r; --j) {
      const double alpha = (u + deg - j) / (deg + 1 - r);
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[deg];
}

}  // namespace

std::array<double, 4> CubicBasis(double u) {
  const double u2 = u * u, u3 = u2 * u, m = 1.0 - u;
  return {m * m * m / 6.0, (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0,
          (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0, u3 / 6.0};
}

bool BsplineFitOptions::IsValid(std::string* error) const {
  const struct {
    const char* name;
    double value;
  } fields[] = {{"position_weight", position_weight}, {"boundary_weight", boundary_weight}};
  for (const auto& f : fields) {
    if (!Positive(f.value, std::string("BsplineFitOptions::") + f.name, error)) return false;
  }
  return true;
}

UniformBspline::UniformBspline(Eigen::Matrix2Xd control_points, int degree, double ts)
    : control_points_(std::move(control_points)), degree_(degree), ts_(ts) {
  if (degree_ < 0) {
    throw InputError(kSource, "degree", std::to_string(degree_), "must be >= 0");
  }
  if (control_points_.cols() < degree_ + 1) {
    throw InputError(kSource, "control_points", std::to_string(control_points_.cols()) + " points",
                     "a degree-" + std::to_string(degree_) + " spline needs at least " +
                         std::to_string(degree_ + 1));
  }
  RequireFinitePositive(ts_, "ts");
  for (int i = 0; i < control_points_.cols(); ++i) {
    RequireFiniteVec(control_points_.col(i), "control_points[" + std::to_string(i) + "]");
  }
}

namespace {
// Segment index and local parameter of t for a spline with `segments` segments.
void Locate(double t, double ts, int segments, int* k, double* u) {
  if (std::isnan(t)) throw InputError(kSource, "t", "nan", "evaluation time must not be NaN");
  const double duration = segments * ts;
  t = std::clamp(t, 0.0, duration);
  const double x = t / ts;
  int seg = static_cast<int>(std::floor(x));
  seg = std::clamp(seg, 0, segments - 1);
  *k = seg;
  *u = std::clamp(x - seg, 0.0, 1.0);
}
}  // namespace

Vec2 UniformBspline::Evaluate(double t) const {
  if (empty()) throw std::logic_error("UniformBspline::Evaluate on an empty spline");
  int k = 0;
  double u = 0.0;
  Locate(t, ts_, num_control_points() - degree_, &k, &u);
  return EvaluateSegment(control_points_, degree_, ts_, k, u, 0);
}

Vec2 UniformBspline::Velocity(double t) const {
  if (empty() || degree_ < 1) {
    throw std::logic_error("UniformBspline::Velocity needs a non-empty spline of degree >= 1");
  }
  int k = 0;
  double u = 0.0;
  Locate(t, ts_, num_control_points() - degree_, &k, &u);
  return EvaluateSegment(control_points_, degree_, ts_, k, u, 1);
}

Vec2 UniformBspline::Acceleration(double t) const {
  if (empty() || degree_ < 2) {
    throw std::logic_error("UniformBspline::Acceleration needs a non-empty spline of degree >= 2");
  }
  int k = 0;
  double u = 0.0;
  Locate(t, ts_, num_control_points() - degree_, &k, &u);
  return EvaluateSegment(control_points_, degree_, ts_, k, u, 2);
}

UniformBspline UniformBspline::Derivative() const {
  if (empty() || degree_ < 1) {
    throw std::logic_error("UniformBspline::Derivative needs a non-empty spline of degree >= 1");
  }
  const int n = num_control_points();
  Eigen::Matrix2Xd d(2, n - 1);
  for (int i = 0; i + 1 < n; ++i)
    d.col(i) = (control_points_.col(i + 1) - control_points_.col(i)) / ts_;
  return UniformBspline(std::move(d), degree_ - 1, ts_);
}

std::vector<Vec2> UniformBspline::Sample(double dt) const {
  if (empty()) throw std::logic_error("UniformBspline::Sample on an empty spline");
  RequireFinitePositive(dt, "dt");
  const double T = duration();
  constexpr double kMaxSamples = 1e7;
  if (T / dt > kMaxSamples) {
    throw InputError(kSource, "dt", FormatNumber(dt),
                     "would give more than 1e7 samples over duration " + FormatNumber(T));
  }
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(T / dt) + 2);
  for (long i = 0;; ++i) {
    const double t = static_cast<double>(i) * dt;
    if (t >= T - 1e-9 * dt) break;
    out.push_back(Evaluate(t));
  }
  out.push_back(Evaluate(T));
  return out;
}

void UniformBspline::SetTs(double ts) {
  RequireFinitePositive(ts, "ts");
  ts_ = ts;
}

double UniformBspline::MaxVelocityControlNorm() const {
  if (empty() || degree_ < 1) {
    throw std::logic_error("UniformBspline::MaxVelocityControlNorm needs degree >= 1");
  }
  double best = 0.0;
  for (int i = 0; i + 1 < num_control_points(); ++i) {
    best = std::max(best, (control_points_.col(i + 1) - control_points_.col(i)).norm() / ts_);
  }
  return best;
}

double UniformBspline::MaxAccelerationControlNorm() const {
  if (empty() || degree_ < 2) {
    throw std::logic_error("UniformBspline::MaxAccelerationControlNorm needs degree >= 2");
  }
  double best = 0.0;
  for (int i = 0; i + 2 < num_control_points(); ++i) {
    const Vec2 a =
        control_points_.col(i + 2) - 2.0 * control_points_.col(i + 1) + control_points_.col(i);
    best = std::max(best, a.norm() / (ts_ * ts_));
  }
  return best;
}

double UniformBspline::RetimeToLimits(double v_max, double a_max) {
  RequireFinitePositive(v_max, "v_max");
  RequireFinitePositive(a_max, "a_max");
  const double v = MaxVelocityControlNorm();
  const double a = MaxAccelerationControlNorm();
  // Stretching ts by k scales velocity control points by 1/k and acceleration ones by 1/k^2.
  double k = std::max({1.0, v / v_max, std::sqrt(a / a_max)});
  if (k == 1.0) return 1.0;
  const double ts0 = ts_;
  ts_ = ts0 * k;
  // Rounding can leave a norm one ulp above its limit; stretch a hair more until it is not.
  for (int guard = 0;
       guard < 64 && (MaxVelocityControlNorm() > v_max || MaxAccelerationControlNorm() > a_max);
       ++guard) {
    k *= 1.0 + 4.0 * std::numeric_limits<double>::epsilon();
    ts_ = ts0 * k;
  }
  return k;
}

UniformBspline UniformBspline::FitCubic(const std::vector<Vec2>& points, double ts, const Vec2& v0,
                                        const Vec2& v1, const Vec2& a0, const Vec2& a1) {
  return FitCubic(points, ts, v0, v1, a0, a1, BsplineFitOptions());
}

UniformBspline UniformBspline::FitCubic(const std::vector<Vec2>& points, double ts, const Vec2& v0,
                                        const Vec2& v1, const Vec2& a0, const Vec2& a1,
                                        const BsplineFitOptions& options) {
  ValidateOrThrow(options, kSource, "options");
  const int K = static_cast<int>(points.size());
  if (K < 2) {
    throw InputError(kSource, "points", std::to_string(K) + " points",
                     "a cubic fit needs at least 2 points");
  }
  RequireFinitePositive(ts, "ts");
  for (int k = 0; k < K; ++k) RequireFiniteVec(points[k], "points[" + std::to_string(k) + "]");
  RequireFiniteVec(v0, "v0");
  RequireFiniteVec(v1, "v1");
  RequireFiniteVec(a0, "a0");
  RequireFiniteVec(a1, "a1");

  // Unknowns Q_0..Q_{K+1}; rows: K positions at the knots, then v0, v1, a0, a1.
  const int n = K + 2, rows = K + 4;
  const double wp = options.position_weight, wb = options.boundary_weight;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(3 * rows);
  Eigen::MatrixX2d rhs(rows, 2);
  for (int k = 0; k < K; ++k) {
    trip.emplace_back(k, k, wp / 6.0);
    trip.emplace_back(k, k + 1, wp * 4.0 / 6.0);
    trip.emplace_back(k, k + 2, wp / 6.0);
    rhs.row(k) = wp * points[k].transpose();
  }
  const double iv = wb / (2.0 * ts), ia = wb / (ts * ts);
  trip.emplace_back(K, 0, -iv);
  trip.emplace_back(K, 2, iv);
  rhs.row(K) = wb * v0.transpose();
  trip.emplace_back(K + 1, K - 1, -iv);
  trip.emplace_back(K + 1, K + 1, iv);
  rhs.row(K + 1) = wb * v1.transpose();
  trip.emplace_back(K + 2, 0, ia);
  trip.emplace_back(K + 2, 1, -2.0 * ia);
  trip.emplace_back(K + 2, 2, ia);
  rhs.row(K + 2) = wb * a0.transpose();
  trip.emplace_back(K + 3, K - 1, ia);
  trip.emplace_back(K + 3, K, -2.0 * ia);
  trip.emplace_back(K + 3, K + 1, ia);
  rhs.row(K + 3) = wb * a1.transpose();

  Eigen::SparseMatrix<double> A(rows, n);
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();
  Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
  qr.compute(A);
  // The position rows with v0 and a0 always have full column rank (docs/core-model.md), so a
  // failure here means the numbers overflowed.
  if (qr.info() != Eigen::Success || qr.rank() < n) {
    throw InputError(kSource, "points", std::to_string(K) + " points",
                     "least-squares system is rank deficient (ts or coordinates too extreme)");
  }
  const Eigen::MatrixX2d sol = qr.solve(rhs);
  if (qr.info() != Eigen::Success || !sol.allFinite()) {
    throw InputError(kSource, "points", std::to_string(K) + " points",
                     "least-squares solve failed (ts or coordinates too extreme)");
  }
  return UniformBspline(sol.transpose(), 3, ts);
}

}  // namespace stwp
