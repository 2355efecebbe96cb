#include "stwp/core/bspline.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "stwp/core/random.hpp"

namespace stwp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Matrix2Xd RandomControlPoints(int n, std::uint64_t episode, double scale = 3.0) {
  auto rng = MakeRng(7, episode, "bspline_test");
  Eigen::Matrix2Xd q(2, n);
  for (int i = 0; i < n; ++i) {
    q(0, i) = UniformReal(rng, -scale, scale);
    q(1, i) = UniformReal(rng, -scale, scale);
  }
  return q;
}

TEST(UniformBsplineTest, RejectsBadConstruction) {
  EXPECT_THROW(UniformBspline(RandomControlPoints(3, 0), 3, 0.1), InputError);  // < p+1 pts
  EXPECT_THROW(UniformBspline(RandomControlPoints(5, 0), -1, 0.1), InputError);
  EXPECT_THROW(UniformBspline(RandomControlPoints(5, 0), 3, 0.0), InputError);
  EXPECT_THROW(UniformBspline(RandomControlPoints(5, 0), 3, -0.2), InputError);
  EXPECT_THROW(UniformBspline(RandomControlPoints(5, 0), 3, kNaN), InputError);
  EXPECT_THROW(UniformBspline(RandomControlPoints(5, 0), 3, kInf), InputError);
  Eigen::Matrix2Xd q = RandomControlPoints(5, 0);
  q(1, 2) = kNaN;
  try {
    UniformBspline s(q, 3, 0.1);
    FAIL() << "NaN control point accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "control_points[2]");
  }
  EXPECT_NO_THROW(UniformBspline(RandomControlPoints(4, 0), 3, 0.1));
}

TEST(UniformBsplineTest, EmptySplineAndNanTimeAreErrors) {
  UniformBspline empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_THROW(empty.Evaluate(0.0), std::logic_error);
  UniformBspline s(RandomControlPoints(6, 1), 3, 0.2);
  EXPECT_THROW(s.Evaluate(kNaN), InputError);
}

TEST(UniformBsplineTest, CubicKnotValuesMatchClosedForm) {
  const double ts = 0.3;
  const Eigen::Matrix2Xd q = RandomControlPoints(9, 2);
  UniformBspline s(q, 3, ts);
  EXPECT_NEAR(s.duration(), 6 * ts, 1e-15);
  for (int k = 0; k + 2 < q.cols(); ++k) {
    const double t = k * ts;
    const Vec2 p = (q.col(k) + 4.0 * q.col(k + 1) + q.col(k + 2)) / 6.0;
    const Vec2 v = (q.col(k + 2) - q.col(k)) / (2.0 * ts);
    const Vec2 a = (q.col(k) - 2.0 * q.col(k + 1) + q.col(k + 2)) / (ts * ts);
    EXPECT_LT((s.Evaluate(t) - p).norm(), 1e-12) << "k=" << k;
    EXPECT_LT((s.Velocity(t) - v).norm(), 1e-10) << "k=" << k;
    EXPECT_LT((s.Acceleration(t) - a).norm(), 1e-9) << "k=" << k;
  }
}

