#pragma once
// A fixed linear combination of consecutive control points, sum_k c_k Q_k - offset: the
// building block of the jerk, velocity, acceleration and fitness terms and of the Ipopt
// limit constraints (docs/backend.md#the-problem). Header-only so both solvers inline it.
#include <array>

#include "stwp/core/types.hpp"

namespace stwp::backend {

template <int N>
struct PointCombination {
  std::array<double, N> coeff{};  ///< weight of each of the N consecutive control points
  Vec2 offset = Vec2::Zero();     ///< constant subtracted from the combination

  /// sum_k coeff[k] * q[k] - offset, with q[k] pointing at two doubles (x, y).
  Vec2 Value(double const* const* q) const {
    Vec2 s = -offset;
    for (int k = 0; k < N; ++k) s += coeff[k] * Vec2(q[k][0], q[k][1]);
    return s;
  }
};

/// Reads control point k of a 2 x n column-major matrix as a pointer to (x, y).
inline const double* PointPtr(const Eigen::Matrix2Xd& q, int k) { return q.data() + 2 * k; }

}  // namespace stwp::backend
