#include "stwp/core/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp {

namespace {

// Vertical distance sentinel: no target in this column. Larger than any real grid height,
// small enough that adding 1 cannot overflow.
constexpr std::int32_t kColumnInf = 1 << 29;

inline bool IsTarget(Cell c, bool to_blocked) { return (c != Cell::kFree) == to_blocked; }

// First pass (Felzenszwalb-Huttenlocher, the 1-D transform along y): for columns x0..x1,
// g(x, y) = vertical distance in cells to the nearest target in column x. For blocked
// targets the rows -1 and height (just outside the grid) are targets too. Both sweeps run
// row by row over a contiguous x range, so memory is read and written sequentially.
// g is written at g[y * g_stride + (x - x0)].
void VerticalPass(const OccupancyGrid& grid, int x0, int x1, bool to_blocked, std::int32_t* g,
                  int g_stride) {
  const int width = grid.width();
  const int height = grid.height();
  const int n = x1 - x0 + 1;
  const Cell* cells = grid.cells().data();
  const std::int32_t edge = to_blocked ? 1 : kColumnInf;
  {
    const Cell* row = cells + x0;
    std::int32_t* out = g;
    for (int i = 0; i < n; ++i) out[i] = IsTarget(row[i], to_blocked) ? 0 : edge;
  }
  for (int y = 1; y < height; ++y) {
    const Cell* row = cells + static_cast<std::size_t>(y) * width + x0;
    const std::int32_t* prev = g + static_cast<std::size_t>(y - 1) * g_stride;
    std::int32_t* out = g + static_cast<std::size_t>(y) * g_stride;
    for (int i = 0; i < n; ++i) {
      out[i] = IsTarget(row[i], to_blocked) ? 0 : std::min(prev[i] + 1, kColumnInf);
    }
  }
  {
    std::int32_t* out = g + static_cast<std::size_t>(height - 1) * g_stride;
    for (int i = 0; i < n; ++i) out[i] = std::min(out[i], edge);
  }
  for (int y = height - 2; y >= 0; --y) {
    const std::int32_t* next = g + static_cast<std::size_t>(y + 1) * g_stride;
    std::int32_t* out = g + static_cast<std::size_t>(y) * g_stride;
    for (int i = 0; i < n; ++i) out[i] = std::min(out[i], next[i] + 1);
  }
}

}  // namespace

// Buffers of the second pass, allocated once per Recompute / UpdateWindow.
struct Esdf::RowScratch {
  explicit RowScratch(int width)
      : site(width + 2), f(width + 2), z_num(width + 2), z_den(width + 2), to_blocked(width),
        to_free(width) {}
  std::vector<std::int32_t> site;  // envelope parabola apexes (cell index; -1 / width = ring)
  std::vector<std::int64_t> f;     // their heights g²
  std::vector<std::int64_t> z_num, z_den;  // left end of each parabola's interval, num / den
  std::vector<std::int32_t> to_blocked, to_free;  // squared distances of the current row
};

namespace {

// Second pass (the 1-D transform along x): out[q] = min over sites s of (q - s)² + g[s]²,
// sites being the cells with g < kColumnInf plus, when `ring`, the outside cells -1 and
// width with g = 0. The lower envelope of the parabolas is built with exact integer
// arithmetic: the intersection of two parabolas is the rational num/den (den > 0) and
// comparisons are done by cross-multiplication, so the result is exact.
template <typename Scratch>
void EnvelopeRow(const std::int32_t* g, int width, bool ring, Scratch* s, std::int32_t* out) {
  std::int32_t* site = s->site.data();
  std::int64_t* f = s->f.data();
  std::int64_t* zn = s->z_num.data();
  std::int64_t* zd = s->z_den.data();
  int k = -1;
  auto add = [&](std::int32_t q, std::int64_t fq) {
    if (k < 0) {
      k = 0;
      site[0] = q;
      f[0] = fq;
      return;
    }
    const std::int64_t q2 = static_cast<std::int64_t>(q) * q + fq;
    while (true) {
      const std::int64_t v = site[k];
      const std::int64_t num = q2 - (v * v + f[k]);
      const std::int64_t den = 2 * (q - v);
      // Pop parabola k when the new one already wins at its left end (z[0] = -inf).
      if (k > 0 && num * zd[k] <= zn[k] * den) {
        --k;
        continue;
      }
      ++k;
      site[k] = q;
      f[k] = fq;
      zn[k] = num;
      zd[k] = den;
      return;
    }
  };
  if (ring) add(-1, 0);
  for (int q = 0; q < width; ++q) {
    const std::int32_t gq = g[q];
    if (gq < kColumnInf) add(q, static_cast<std::int64_t>(gq) * gq);
  }
  if (ring) add(width, 0);
  if (k < 0) {
    std::fill(out, out + width, kNoTargetSquaredDistance);
    return;
  }
  const int last = k;
  k = 0;
  constexpr std::int64_t kMax = kNoTargetSquaredDistance - 1;
  for (int q = 0; q < width; ++q) {
    while (k < last && zn[k + 1] < static_cast<std::int64_t>(q) * zd[k + 1]) ++k;
    const std::int64_t d = q - site[k];
    out[q] = static_cast<std::int32_t>(std::min(d * d + f[k], kMax));
  }
}

}  // namespace

