#include "stwp/core/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
//
// Downward sweep: distance to the nearest other-kind cell above (or the top edge).
void DownSweep(const OccupancyGrid& grid, int x0, int x1, std::int32_t* g, int g_stride) {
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
}

// Upward sweep for row y (row y + 1 already final): also take the nearest other-kind cell
// below (or the bottom edge). Done row by row so that Recompute can run the second pass on a
// row while its g is still in cache.
void UpSweepRow(const OccupancyGrid& grid, int x0, int x1, int y, std::int32_t* g,
                int g_stride) {
  const int width = grid.width();
  const int n = x1 - x0 + 1;
  const auto* cells = reinterpret_cast<const std::uint8_t*>(grid.cells().data());
  const std::uint8_t* row = cells + static_cast<std::size_t>(y) * width + x0;
  std::int32_t* out = g + static_cast<std::size_t>(y) * g_stride;
  if (y == grid.height() - 1) {
    for (int i = 0; i < n; ++i) out[i] = row[i] != 0 ? out[i] : std::min(out[i], 1);
    return;
  }
  const std::uint8_t* below = row + width;
  const std::int32_t* next = out + g_stride;
  for (int i = 0; i < n; ++i) {
    const std::int32_t same = -static_cast<std::int32_t>((row[i] != 0) == (below[i] != 0));
    out[i] = std::min(out[i], 1 + (next[i] & same));
  }
}

void VerticalPass(const OccupancyGrid& grid, int x0, int x1, std::int32_t* g, int g_stride) {
  DownSweep(grid, x0, x1, g, g_stride);
  for (int y = grid.height() - 1; y >= 0; --y) UpSweepRow(grid, x0, x1, y, g, g_stride);
}

// Buffers of the second pass, sized for one row. The lower envelope is kept as a structure
// of arrays: parabola j has its apex at site[j], height f[j] = g(site[j])², h[j] = site[j]² +
// f[j], and is the lowest one for the integers start[j] <= q < start[j + 1].
struct EnvelopeScratch {
  explicit EnvelopeScratch(int width)
      : site(width + 3), start(width + 3), f(width + 3), h(width + 3), low(width + 3),
        d2(width) {}
  std::vector<std::int32_t> site, start;
  std::vector<std::int64_t> f, h;
  std::vector<std::int64_t> low;  // value of parabola j at start[j]
  std::vector<std::int32_t> d2;  // squared distances of the current row (negated if blocked)
};

