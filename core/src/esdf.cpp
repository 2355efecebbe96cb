#include "stwp/core/esdf.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace stwp {

namespace {

// First-pass sentinel: no cell of the other kind in this column. Larger than any real grid
// height, small enough that adding 1 cannot overflow.
constexpr std::int32_t kColumnInf = 1 << 29;

// First pass (Felzenszwalb-Huttenlocher, the 1-D transform along y): for columns x0..x1,
// g(x, y) = distance in cells to the nearest cell of the other kind in column x (rows -1 and
// height, just outside the grid, are blocked). Both sweeps run row by row over a contiguous
// x range, so memory is read and written sequentially and the loops vectorise.
// g is written at g[y * g_stride + (x - x0)].
void VerticalPass(const OccupancyGrid& grid, int x0, int x1, std::int32_t* g, int g_stride) {
  const int width = grid.width();
  const int height = grid.height();
  const int n = x1 - x0 + 1;
  const auto* cells = reinterpret_cast<const std::uint8_t*>(grid.cells().data());
  static_assert(sizeof(Cell) == 1 && static_cast<int>(Cell::kFree) == 0, "Cell layout");
  {
    const std::uint8_t* row = cells + x0;
    for (int i = 0; i < n; ++i) g[i] = row[i] != 0 ? kColumnInf : 1;
  }
  for (int y = 1; y < height; ++y) {
    const std::uint8_t* row = cells + static_cast<std::size_t>(y) * width + x0;
    const std::uint8_t* above = row - width;
    const std::int32_t* prev = g + static_cast<std::size_t>(y - 1) * g_stride;
    std::int32_t* out = g + static_cast<std::size_t>(y) * g_stride;
    // Branch-free so the loop vectorises: same kind as above -> prev + 1 (saturating),
    // else 1.
    for (int i = 0; i < n; ++i) {
      const std::int32_t same = -static_cast<std::int32_t>((row[i] != 0) == (above[i] != 0));
      out[i] = 1 + (std::min(prev[i], kColumnInf - 1) & same);
    }
  }
  {
    const std::uint8_t* row = cells + static_cast<std::size_t>(height - 1) * width + x0;
    std::int32_t* out = g + static_cast<std::size_t>(height - 1) * g_stride;
    for (int i = 0; i < n; ++i) out[i] = row[i] != 0 ? out[i] : std::min(out[i], 1);
  }
  for (int y = height - 2; y >= 0; --y) {
    const std::uint8_t* row = cells + static_cast<std::size_t>(y) * width + x0;
    const std::uint8_t* below = row + width;
    const std::int32_t* next = g + static_cast<std::size_t>(y + 1) * g_stride;
    std::int32_t* out = g + static_cast<std::size_t>(y) * g_stride;
    for (int i = 0; i < n; ++i) {
      const std::int32_t same = -static_cast<std::int32_t>((row[i] != 0) == (below[i] != 0));
      out[i] = std::min(out[i], 1 + (next[i] & same));
    }
  }
}

// One parabola of the lower envelope: apex v, height f, h = v² + f, and the left end of the
// interval where it is the lowest, the rational z = num / den (den > 0).
struct Parabola {
  std::int64_t h;
  std::int64_t z_num, z_den;
  std::int64_t f;
  std::int32_t v;
};

// Buffers of the second pass, sized for one row.
struct EnvelopeScratch {
  explicit EnvelopeScratch(int width) : envelope(width + 2), d2(width), sign(width) {}
  std::vector<Parabola> envelope;
  std::vector<std::int32_t> d2;  // squared distances of the current row
  std::vector<double> sign;      // +1 free, -1 blocked
};

// Second pass on one run [a, b] of same-kind cells of a row: out[q] = min over sites s of
// (q - s)² + g[s]², the sites being the run's cells with g <= cap (< kColumnInf) plus, when
// present, the other-kind cells a - 1 and b + 1 (g = 0). The lower envelope of the parabolas is
// built with exact integer arithmetic: the intersection of two parabolas is the rational num/den
// (den > 0) and comparisons are done by cross-multiplication. Returns false when there is no
// site at all (out is then kNoTargetSquaredDistance).
bool EnvelopeRun(const std::int32_t* g, int a, int b, bool left, bool right, std::int32_t cap,
                 EnvelopeScratch* s, std::int32_t* out) {
  Parabola* env = s->envelope.data();
  int k = -1;
  auto add = [&](std::int32_t q, std::int64_t fq) {
    const std::int64_t hq = static_cast<std::int64_t>(q) * q + fq;
    std::int64_t num = 0, den = 1;
    while (k >= 0) {
      num = hq - env[k].h;
      den = 2 * (static_cast<std::int64_t>(q) - env[k].v);
      // Pop parabola k when the new one already wins at its left end (z[0] = -inf).
      if (k > 0 && num * env[k].z_den <= env[k].z_num * den) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    env[k] = {hq, num, den, fq, q};
  };
  if (left) add(a - 1, 0);
  for (int q = a; q <= b; ++q) {
    const std::int32_t gq = g[q];
    if (gq <= cap) add(q, static_cast<std::int64_t>(gq) * gq);
  }
  if (right) add(b + 1, 0);
  if (k < 0) {
    std::fill(out + a, out + b + 1, kNoTargetSquaredDistance);
    return false;
  }
  // Evaluate segment by segment: parabola j is the lowest for the integers q with
  // z_j < q <= z_{j+1}, i.e. up to floor(z_{j+1}). The double quotient floors exactly: a
  // non-integer num/den lies at least 1/den from an integer, far above the rounding error.
  const int last = k;
  constexpr std::int64_t kMax = kNoTargetSquaredDistance - 1;
  int q = a;
  for (int j = 0; j <= last && q <= b; ++j) {
    int end = b;
    if (j < last) {
      const double z =
          std::floor(static_cast<double>(env[j + 1].z_num) / static_cast<double>(env[j + 1].z_den));
      end = static_cast<int>(std::clamp(z, static_cast<double>(a) - 1.0, static_cast<double>(b)));
    }
    const std::int64_t v = env[j].v;
    const std::int64_t f = env[j].f;
    for (; q <= end; ++q) {
      const std::int64_t d = q - v;
      out[q] = static_cast<std::int32_t>(std::min(d * d + f, kMax));
    }
  }
  return true;
}

// Second pass over a whole row, run by run. Returns false when some run had no site (only
// possible when the grid has no free cell at all).
bool RowPass(const Cell* cells, const std::int32_t* g, int width, std::int32_t cap,
             EnvelopeScratch* s, std::int32_t* out) {
  bool complete = true;
  int x = 0;
  while (x < width) {
    const bool blocked = cells[x] != Cell::kFree;
    const int a = x;
    while (x < width && (cells[x] != Cell::kFree) == blocked) ++x;
    const int b = x - 1;
    // A free run is bounded by blocked cells or the outside ring on both sides; a blocked
    // run by free cells unless it touches the grid edge.
    const bool left = !blocked || a > 0;
    const bool right = !blocked || b < width - 1;
    complete &= EnvelopeRun(g, a, b, left, right, cap, s, out);
  }
  return complete;
}

}  // namespace

std::vector<std::int32_t> SquaredDistanceTransform(const OccupancyGrid& grid,
                                                   std::int32_t max_distance) {
  // Sites higher than the cap cannot bring a result down to cap² or below, so they are
  // skipped; in open space that leaves only the run ends and the envelope is nearly free.
  const std::int32_t cap = std::clamp(max_distance, 0, kColumnInf - 1);
  const int width = grid.width();
  const int height = grid.height();
  std::vector<std::int32_t> out;
  if (grid.empty()) return out;
  std::vector<std::int32_t> g(static_cast<std::size_t>(width) * height);
  VerticalPass(grid, 0, width - 1, g.data(), width);
  out.resize(g.size());
  EnvelopeScratch scratch(width);
  for (int y = 0; y < height; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * width;
    RowPass(grid.cells().data() + row, g.data() + row, width, cap, &scratch, out.data() + row);
  }
  return out;
}

struct Esdf::RowScratch : EnvelopeScratch {
  using EnvelopeScratch::EnvelopeScratch;
};

void Esdf::ComputeRow(const OccupancyGrid& grid, int iy, RowScratch* scratch) {
  const std::size_t row = static_cast<std::size_t>(iy) * width_;
  const Cell* cells = grid.cells().data() + row;
  const bool complete =
      RowPass(cells, column_.data() + row, width_, kColumnInf - 1, scratch, scratch->d2.data());
  const double res = resolution_;
  const double half = 0.5 * res;
  double* sign = scratch->sign.data();
  for (int x = 0; x < width_; ++x) sign[x] = cells[x] == Cell::kFree ? 1.0 : -1.0;
  // Vectorised sqrt (Eigen's packet sqrt does not go through errno-checking libm calls).
  Eigen::Map<const Eigen::ArrayXi> d2(scratch->d2.data(), width_);
  Eigen::Map<const Eigen::ArrayXd> sg(sign, width_);
  Eigen::Map<Eigen::ArrayXd> out(dist_.data() + row, width_);
  out = (d2.cast<double>().sqrt() * res - half) * sg;
  if (!complete) {
    const double no_free = -std::hypot(static_cast<double>(width_), height_) * res;
    for (int x = 0; x < width_; ++x) {
      if (scratch->d2[x] == kNoTargetSquaredDistance) out[x] = no_free;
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
    column_.clear();
    return;
  }
  dist_.resize(n);
  column_.resize(n);
  VerticalPass(grid, 0, width_ - 1, column_.data(), width_);
  RowScratch scratch(width_);
  for (int y = 0; y < height_; ++y) ComputeRow(grid, y, &scratch);
}

void Esdf::UpdateWindow(const OccupancyGrid& grid, int x0, int y0, int x1, int y1) {
  if (grid.width() != width_ || grid.height() != height_ || grid.resolution() != resolution_ ||
      grid.origin() != origin_ || dist_.empty()) {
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
  for (int y = y0; y <= y1; ++y) dirty[y] = 1;  // cell kinds may have flipped here
  std::vector<std::int32_t> g(static_cast<std::size_t>(n) * height_);
  VerticalPass(grid, x0, x1, g.data(), n);
  for (int y = 0; y < height_; ++y) {
    const std::int32_t* fresh = g.data() + static_cast<std::size_t>(y) * n;
    std::int32_t* old = column_.data() + static_cast<std::size_t>(y) * width_ + x0;
    if (!std::equal(fresh, fresh + n, old)) {
      dirty[y] = 1;
      std::copy(fresh, fresh + n, old);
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
  double c00, c10, c01, c11;
  if (i >= 0 && j >= 0 && i + 1 < width_ && j + 1 < height_) {
    // Common case: all four centres inside the grid.
    const double* d = dist_.data() + static_cast<std::size_t>(j) * width_ + i;
    c00 = d[0];
    c10 = d[1];
    c01 = d[width_];
    c11 = d[width_ + 1];
  } else {
    c00 = CellDistance(i, j);
    c10 = CellDistance(i + 1, j);
    c01 = CellDistance(i, j + 1);
    c11 = CellDistance(i + 1, j + 1);
  }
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