std::vector<std::int32_t> SquaredDistanceTransform(const OccupancyGrid& grid, bool to_blocked) {
  const int width = grid.width();
  const int height = grid.height();
  std::vector<std::int32_t> out;
  if (grid.empty()) return out;
  std::vector<std::int32_t> g(static_cast<std::size_t>(width) * height);
  VerticalPass(grid, 0, width - 1, to_blocked, g.data(), width);
  out.resize(g.size());
  struct Scratch {
    explicit Scratch(int w) : site(w + 2), f(w + 2), z_num(w + 2), z_den(w + 2) {}
    std::vector<std::int32_t> site;
    std::vector<std::int64_t> f, z_num, z_den;
  } scratch(width);
  for (int y = 0; y < height; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * width;
    EnvelopeRow(g.data() + row, width, to_blocked, &scratch, out.data() + row);
  }
  return out;
}

void Esdf::ComputeRow(const OccupancyGrid& grid, int iy, RowScratch* scratch) {
  const std::size_t row = static_cast<std::size_t>(iy) * width_;
  const Cell* cells = grid.cells().data() + row;
  bool has_free = false, has_blocked = false;
  for (int x = 0; x < width_; ++x) {
    if (cells[x] == Cell::kFree) {
      has_free = true;
    } else {
      has_blocked = true;
    }
  }
  // Each transform is only needed where its cells exist.
  if (has_free) {
    EnvelopeRow(column_to_blocked_.data() + row, width_, true, scratch,
                scratch->to_blocked.data());
  }
  if (has_blocked) {
    EnvelopeRow(column_to_free_.data() + row, width_, false, scratch, scratch->to_free.data());
  }
  const double res = resolution_;
  const double half = 0.5 * res;
  const double no_free = -std::hypot(static_cast<double>(width_), height_) * res;
  const std::int32_t* to_blocked = scratch->to_blocked.data();
  const std::int32_t* to_free = scratch->to_free.data();
  double* out = dist_.data() + row;
  for (int x = 0; x < width_; ++x) {
    if (cells[x] == Cell::kFree) {
      out[x] = std::sqrt(static_cast<double>(to_blocked[x])) * res - half;
    } else if (to_free[x] == kNoTargetSquaredDistance) {
      out[x] = no_free;
    } else {
      out[x] = half - std::sqrt(static_cast<double>(to_free[x])) * res;
    }
  }
}

void Esdf::Recompute(const OccupancyGrid& grid) {
  width_ = grid.width();
  height_ = grid.height();
  resolution_ = grid.resolution();
  origin_ = grid.origin();
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  if (grid.empty()) {
    dist_.clear();
    column_to_blocked_.clear();
    column_to_free_.clear();
    return;
  }
  dist_.resize(n);
  column_to_blocked_.resize(n);
  column_to_free_.resize(n);
  VerticalPass(grid, 0, width_ - 1, true, column_to_blocked_.data(), width_);
  VerticalPass(grid, 0, width_ - 1, false, column_to_free_.data(), width_);
  RowScratch scratch(width_);
  for (int y = 0; y < height_; ++y) ComputeRow(grid, y, &scratch);
}