// Second pass on one run [a, b] of same-kind cells of a row: out[q] = sign * min over sites s
// of (q - s)² + g[s]², the sites being the run's cells with g <= cap (< kColumnInf) plus, when
// present, the other-kind cells a - 1 and b + 1 (g = 0); sign is +1 or -1. Returns false when
// there is no site at all (out is then sign * kNoTargetSquaredDistance).
//
// Pruning (it never changes a result, because a skipped site can at best tie): a cell q of a
// run bounded on both sides is at most min(q - a + 1, b + 1 - q) <= floor((L + 1) / 2) cells
// from an end site (L = b - a + 1), so a site with g >= floor((L + 1) / 2) never beats the
// ends; with one end only the bound is L.
//
// The envelope (Meijster et al.'s form of Felzenszwalb-Huttenlocher) is built in exact integer
// arithmetic. For sites v < u the difference of the parabolas,
//   P_u(x) - P_v(x) = (u² + f_u) - (v² + f_v) - 2 x (u - v),
// falls with x, so u is strictly lower exactly for x > sep = num / den with
// num = (u² + f_u) - (v² + f_v), den = 2 (u - v) > 0, i.e. from x = floor(sep) + 1 on.
// Adding u: while u is already no higher than the top parabola at that parabola's start, the
// top can never be strictly needed again and is popped. Otherwise u takes over at
// w = floor(sep) + 1 > start(top) (so every kept segment holds at least one integer), and is
// kept only if w <= b. Since the top is strictly lower than u at its start >= a >= 0,
// sep > 0 and the integer division truncates to the floor.
bool EnvelopeRun(const std::int32_t* g, int a, int b, bool left, bool right, std::int32_t cap,
                 std::int32_t sign, EnvelopeScratch* s, std::int32_t* out) {
  std::int32_t* const site = s->site.data();
  std::int32_t* const start = s->start.data();
  std::int64_t* const f = s->f.data();
  std::int64_t* const h = s->h.data();
  std::int64_t* const low = s->low.data();
  const std::int32_t len = b - a + 1;
  std::int32_t limit = cap + 1;  // sites need g < limit
  if (left && right) {
    limit = std::min(limit, (len + 1) / 2);
  } else if (left || right) {
    limit = std::min(limit, len);
  }
  int k = -1;  // top of the envelope
  auto add = [&](std::int32_t u, std::int64_t fu) {
    const std::int64_t hu = static_cast<std::int64_t>(u) * u + fu;
    // Fast path for a plateau (about 70% of the sites on typical maps): the top is u - 1 with
    // the same height and starts left of u. Then the top is lower at its start (it is closer),
    // and sep = ((u² + f) - ((u - 1)² + f)) / 2 = u - 1/2, so u takes over exactly at u, which
    // is <= b (u is a cell of the run: the end site b + 1 has f = 0, no run cell has).
    if (k >= 0 && site[k] == u - 1 && f[k] == fu && start[k] < u) {
      ++k;
      site[k] = u;
      start[k] = u;
      f[k] = fu;
      h[k] = hu;
      low[k] = fu;
      return;
    }
    while (k >= 0) {
      const std::int64_t du = start[k] - u;
      if (low[k] < du * du + fu) break;  // the top stays lowest at its start
      --k;
    }
    if (k < 0) {
      k = 0;
      site[0] = u;
      start[0] = a;
      f[0] = fu;
      h[0] = hu;
      low[0] = static_cast<std::int64_t>(a - u) * (a - u) + fu;
      return;
    }
    const std::uint64_t num = static_cast<std::uint64_t>(hu - h[k]);
    const std::uint64_t den = 2 * static_cast<std::uint64_t>(u - site[k]);
    // 32-bit division when it suffices (always, for grids below 32768 cells a side).
    const std::uint64_t w =
        (num <= UINT32_MAX ? static_cast<std::uint32_t>(num) / static_cast<std::uint32_t>(den)
                           : num / den) + 1;
    if (w <= static_cast<std::uint64_t>(b)) {
      ++k;
      site[k] = u;
      start[k] = static_cast<std::int32_t>(w);
      f[k] = fu;
      h[k] = hu;
      low[k] = (static_cast<std::int64_t>(w) - u) * (static_cast<std::int64_t>(w) - u) + fu;
    }
  };
  if (left) add(a - 1, 0);
  for (int q = a; q <= b; ++q) {
    const std::int32_t gq = g[q];
    if (gq < limit) add(q, static_cast<std::int64_t>(gq) * gq);
  }
  if (right) add(b + 1, 0);
  if (k < 0) {
    std::fill(out + a, out + b + 1, sign * kNoTargetSquaredDistance);
    return false;
  }
  // Evaluate segment by segment.
  start[k + 1] = b + 1;
  constexpr std::int64_t kMax = kNoTargetSquaredDistance - 1;
  for (int j = 0; j <= k; ++j) {
    const std::int64_t v = site[j];
    const std::int64_t fj = f[j];
    const int end = start[j + 1];
    for (int q = start[j]; q < end; ++q) {
      const std::int64_t d = q - v;
      out[q] = sign * static_cast<std::int32_t>(std::min(d * d + fj, kMax));
    }
  }
  return true;
}

// First x in [x, width) whose cell is of a different kind than `blocked`, or width. Scans
// eight cells at a time (free cells are zero bytes, blocked ones non-zero).
int RunEnd(const Cell* cells, int x, int width, bool blocked) {
  constexpr std::uint64_t kLow = 0x0101010101010101ull, kHigh = 0x8080808080808080ull;
  for (; x + 8 <= width; x += 8) {
    std::uint64_t w;
    std::memcpy(&w, cells + x, 8);
    // Free run: stop at a word holding a non-zero byte. Blocked run: stop at a word holding a
    // zero byte ((w - 0x01..) & ~w & 0x80.. is non-zero iff some byte of w is zero).
    const bool stop = blocked ? ((w - kLow) & ~w & kHigh) != 0 : w != 0;
    if (stop) break;
  }
  while (x < width && (cells[x] != Cell::kFree) == blocked) ++x;
  return x;
}

