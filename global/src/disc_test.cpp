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
  auto tables = std::make_shared<Tables>();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  tables->cell_lower.resize(n);
  const Cell* cells = raw.cells().data();
  const double* f = map_->esdf.data().data();
  constexpr float kBlocked = -std::numeric_limits<float>::infinity();
  // The bound, rounded down for the float: a float's relative rounding error is at most
  // 2^-24 < 1.2e-7 of its value, so subtracting that much (and a femtometre) keeps it below.
  const double margin = 0.91422 * res;
  for (std::size_t i = 0; i < n; ++i) {
    if (cells[i] != Cell::kFree) {
      tables->cell_lower[i] = kBlocked;
      continue;
    }
    const double bound = f[i] - margin;
    tables->cell_lower[i] = static_cast<float>(bound - 1.2e-7 * std::abs(bound) - 1e-15);
  }
  if (small_disc_) {
    // Blocked cells padded by a blocked ring (the outside), so the 8 neighbours are fixed
    // offsets.
    const int pw = w + 2;
    std::vector<std::uint8_t> blocked(static_cast<std::size_t>(pw) * (h + 2), 1);
    for (int iy = 0; iy < h; ++iy) {
      for (int ix = 0; ix < w; ++ix) {
        blocked[static_cast<std::size_t>(iy + 1) * pw + ix + 1] =
            cells[static_cast<std::size_t>(iy) * w + ix] != Cell::kFree ? 1 : 0;
      }
    }
    tables->cell_mask.assign(n, 0);
    for (int iy = 0; iy < h; ++iy) {
      for (int ix = 0; ix < w; ++ix) {
        const std::size_t i = static_cast<std::size_t>(iy) * w + ix;
        const std::size_t c = static_cast<std::size_t>(iy + 1) * pw + ix + 1;
        if (blocked[c]) continue;
        std::uint16_t mask = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          const std::uint8_t* row = blocked.data() + c + static_cast<std::ptrdiff_t>(dy) * pw;
          for (int dx = -1; dx <= 1; ++dx) {
            if (row[dx]) mask |= 1u << ((dy + 1) * 3 + (dx + 1));
          }
        }
        tables->cell_mask[i] = mask;
      }
    }
  }
  cell_lower_ = tables->cell_lower.data();
  cell_mask_ = tables->cell_mask.empty() ? nullptr : tables->cell_mask.data();
  tables_ = std::move(tables);
}

DiscTest DiscTest::WithRadius(double radius) const {
  if (map_ == nullptr || (radius < map_->raw.resolution() && cell_mask_ == nullptr)) {
    return DiscTest(map_, radius);
  }
  DiscTest out = *this;
  out.radius_ = radius;
  out.small_disc_ = radius < map_->raw.resolution();
  return out;
}

int DiscTest::CentreFromEsdf(std::size_t i) const {
  const double f = map_->esdf.data()[i];
  const double slack = 1e-9 * (1.0 + std::abs(f));  // rounding of the ESDF's sqrt
  if (f - 0.20710678118654757 * map_->raw.resolution() > radius_ + slack) return 1;
  if (f < radius_ - slack) return 0;
  return -1;
}

bool DiscTest::CentreClear(int ix, int iy) const {
  const OccupancyGrid& raw = map_->raw;
  const std::size_t i = static_cast<std::size_t>(iy) * raw.width() + ix;
  if (raw.cells()[i] != Cell::kFree) return false;
  const int decided = CentreFromEsdf(i);
  return decided >= 0 ? decided == 1 : Clear(raw.CellToWorld(ix, iy));
}

std::vector<std::uint8_t> DiscTest::CentresClear(const std::vector<std::uint8_t>& candidate) const {
  const OccupancyGrid& raw = map_->raw;
  const int w = raw.width(), h = raw.height();
  const double res = raw.resolution();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h, 0);
  const Cell* cells = raw.cells().data();
  // Rows within reach: a square more than `reach` rows away is farther than the radius.
  const int reach = static_cast<int>(std::ceil(radius_ / res + 0.5)) + 1;
  const int cap = reach + 1;  // horizontal distances are capped here ("none within reach")
  const int rows = 2 * reach + 1;
  // near[(y mod rows) * w + x]: min |dx| to a blocked cell of row y (outside blocked).
  std::vector<int> near(static_cast<std::size_t>(rows) * w, 0);
  auto fill_row = [&](int y) {
    int* row = near.data() + static_cast<std::size_t>((y % rows + rows) % rows) * w;
    if (y < 0 || y >= h) {
      std::fill(row, row + w, 0);
      return;
    }
    const Cell* c = cells + static_cast<std::size_t>(y) * w;
    int last = -1;  // the column left of the map is blocked
    for (int x = 0; x < w; ++x) {
      if (c[x] != Cell::kFree) last = x;
      row[x] = std::min(cap, x - last);
    }
    last = w;  // so is the column right of it
    for (int x = w - 1; x >= 0; --x) {
      if (c[x] != Cell::kFree) last = x;
      row[x] = std::min(row[x], std::min(cap, last - x));
    }
  };
  for (int y = -reach; y < reach; ++y) fill_row(y);
  const double q = std::pow(2.0 * radius_ / res, 2.0);  // (2 radius)^2 in half cells squared
  for (int iy = 0; iy < h; ++iy) {
    fill_row(iy + reach);
    for (int ix = 0; ix < w; ++ix) {
      const std::size_t i = static_cast<std::size_t>(iy) * w + ix;
      if (!candidate[i] || cells[i] != Cell::kFree) continue;
      const int decided = CentreFromEsdf(i);
      if (decided >= 0) {
        out[i] = static_cast<std::uint8_t>(decided);
        continue;
      }
      // Smallest (2 x distance in cells)^2 to a blocked square, over the rows within reach.
      long best = std::numeric_limits<long>::max();
      for (int dy = -reach; dy <= reach; ++dy) {
        const int y = iy + dy;
        const int hd = near[static_cast<std::size_t>((y % rows + rows) % rows) * w + ix];
        if (hd >= cap) continue;
        const long a = std::max(2 * hd - 1, 0), b = std::max(2 * std::abs(dy) - 1, 0);
        best = std::min(best, a * a + b * b);
      }
      const double d4 = static_cast<double>(best);
      if (std::abs(d4 - q) <= 1e-6 * (1.0 + q)) {
        out[i] = CentreClear(ix, iy) ? 1 : 0;  // a tie: the exact test's own rounding decides
      } else {
        out[i] = d4 > q ? 1 : 0;
      }
    }
  }
  return out;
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