void Esdf::UpdateWindow(const OccupancyGrid& grid, int x0, int y0, int x1, int y1) {
  if (grid.width() != width_ || grid.height() != height_ ||
      grid.resolution() != resolution_ || grid.origin() != origin_ || dist_.empty()) {
    Recompute(grid);
    return;
  }
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width_ - 1);
  y1 = std::min(y1, height_ - 1);
  if (x0 > x1 || y0 > y1) return;
  const int n = x1 - x0 + 1;
  std::vector<char> dirty(height_, 0);
  for (int y = y0; y <= y1; ++y) dirty[y] = 1;  // cell states may have flipped here
  std::vector<std::int32_t> g(static_cast<std::size_t>(n) * height_);
  for (int pass = 0; pass < 2; ++pass) {
    const bool to_blocked = pass == 0;
    std::vector<std::int32_t>& stored = to_blocked ? column_to_blocked_ : column_to_free_;
    VerticalPass(grid, x0, x1, to_blocked, g.data(), n);
    for (int y = 0; y < height_; ++y) {
      const std::int32_t* fresh = g.data() + static_cast<std::size_t>(y) * n;
      std::int32_t* old = stored.data() + static_cast<std::size_t>(y) * width_ + x0;
      if (!std::equal(fresh, fresh + n, old)) {
        dirty[y] = 1;
        std::copy(fresh, fresh + n, old);
      }
    }
  }
  RowScratch scratch(width_);
  for (int y = 0; y < height_; ++y) {
    if (dirty[y]) ComputeRow(grid, y, &scratch);
  }
}

double Esdf::CellDistance(int ix, int iy) const {
  if (dist_.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (ix >= 0 && iy >= 0 && ix < width_ && iy < height_) {
    return dist_[static_cast<std::size_t>(iy) * width_ + ix];
  }
  const int cx = std::clamp(ix, 0, width_ - 1);
  const int cy = std::clamp(iy, 0, height_ - 1);
  const double inside = dist_[static_cast<std::size_t>(cy) * width_ + cx];
  return std::min(inside, 0.5 * resolution_) -
         resolution_ * std::hypot(static_cast<double>(ix - cx), static_cast<double>(iy - cy));
}

double Esdf::Interpolate(const Vec2& p, Vec2* gradient) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (dist_.empty() || !p.allFinite()) {
    if (gradient) gradient->setConstant(kNaN);
    return kNaN;
  }
  // Continuous cell-centre coordinates; the ring of outside cells spans [-1, width].
  const double u = (p.x() - origin_.x()) / resolution_ - 0.5;
  const double v = (p.y() - origin_.y()) / resolution_ - 0.5;
  const double uc = std::clamp(u, -1.0, static_cast<double>(width_));
  const double vc = std::clamp(v, -1.0, static_cast<double>(height_));
  int i = static_cast<int>(std::floor(uc));
  int j = static_cast<int>(std::floor(vc));
  if (i >= width_) i = width_ - 1;
  if (j >= height_) j = height_ - 1;
  const double tx = uc - i;
  const double ty = vc - j;
  const double c00 = CellDistance(i, j);
  const double c10 = CellDistance(i + 1, j);
  const double c01 = CellDistance(i, j + 1);
  const double c11 = CellDistance(i + 1, j + 1);
  double value = (1.0 - ty) * ((1.0 - tx) * c00 + tx * c10) + ty * ((1.0 - tx) * c01 + tx * c11);
  const double du = u - uc;
  const double dv = v - vc;
  if (du != 0.0 || dv != 0.0) {
    // Far outside: keep falling with the distance to the ring, pointing back at the grid.
    const double e = std::hypot(du, dv);
    value -= e * resolution_;
    if (gradient) *gradient = Vec2(-du / e, -dv / e);
    return value;
  }
  if (gradient) {
    gradient->x() = ((1.0 - ty) * (c10 - c00) + ty * (c11 - c01)) / resolution_;
    gradient->y() = ((1.0 - tx) * (c01 - c00) + tx * (c11 - c10)) / resolution_;
  }
  return value;
}

double Esdf::Distance(const Vec2& p) const { return Interpolate(p, nullptr); }

double Esdf::DistanceWithGradient(const Vec2& p, Vec2* gradient) const {
  Vec2 unused;
  return Interpolate(p, gradient ? gradient : &unused);
}

}  // namespace stwp
