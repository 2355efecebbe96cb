#include "stwp/global/smoothing_terms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "stwp/bspline_ceres/term_cost_function.hpp"

namespace stwp {

std::unique_ptr<ceres::CostFunction> MakeJerkResidual(double weight) {
  JerkTerm term;
  term.scale = HalfQuadraticResidualScale(weight);
  return std::make_unique<TermCostFunction<JerkTerm>>(term);
}

std::unique_ptr<ceres::CostFunction> MakeVelocityLimitResidual(double ts, double limit,
                                                               double weight) {
  NormLimitTerm<2> term;
  for (int k = 0; k < 2; ++k) term.comb.coeff[k] = kVelocityDifference[k] / ts;
  term.limit = limit;
  term.scale = HalfQuadraticResidualScale(weight);
  return std::make_unique<TermCostFunction<NormLimitTerm<2>>>(term);
}

std::unique_ptr<ceres::CostFunction> MakeAccelerationLimitResidual(double ts, double limit,
                                                                   double weight) {
  NormLimitTerm<3> term;
  for (int k = 0; k < 3; ++k) term.comb.coeff[k] = kAccelerationDifference[k] / (ts * ts);
  term.limit = limit;
  term.scale = HalfQuadraticResidualScale(weight);
  return std::make_unique<TermCostFunction<NormLimitTerm<3>>>(term);
}

DistanceHingeResidual::DistanceHingeResidual(double u, double safe, double weight)
    : safe_(safe), w_(HalfQuadraticResidualScale(weight)) {
  point_.coeff = CubicBasis(u);
}

bool DistanceHingeResidual::Evaluate(double const* const* q, double* r,
                                     double** jacobians) const {
  const Vec2 p = point_.Value(q);
  Vec2 gradient = Vec2::Zero();
  const double d = Distance(p, &gradient);
  if (!std::isfinite(d)) return false;
  double dr_dc = 0.0;
  r[0] = HingeResidual(safe_ - d, w_, &dr_dc);
  if (dr_dc > 0.0) {
    ViolationJacobians(point_.coeff, dr_dc, gradient, jacobians);
  } else if (jacobians != nullptr) {
    for (int k = 0; k < 4; ++k) {
      if (jacobians[k] != nullptr) jacobians[k][0] = jacobians[k][1] = 0.0;
    }
  }
  return true;
}

ClearanceResidual::ClearanceResidual(const Esdf* esdf, double u, double safe, double weight)
    : DistanceHingeResidual(u, safe, weight), esdf_(esdf) {}

double ClearanceResidual::Distance(const Vec2& p, Vec2* gradient) const {
  return esdf_->DistanceWithGradient(p, gradient);
}

double SquareDistanceWithGradient(const StaticMap& map, const Vec2& p, double reach,
                                  Vec2* gradient) {
  const OccupancyGrid& raw = map.raw;
  gradient->setZero();
  if (!p.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const double res = raw.resolution();
  const Vec2 lo = raw.min_corner(), hi = raw.max_corner();
  const double fx = (p.x() - lo.x()) / res, fy = (p.y() - lo.y()) / res;
  const int cx = static_cast<int>(std::floor(fx)), cy = static_cast<int>(std::floor(fy));
  if (raw.IsBlocked(cx, cy)) {
    // Inside a blocked square (or outside the grid): push out along the raw ESDF.
    return map.esdf.DistanceWithGradient(p, gradient);
  }
  // O(1) exit: the raw ESDF at the cell's centre bounds the exact value over the whole cell
  // from below (minus (1/sqrt(2) - 1/2) + 1/sqrt(2) cells; see DiscTest).
  if (map.esdf.data()[static_cast<std::size_t>(cy) * raw.width() + cx] - 0.91422 * res >= reach) {
    return reach;
  }
  double best = reach;
  Vec2 nearest = p;
  // The grid edge (the outside counts as blocked).
  const double edges[4] = {p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()};
  const Vec2 normals[4] = {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)};
  for (int k = 0; k < 4; ++k) {
    if (edges[k] < best) {
      best = edges[k];
      nearest = p - edges[k] * normals[k];
    }
  }
  const int r = static_cast<int>(std::ceil(reach / res));
  for (int iy = std::max(0, cy - r); iy <= std::min(raw.height() - 1, cy + r); ++iy) {
    const double y0 = lo.y() + iy * res;
    const double qy = std::clamp(p.y(), y0, y0 + res);
    const double dy = std::abs(p.y() - qy);
    if (dy >= best) continue;
    for (int ix = std::max(0, cx - r); ix <= std::min(raw.width() - 1, cx + r); ++ix) {
      if (!raw.IsBlocked(ix, iy)) continue;
      const double x0 = lo.x() + ix * res;
      const double qx = std::clamp(p.x(), x0, x0 + res);
      const double d = std::sqrt((p.x() - qx) * (p.x() - qx) + dy * dy);
      if (d < best) {
        best = d;
        nearest = Vec2(qx, qy);
      }
    }
  }
  if (best < reach && best > 0.0) *gradient = (p - nearest) / best;
  return best;
}

SquareClearanceResidual::SquareClearanceResidual(const StaticMap* map, double u, double safe,
                                                 double weight)
    : DistanceHingeResidual(u, safe, weight), map_(map) {}

double SquareClearanceResidual::Distance(const Vec2& p, Vec2* gradient) const {
  return SquareDistanceWithGradient(*map_, p, safe(), gradient);
}

}  // namespace stwp