// Second pass over a whole row, run by run. With `signed_output` the blocked cells' values are
// negated. Returns false when some run had no site (only possible when the grid has no free
// cell at all).
bool RowPass(const Cell* cells, const std::int32_t* g, int width, std::int32_t cap,
             bool signed_output, EnvelopeScratch* s, std::int32_t* out) {
  bool complete = true;
  int x = 0;
  while (x < width) {
    const bool blocked = cells[x] != Cell::kFree;
    const int a = x;
    x = RunEnd(cells, x, width, blocked);
    const int b = x - 1;
    // A free run is bounded by blocked cells or the outside ring on both sides; a blocked
    // run by free cells unless it touches the grid edge.
    const bool left = !blocked || a > 0;
    const bool right = !blocked || b < width - 1;
    const std::int32_t sign = blocked && signed_output ? -1 : 1;
    complete &= EnvelopeRun(g, a, b, left, right, cap, sign, s, out);
  }
  return complete;
}

// Signed squared distances (negative in blocked cells) to metres at cell centres:
// sign * (sqrt(|d2|) * res - res / 2). Negating a rounded result is exact, so this equals
// computing the blocked value as res / 2 - sqrt(d2) * res.
void SignedSquaredToMetres(const std::int32_t* d2, int n, double res, double* out) {
  const double half = 0.5 * res;
  int i = 0;
#if defined(__SSE2__)
  // Two cells per step; packed sqrt has no errno side path, unlike std::sqrt.
  const __m128d vres = _mm_set1_pd(res), vhalf = _mm_set1_pd(half);
  const __m128d sign_bit = _mm_set1_pd(-0.0);
  for (; i + 2 <= n; i += 2) {
    const __m128d x = _mm_cvtepi32_pd(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(d2 + i)));
    const __m128d mag = _mm_sqrt_pd(_mm_andnot_pd(sign_bit, x));
    const __m128d r = _mm_sub_pd(_mm_mul_pd(mag, vres), vhalf);
    _mm_storeu_pd(out + i, _mm_xor_pd(r, _mm_and_pd(sign_bit, x)));
  }
#endif
  for (; i < n; ++i) {
    const double r = std::sqrt(std::abs(static_cast<double>(d2[i]))) * res - half;
    out[i] = d2[i] < 0 ? -r : r;
  }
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
    RowPass(grid.cells().data() + row, g.data() + row, width, cap, false, &scratch,
            out.data() + row);
  }
  return out;
}

struct Esdf::RowScratch : EnvelopeScratch {
  using EnvelopeScratch::EnvelopeScratch;
};

void Esdf::ComputeRow(const OccupancyGrid& grid, int iy, RowScratch* scratch) {
  const std::size_t row = static_cast<std::size_t>(iy) * width_;
  const Cell* cells = grid.cells().data() + row;
  std::int32_t* d2 = scratch->d2.data();
  const bool complete =
      RowPass(cells, column_.data() + row, width_, kColumnInf - 1, true, scratch, d2);
  double* out = dist_.data() + row;
  SignedSquaredToMetres(d2, width_, resolution_, out);
  if (!complete) {
    const double no_free = -std::hypot(static_cast<double>(width_), height_) * resolution_;
    for (int x = 0; x < width_; ++x) {
      if (d2[x] == -kNoTargetSquaredDistance) out[x] = no_free;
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
  // The first pass's upward sweep and the second pass go together, bottom row first, so each
  // row's first-pass distances are used while still in cache.
  DownSweep(grid, 0, width_ - 1, column_.data(), width_);
  RowScratch scratch(width_);
  for (int y = height_ - 1; y >= 0; --y) {
    UpSweepRow(grid, 0, width_ - 1, y, column_.data(), width_);
    ComputeRow(grid, y, &scratch);
  }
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
