#include "stwp/global/smoothing_terms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp {
namespace {

// sqrt-weighted hinge on the norm of sum_k c_k Q_k over `limit`.
bool NormLimit(double const* const* q, int n, const double* c, double limit, double w, double* r,
               double** jacobians) {
  Vec2 x = Vec2::Zero();
  for (int k = 0; k < n; ++k) x += c[k] * Vec2(q[k][0], q[k][1]);
  const double norm = x.norm();
  const bool active = norm > limit && norm > 0.0;
  r[0] = active ? w * (norm - limit) : 0.0;
  if (jacobians != nullptr) {
    const Vec2 unit = active ? Vec2(x / norm) : Vec2::Zero();
    for (int k = 0; k < n; ++k) {
      if (jacobians[k] == nullptr) continue;
      jacobians[k][0] = w * c[k] * unit.x();
      jacobians[k][1] = w * c[k] * unit.y();
    }
  }
  return true;
}

}  // namespace

JerkResidual::JerkResidual(double weight) : w_(std::sqrt(weight)) {}

bool JerkResidual::Evaluate(double const* const* q, double* r, double** jacobians) const {
  static constexpr double kC[4] = {-1.0, 3.0, -3.0, 1.0};
  for (int d = 0; d < 2; ++d) {
    r[d] = w_ * (kC[0] * q[0][d] + kC[1] * q[1][d] + kC[2] * q[2][d] + kC[3] * q[3][d]);
  }
  if (jacobians != nullptr) {
    for (int k = 0; k < 4; ++k) {
      if (jacobians[k] == nullptr) continue;
      double* j = jacobians[k];  // 2 x 2, row-major
      j[0] = w_ * kC[k];
      j[1] = 0.0;
      j[2] = 0.0;
      j[3] = w_ * kC[k];
    }
  }
  return true;
}

DistanceHingeResidual::DistanceHingeResidual(double u, double safe, double weight)
    : safe_(safe), w_(std::sqrt(weight)) {
  b_ = CubicBasis(u);
}

bool DistanceHingeResidual::Evaluate(double const* const* q, double* r,
                                     double** jacobians) const {
  Vec2 p = Vec2::Zero();
  for (int k = 0; k < 4; ++k) p += b_[k] * Vec2(q[k][0], q[k][1]);
  Vec2 gradient = Vec2::Zero();
  const double d = Distance(p, &gradient);
  if (!std::isfinite(d)) return false;
  const bool active = d < safe_;
  r[0] = active ? w_ * (safe_ - d) : 0.0;
  if (jacobians != nullptr) {
    for (int k = 0; k < 4; ++k) {
      if (jacobians[k] == nullptr) continue;
      jacobians[k][0] = active ? -w_ * b_[k] * gradient.x() : 0.0;
      jacobians[k][1] = active ? -w_ * b_[k] * gradient.y() : 0.0;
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

VelocityLimitResidual::VelocityLimitResidual(double ts, double limit, double weight)
    : c_{-1.0 / ts, 1.0 / ts}, limit_(limit), w_(std::sqrt(weight)) {}

bool VelocityLimitResidual::Evaluate(double const* const* q, double* r, double** jacobians) const {
  return NormLimit(q, 2, c_, limit_, w_, r, jacobians);
}

AccelerationLimitResidual::AccelerationLimitResidual(double ts, double limit, double weight)
    : c_{1.0 / (ts * ts), -2.0 / (ts * ts), 1.0 / (ts * ts)},
      limit_(limit),
      w_(std::sqrt(weight)) {}

bool AccelerationLimitResidual::Evaluate(double const* const* q, double* r,
                                         double** jacobians) const {
  return NormLimit(q, 3, c_, limit_, w_, r, jacobians);
}

}  // namespace stwp
