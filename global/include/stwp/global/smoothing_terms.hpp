#pragma once
// Ceres residuals of the global B-spline smoother, built on the shared B-spline optimisation
// layer (stwp/core/bspline_terms.hpp; analytic Jacobians, checked against numeric ones in
// tests/global/smoothing_terms_test.cpp). Every parameter block is one 2-D control point. The
// smoother's weights are "1/2 weight x^2" (HalfQuadraticResidualScale).
#include <ceres/ceres.h>

#include <array>
#include <memory>

#include "stwp/core/bspline.hpp"
#include "stwp/core/bspline_terms.hpp"
#include "stwp/core/esdf.hpp"
#include "stwp/core/static_map.hpp"

namespace stwp {

/// Jerk: sqrt(weight) (Q3 - 3 Q2 + 3 Q1 - Q0), two residuals (JerkTerm).
std::unique_ptr<ceres::CostFunction> MakeJerkResidual(double weight);

/// Velocity limit: sqrt(weight) max(0, |(Q1 - Q0) / ts| - limit) (NormLimitTerm in m/s).
std::unique_ptr<ceres::CostFunction> MakeVelocityLimitResidual(double ts, double limit,
                                                               double weight);

/// Acceleration limit: sqrt(weight) max(0, |(Q2 - 2 Q1 + Q0) / ts^2| - limit) (NormLimitTerm in
/// m/s^2).
std::unique_ptr<ceres::CostFunction> MakeAccelerationLimitResidual(double ts, double limit,
                                                                   double weight);

/// A hinge on a distance field at one point of a spline window: sqrt(weight) max(0, safe -
/// d(p)) with p = sum_k b_k(u) Q_k; zero with zero Jacobian where d >= safe. The field is the
/// subclass's. The global smoother's variant of the clearance term: a quadratic hinge on the
/// curve point (the back-end penalises the same violation with the EGO cubic
/// ClearancePenalty).
class DistanceHingeResidual : public ceres::SizedCostFunction<1, 2, 2, 2, 2> {
 public:
  DistanceHingeResidual(double u, double safe, double weight);
  bool Evaluate(double const* const* q, double* residuals, double** jacobians) const override;

 protected:
  /// d(p) and its gradient; non-finite when undefined.
  virtual double Distance(const Vec2& p, Vec2* gradient) const = 0;
  double safe() const { return safe_; }

 private:
  PointCombination<4> point_;  ///< CubicBasis(u) (core/bspline.hpp)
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

}  // namespace stwp