TEST(UniformBsplineTest, CubicBasisIsAPartitionOfUnityAndEvaluatesTheSpline) {
  for (double u : {0.0, 0.25, 0.5, 1.0}) {
    const std::array<double, 4> b = CubicBasis(u);
    EXPECT_NEAR(b[0] + b[1] + b[2] + b[3], 1.0, 1e-15);
    for (double bk : b) EXPECT_GE(bk, 0.0);
  }
  const std::array<double, 4> b0 = CubicBasis(0.0);
  EXPECT_NEAR(b0[0], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(b0[1], 4.0 / 6.0, 1e-15);
  EXPECT_NEAR(b0[2], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(b0[3], 0.0, 1e-15);
  // sum_k b_k(u) Q_{s+k} is the spline on segment s, for every segment and parameter.
  auto rng = MakeRng(5, 0, "cubic-basis");
  Eigen::Matrix2Xd q(2, 7);
  for (int j = 0; j < q.cols(); ++j) q.col(j) = Vec2(UniformReal(rng, -3, 3), UniformReal(rng, -3, 3));
  const UniformBspline spline(q, 3, 0.4);
  for (int seg = 0; seg < 4; ++seg) {
    for (double u : {0.0, 0.3, 0.77}) {
      const std::array<double, 4> b = CubicBasis(u);
      Vec2 p = Vec2::Zero();
      for (int k = 0; k < 4; ++k) p += b[k] * Vec2(q.col(seg + k));
      EXPECT_LT((p - spline.Evaluate((seg + u) * 0.4)).norm(), 1e-12) << seg << " " << u;
    }
  }
}

TEST(UniformBsplineTest, LinearSplineInterpolatesControlPoints) {
  const Eigen::Matrix2Xd q = RandomControlPoints(5, 3);
  UniformBspline s(q, 1, 0.5);
  for (int k = 0; k < 5; ++k) EXPECT_LT((s.Evaluate(0.5 * k) - q.col(k)).norm(), 1e-12);
  EXPECT_LT((s.Evaluate(0.25) - 0.5 * (q.col(0) + q.col(1))).norm(), 1e-12);
}

TEST(UniformBsplineTest, EvaluationClampsToDomain) {
  UniformBspline s(RandomControlPoints(7, 4), 3, 0.25);
  EXPECT_EQ(s.Evaluate(-5.0), s.Evaluate(0.0));
  EXPECT_EQ(s.Evaluate(s.duration() + 3.0), s.Evaluate(s.duration()));
}

// Partition of unity and the convex-hull property, for several degrees.
TEST(UniformBsplineTest, TranslationInvariantAndInsideControlHullBox) {
  for (int p = 0; p <= 6; ++p) {
    const Eigen::Matrix2Xd q = RandomControlPoints(p + 6, 10 + p);
    UniformBspline s(q, p, 0.2);
    Eigen::Matrix2Xd shifted = q.colwise() + Vec2(10.0, -4.0);
    UniformBspline s2(shifted, p, 0.2);
    const Vec2 lo = q.rowwise().minCoeff(), hi = q.rowwise().maxCoeff();
    for (double t = 0.0; t <= s.duration(); t += 0.013) {
      const Vec2 x = s.Evaluate(t);
      EXPECT_LT((s2.Evaluate(t) - x - Vec2(10.0, -4.0)).norm(), 1e-11) << "p=" << p;
      EXPECT_TRUE((x.array() >= lo.array() - 1e-12).all() &&
                  (x.array() <= hi.array() + 1e-12).all())
          << "p=" << p << " t=" << t;
    }
  }
}

// Velocity/acceleration (and Derivative() splines) equal central finite differences.
class BsplineDegreeTest : public ::testing::TestWithParam<int> {};

TEST_P(BsplineDegreeTest, DerivativesMatchFiniteDifferences) {
  const int p = GetParam();
  const double ts = 0.37;
  UniformBspline s(RandomControlPoints(p + 7, 20 + p), p, ts);
  const UniformBspline d1 = s.Derivative();
  const UniformBspline d2 = d1.Derivative();
  EXPECT_EQ(d1.degree(), p - 1);
  EXPECT_EQ(d1.num_control_points(), s.num_control_points() - 1);
  EXPECT_NEAR(d1.duration(), s.duration(), 1e-15);
  EXPECT_NEAR(d2.duration(), s.duration(), 1e-15);
  const double h = 1e-5;
  int checked = 0;
  for (double t = 0.011; t < s.duration() - 0.011; t += 0.0517) {
    // Stay away from knots so the FD stencil lies in one polynomial piece.
    const double frac = std::fmod(t, ts) / ts;
    if (frac < 1e-3 || frac > 1.0 - 1e-3) continue;
    const Vec2 fd_v = (s.Evaluate(t + h) - s.Evaluate(t - h)) / (2.0 * h);
    const Vec2 fd_a = (s.Evaluate(t + h) - 2.0 * s.Evaluate(t) + s.Evaluate(t - h)) / (h * h);
    const Vec2 fd_a_from_v = (s.Velocity(t + h) - s.Velocity(t - h)) / (2.0 * h);
    EXPECT_LT((s.Velocity(t) - fd_v).norm(), 1e-6 * (1.0 + fd_v.norm())) << "t=" << t;
    EXPECT_LT((s.Acceleration(t) - fd_a_from_v).norm(), 1e-6 * (1.0 + fd_a.norm())) << "t=" << t;
    EXPECT_LT((s.Acceleration(t) - fd_a).norm(), 1e-2 * (1.0 + fd_a.norm())) << "t=" << t;
    EXPECT_LT((d1.Evaluate(t) - s.Velocity(t)).norm(), 1e-9 * (1.0 + fd_v.norm()));
    EXPECT_LT((d2.Evaluate(t) - s.Acceleration(t)).norm(), 1e-9 * (1.0 + fd_a.norm()));
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST_P(BsplineDegreeTest, ContinuityAcrossKnots) {
  // A degree-p spline is C^{p-1}: position and derivatives up to order p-1 agree on both sides
  // of every interior knot.
  const int p = GetParam();
  const double ts = 0.5;
  UniformBspline s(RandomControlPoints(p + 5, 30 + p), p, ts);
  const double e = 1e-9;
  std::vector<UniformBspline> ders{s};
  for (int r = 1; r < p; ++r) ders.push_back(ders.back().Derivative());
  for (int k = 1; k < s.num_control_points() - p; ++k) {
    const double t = k * ts;
    for (std::size_t r = 0; r < ders.size(); ++r) {
      const Vec2 left = ders[r].Evaluate(t - e), right = ders[r].Evaluate(t + e);
      const double scale = 1.0 + ders[r].Evaluate(t).norm();
      EXPECT_LT((left - right).norm(), 1e-5 * scale) << "knot " << k << " order " << r;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Degrees, BsplineDegreeTest, ::testing::Values(2, 3, 4, 5));

TEST(UniformBsplineTest, JerkOfCubicIsPiecewiseConstantThirdDifference) {
  const double ts = 0.4;
  const Eigen::Matrix2Xd q = RandomControlPoints(8, 40);
  UniformBspline s(q, 3, ts);
  const UniformBspline j = s.Derivative().Derivative().Derivative();
  EXPECT_EQ(j.degree(), 0);
  for (int k = 0; k < 5; ++k) {
    const Vec2 expected =
        (q.col(k + 3) - 3.0 * q.col(k + 2) + 3.0 * q.col(k + 1) - q.col(k)) / (ts * ts * ts);
    for (double u : {0.1, 0.5, 0.9}) {
      EXPECT_LT((j.Evaluate((k + u) * ts) - expected).norm(), 1e-9 * (1.0 + expected.norm()));
    }
  }
  EXPECT_THROW(j.Derivative(), std::logic_error);
  EXPECT_THROW(j.MaxVelocityControlNorm(), std::logic_error);
}

TEST(UniformBsplineTest, SampleCoversDomainIncludingEnd) {
  UniformBspline s(RandomControlPoints(10, 50), 3, 0.3);  // duration 2.1
  const std::vector<Vec2> pts = s.Sample(0.25);
  ASSERT_EQ(pts.size(), 10u);  // t = 0, 0.25, ..., 2.0, then 2.1
  EXPECT_EQ(pts.front(), s.Evaluate(0.0));
  EXPECT_EQ(pts[4], s.Evaluate(1.0));
  EXPECT_EQ(pts.back(), s.Evaluate(s.duration()));
  // dt dividing the duration exactly: no duplicate end sample.
  const std::vector<Vec2> exact = s.Sample(0.7);
  EXPECT_EQ(exact.size(), 4u);
  EXPECT_THROW(s.Sample(0.0), InputError);
  EXPECT_THROW(s.Sample(-1.0), InputError);
  EXPECT_THROW(s.Sample(kNaN), InputError);
  EXPECT_THROW(s.Sample(1e-12), InputError);  // would be ~2e12 samples
}

TEST(UniformBsplineTest, SetTsKeepsPathAndScalesSpeed) {
  UniformBspline s(RandomControlPoints(9, 60), 3, 0.2);
  UniformBspline slow = s;
  const double k = 2.5;
  slow.SetTs(0.2 * k);
  EXPECT_NEAR(slow.duration(), k * s.duration(), 1e-12);
  for (double t = 0.0; t <= s.duration(); t += 0.031) {
    EXPECT_LT((slow.Evaluate(k * t) - s.Evaluate(t)).norm(), 1e-11);
    EXPECT_LT((k * slow.Velocity(k * t) - s.Velocity(t)).norm(), 1e-9);
    EXPECT_LT((k * k * slow.Acceleration(k * t) - s.Acceleration(t)).norm(), 1e-7);
  }
  EXPECT_THROW(slow.SetTs(0.0), InputError);
  EXPECT_THROW(slow.SetTs(kInf), InputError);
  EXPECT_DOUBLE_EQ(slow.ts(), 0.2 * k);
}

TEST(UniformBsplineTest, ControlNormsBoundTheCurve) {
  UniformBspline s(RandomControlPoints(12, 70), 3, 0.3);
  const double vmax = s.MaxVelocityControlNorm(), amax = s.MaxAccelerationControlNorm();
  for (double t = 0.0; t <= s.duration(); t += 0.005) {
    EXPECT_LE(s.Velocity(t).norm(), vmax + 1e-9);
    EXPECT_LE(s.Acceleration(t).norm(), amax + 1e-9);
  }
}

TEST(UniformBsplineTest, RetimeToLimitsEndsWithinLimitsAndKeepsPath) {
  for (std::uint64_t ep = 0; ep < 20; ++ep) {
    UniformBspline s(RandomControlPoints(10, 100 + ep, 5.0), 3, 0.1);
    const UniformBspline before = s;
    const double v_lim = 1.0, a_lim = 1.0 + 0.1 * ep;
    const double k = s.RetimeToLimits(v_lim, a_lim);
    EXPECT_GE(k, 1.0);
    EXPECT_NEAR(s.ts(), k * before.ts(), 1e-15);
    EXPECT_LE(s.MaxVelocityControlNorm(), v_lim);
    EXPECT_LE(s.MaxAccelerationControlNorm(), a_lim);
    // Tight: one of the limits is (nearly) active, so it did not slow down needlessly.
    EXPECT_TRUE(s.MaxVelocityControlNorm() > v_lim * (1 - 1e-9) ||
                s.MaxAccelerationControlNorm() > a_lim * (1 - 1e-9));
    for (double t = 0.0; t <= before.duration(); t += 0.01) {
      EXPECT_LT((s.Evaluate(k * t) - before.Evaluate(t)).norm(), 1e-10);
      EXPECT_LE(s.Velocity(k * t).norm(), v_lim + 1e-12);
      EXPECT_LE(s.Acceleration(k * t).norm(), a_lim + 1e-12);
    }
  }
}

TEST(UniformBsplineTest, RetimeToLimitsLeavesFeasibleSplineAlone) {
  UniformBspline s(RandomControlPoints(8, 200, 0.01), 3, 1.0);
  EXPECT_EQ(s.RetimeToLimits(1.0, 1.0), 1.0);
  EXPECT_EQ(s.ts(), 1.0);
  EXPECT_THROW(s.RetimeToLimits(0.0, 1.0), InputError);
  EXPECT_THROW(s.RetimeToLimits(1.0, kNaN), InputError);
  UniformBspline lin(RandomControlPoints(4, 201), 1, 1.0);
  EXPECT_THROW(lin.RetimeToLimits(1.0, 1.0), std::logic_error);
}

// Consistent data (sampled from a cubic B-spline with K+2 control points) is recovered exactly.
TEST(UniformBsplineTest, FitCubicRecoversExactSpline) {
  for (int K : {2, 3, 5, 12, 40}) {
    const double ts = 0.35;
    UniformBspline truth(RandomControlPoints(K + 2, 300 + K), 3, ts);
    std::vector<Vec2> pts;
    for (int k = 0; k < K; ++k) pts.push_back(truth.Evaluate(k * ts));
    const double T = truth.duration();
    const UniformBspline fit =
        UniformBspline::FitCubic(pts, ts, truth.Velocity(0.0), truth.Velocity(T),
                                 truth.Acceleration(0.0), truth.Acceleration(T));
    ASSERT_EQ(fit.num_control_points(), K + 2);
    EXPECT_EQ(fit.degree(), 3);
    EXPECT_NEAR(fit.duration(), (K - 1) * ts, 1e-12);
    EXPECT_LT((fit.control_points() - truth.control_points()).cwiseAbs().maxCoeff(), 1e-8)
        << "K=" << K;
  }
}

// A smooth curve that is not a B-spline: the fit passes near the points and meets the end
// conditions closely.
TEST(UniformBsplineTest, FitCubicOnCircleArcMeetsBoundaryConditions) {
  const double r = 4.0, w = 0.25, ts = 0.2;  // speed r*w = 1 m/s
  auto pos = [&](double t) { return Vec2(r * std::cos(w * t), r * std::sin(w * t)); };
  auto vel = [&](double t) { return Vec2(-r * w * std::sin(w * t), r * w * std::cos(w * t)); };
  auto acc = [&](double t) {
    return Vec2(-r * w * w * std::cos(w * t), -r * w * w * std::sin(w * t));
  };
  const int K = 30;
  std::vector<Vec2> pts;
  for (int k = 0; k < K; ++k) pts.push_back(pos(k * ts));
  const double T = (K - 1) * ts;
  const UniformBspline fit = UniformBspline::FitCubic(pts, ts, vel(0), vel(T), acc(0), acc(T));
  for (int k = 0; k < K; ++k) EXPECT_LT((fit.Evaluate(k * ts) - pts[k]).norm(), 1e-4);
  for (double t = 0.0; t <= T; t += 0.05) EXPECT_LT((fit.Evaluate(t) - pos(t)).norm(), 1e-4);
  EXPECT_LT((fit.Velocity(0.0) - vel(0)).norm(), 1e-3);
  EXPECT_LT((fit.Velocity(T) - vel(T)).norm(), 1e-3);
  EXPECT_LT((fit.Acceleration(0.0) - acc(0)).norm(), 1e-3);
  EXPECT_LT((fit.Acceleration(T) - acc(T)).norm(), 1e-3);
}

// Inconsistent (noisy) points with rest conditions: a heavier boundary weight drives the end
// velocity and acceleration to the requested values (exactly reachable for K >= 3).
TEST(UniformBsplineTest, FitCubicBoundaryWeightEnforcesEndConditions) {
  auto rng = MakeRng(3, 0, "fit_noise");
  const int K = 8;
  const double ts = 0.4;
  std::vector<Vec2> pts;
  for (int k = 0; k < K; ++k) {
    pts.emplace_back(0.4 * k + UniformReal(rng, -0.1, 0.1), UniformReal(rng, -0.1, 0.1));
  }
  const Vec2 v0(0.5, 0.2), v1(1.0, -0.3), a0(0.1, 0.0), a1(-0.2, 0.3);
  auto boundary_error = [&](const UniformBspline& f) {
    const double T = f.duration();
    return (f.Velocity(0) - v0).norm() + (f.Velocity(T) - v1).norm() +
           (f.Acceleration(0) - a0).norm() + (f.Acceleration(T) - a1).norm();
  };
  const UniformBspline plain = UniformBspline::FitCubic(pts, ts, v0, v1, a0, a1);
  BsplineFitOptions strict;
  strict.boundary_weight = 1e4;
  const UniformBspline tight = UniformBspline::FitCubic(pts, ts, v0, v1, a0, a1, strict);
  EXPECT_LT(boundary_error(tight), 1e-4);
  EXPECT_LT(boundary_error(tight), boundary_error(plain));
  for (int k = 0; k < K; ++k) EXPECT_LT((tight.Evaluate(k * ts) - pts[k]).norm(), 0.3);
}

TEST(UniformBsplineTest, FitCubicRejectsBadInput) {
  const std::vector<Vec2> pts{Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)};
  const Vec2 z = Vec2::Zero();
  EXPECT_THROW(UniformBspline::FitCubic({Vec2(0, 0)}, 0.1, z, z, z, z), InputError);
  EXPECT_THROW(UniformBspline::FitCubic(pts, 0.0, z, z, z, z), InputError);
  EXPECT_THROW(UniformBspline::FitCubic(pts, kNaN, z, z, z, z), InputError);
  EXPECT_THROW(UniformBspline::FitCubic(pts, 0.1, Vec2(kNaN, 0), z, z, z), InputError);
  EXPECT_THROW(UniformBspline::FitCubic(pts, 0.1, z, z, z, Vec2(0, kInf)), InputError);
  std::vector<Vec2> bad = pts;
  bad[1].y() = kNaN;
  try {
    UniformBspline::FitCubic(bad, 0.1, z, z, z, z);
    FAIL() << "NaN point accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "points[1]");
  }
  BsplineFitOptions opt;
  opt.position_weight = 0.0;
  std::string why;
  EXPECT_FALSE(opt.IsValid(&why));
  EXPECT_NE(why.find("position_weight"), std::string::npos);
  EXPECT_THROW(UniformBspline::FitCubic(pts, 0.1, z, z, z, z, opt), InputError);
}

}  // namespace
}  // namespace stwp
