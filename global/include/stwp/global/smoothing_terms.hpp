#pragma once
// Ceres residuals of the global B-spline smoother (one term per class, analytic Jacobians,
// checked against numeric ones in tests/global/smoothing_terms_test.cpp). Every parameter
// block is one 2-D control point.
#include <ceres/ceres.h>

#include <array>

#include "stwp/core/bspline.hpp"
#include "stwp/core/esdf.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp {

/// Jerk: sqrt(weight) (Q3 - 3 Q2 + 3 Q1 - Q0), two residuals.
class JerkResidual : public ceres::SizedCostFunction<2, 2, 2, 2, 2> {
 public:
  explicit JerkResidual(double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 private:
  double w_;
};

/// A hinge on a distance field at one point of a spline window: sqrt(weight) max(0, safe -
/// d(p)) with p = sum_k b_k(u) Q_k; zero with zero Jacobian where d >= safe. The field is the
/// subclass's.
class DistanceHingeResidual : public ceres::SizedCostFunction<1, 2, 2, 2, 2> {
 public:
  DistanceHingeResidual(double u, double safe, double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 protected:
  /// d(p) and its gradient; non-finite when undefined.
  virtual double Distance(const Vec2& p, Vec2* gradient) const = 0;
  double safe() const { return safe_; }

 private:
  std::array<double, 4> b_;  ///< CubicBasis(u) (core/bspline.hpp)
  double safe_, w_;
};

/// Clearance on the (bilinear) ESDF.
class ClearanceResidual : public DistanceHingeResidual {
 public:
  /// `esdf` must outlive the residual.
  ClearanceResidual(const Esdf* esdf, double u, double safe, double weight);

 private:
  double Distance(const Vec2& p, Vec2* gradient) const override;
  const Esdf* esdf_;
};

/// Exact distance from p to the nearest blocked SQUARE of map.raw (the outside of the grid
/// counts as blocked) when it is below `reach`, with its gradient (the unit vector from the
/// nearest blocked point to p); returns `reach` (gradient zero) when no square is closer.
/// Inside a blocked square: the raw ESDF (<= 0) and its gradient. Scans the cells within reach.
double SquareDistanceWithGradient(const StaticMap& map, const Vec2& p, double reach,
                                  Vec2* gradient);

/// Clearance on coarse maps: sqrt(weight) max(0, safe - d(p)) with d the exact distance to the
/// blocked squares (SquareDistanceWithGradient), for maps whose cells are too coarse for the
/// cell-centre ESDF to describe the walls (it misses corners by up to 0.2 cells).
class SquareClearanceResidual : public DistanceHingeResidual {
 public:
  /// `map` must outlive the residual.
  SquareClearanceResidual(const StaticMap* map, double u, double safe, double weight);

 private:
  double Distance(const Vec2& p, Vec2* gradient) const override;
  const StaticMap* map_;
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
