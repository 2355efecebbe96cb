#include "stwp/global/disc_test.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace stwp {

DiscTest::DiscTest(const StaticMap* map, double radius) : map_(map), radius_(radius) {
  const OccupancyGrid& raw = map_->raw;
  const int w = raw.width(), h = raw.height();
  const double res = raw.resolution();
  min_ = raw.min_corner();
  max_ = raw.max_corner();
  small_disc_ = radius_ < res;
  cell_lower_.assign(static_cast<std::size_t>(w) * h, -std::numeric_limits<float>::infinity());
  cell_mask_.assign(small_disc_ ? cell_lower_.size() : 0, 0);
  // Blocked cells padded by a blocked ring (the outside), so the 8 neighbours are fixed offsets.
  const int pw = w + 2;
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(pw) * (h + 2), 1);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      blocked[static_cast<std::size_t>(iy + 1) * pw + ix + 1] = raw.IsBlocked(ix, iy) ? 1 : 0;
    }
  }
  const std::vector<double>& f = map_->esdf.data();
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const std::size_t i = static_cast<std::size_t>(iy) * w + ix;
      const std::size_t c = static_cast<std::size_t>(iy + 1) * pw + ix + 1;
      if (blocked[c]) continue;
      const double bound = f[i] - 0.91422 * res;  // rounded down for the float
      float lower = static_cast<float>(bound);
      if (static_cast<double>(lower) > bound) lower = std::nextafter(lower, -1e30f);
      cell_lower_[i] = lower;
      if (!small_disc_) continue;
      std::uint16_t mask = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        const std::uint8_t* row = blocked.data() + c + static_cast<std::ptrdiff_t>(dy) * pw;
        for (int dx = -1; dx <= 1; ++dx) {
          if (row[dx]) mask |= 1u << ((dy + 1) * 3 + (dx + 1));
        }
      }
      cell_mask_[i] = mask;
    }
  }
}

bool DiscTest::Clear(const Vec2& p, double* lower) const {
  *lower = 0.0;
  if (!(p.x() >= min_.x() && p.y() >= min_.y() && p.x() < max_.x() && p.y() < max_.y())) {
    return false;  // outside the map (counts as blocked)
  }
  const OccupancyGrid& raw = map_->raw;
  const double res = raw.resolution();
  const double fx = (p.x() - min_.x()) / res, fy = (p.y() - min_.y()) / res;
  const int ix = std::min(static_cast<int>(fx), raw.width() - 1);
  const int iy = std::min(static_cast<int>(fy), raw.height() - 1);
  const std::size_t i = static_cast<std::size_t>(iy) * raw.width() + ix;
  const double cell = cell_lower_[i];
  if (cell >= radius_) {
    *lower = cell;
    return true;
  }
  if (cell == -std::numeric_limits<float>::infinity()) return false;  // in a blocked square
  if (small_disc_) {
    const std::uint16_t mask = cell_mask_[i];
    if (mask == 0) return true;
    const double ax = (fx - ix) * res, bx = res - ax, ay = (fy - iy) * res, by = res - ay;
    const double t = radius_, t2 = t * t;
    auto blocked = [&](int dx, int dy) { return (mask >> ((dy + 1) * 3 + (dx + 1))) & 1u; };
    if ((blocked(-1, 0) && ax < t) || (blocked(1, 0) && bx < t) || (blocked(0, -1) && ay < t) ||
        (blocked(0, 1) && by < t)) {
      return false;
    }
    return !((blocked(-1, -1) && ax * ax + ay * ay < t2) ||
             (blocked(1, -1) && bx * bx + ay * ay < t2) ||
             (blocked(-1, 1) && ax * ax + by * by < t2) ||
             (blocked(1, 1) && bx * bx + by * by < t2));
  }
  *lower = std::max(cell, map_->SquareDistanceLowerBound(p));
  if (*lower >= radius_) return true;
  return map_->DiscClear(p, radius_);
}

}  // namespace stwp
