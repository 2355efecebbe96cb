#pragma once
// Ceres residuals of the global B-spline smoother (one term per class, analytic Jacobians,
// checked against numeric ones in tests/global/smoothing_terms_test.cpp). Every parameter
// block is one 2-D control point.
#include <ceres/ceres.h>

#include "stwp/core/esdf.hpp"

namespace stwp {

/// Uniform cubic B-spline basis at local parameter u in [0, 1]: p(u) = sum_k b[k] Q_k.
void CubicBasis(double u, double b[4]);

/// Jerk: sqrt(weight) (Q3 - 3 Q2 + 3 Q1 - Q0), two residuals.
class JerkResidual : public ceres::SizedCostFunction<2, 2, 2, 2, 2> {
 public:
  explicit JerkResidual(double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 private:
  double w_;
};

/// Clearance: sqrt(weight) max(0, safe - d(p)) with p = sum_k b_k(u) Q_k and d the (bilinear)
/// ESDF; zero with zero Jacobian where d >= safe.
class ClearanceResidual : public ceres::SizedCostFunction<1, 2, 2, 2, 2> {
 public:
  /// `esdf` must outlive the residual.
  ClearanceResidual(const Esdf* esdf, double u, double safe, double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 private:
  const Esdf* esdf_;
  double b_[4];
  double safe_, w_;
};

/// Velocity limit: sqrt(weight) max(0, |(Q1 - Q0) / ts| - limit).
class VelocityLimitResidual : public ceres::SizedCostFunction<1, 2, 2> {
 public:
  VelocityLimitResidual(double ts, double limit, double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 private:
  double c_[2];
  double limit_, w_;
};

/// Acceleration limit: sqrt(weight) max(0, |(Q2 - 2 Q1 + Q0) / ts^2| - limit).
class AccelerationLimitResidual : public ceres::SizedCostFunction<1, 2, 2, 2> {
 public:
  AccelerationLimitResidual(double ts, double limit, double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 private:
  double c_[3];
  double limit_, w_;
};

}  // namespace stwp
