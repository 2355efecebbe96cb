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
// of arrays; entry j is a plateau of sites lo[j]..hi[j] of equal height f[j] (see
// EnvelopeRun), lowest for the integers start[j] <= q < start[j + 1], with value low[j] at
// start[j].
struct EnvelopeScratch {
  explicit EnvelopeScratch(int width)
      : lo(width + 3), hi(width + 3), start(width + 3), f(width + 3), low(width + 3) {}
  std::vector<std::int32_t> lo, hi, start;
  std::vector<std::int64_t> f;
  std::vector<std::int64_t> low;
};

// Value at x of the plateau entry [lo, hi] of height f: the distance from x to the nearest of
// its sites, squared, plus f.
inline std::int64_t PlateauValue(std::int32_t lo, std::int32_t hi, std::int64_t f, std::int64_t x) {
  const std::int64_t d = std::max<std::int64_t>({lo - x, x - hi, 0});
  return d * d + f;
}

// For parabolas with apexes v < u and heights fv, fu crossing at a point >= 0: the
// first integer x at which (x - u)² + fu < (x - v)² + fv, i.e. x > num / den with
// num = (u² + fu) - (v² + fv) >= 0, den = 2 (u - v) > 0; the integer division truncates to
// the floor.
inline std::int64_t ParabolaTakeover(std::int64_t v, std::int64_t fv, std::int64_t u,
                                     std::int64_t fu) {
  const std::uint64_t num = static_cast<std::uint64_t>((u * u + fu) - (v * v + fv));
  const std::uint64_t den = 2 * static_cast<std::uint64_t>(u - v);
  // 32-bit division when it suffices (always, for grids below 32768 cells a side).
  const std::uint64_t quotient =
      num <= UINT32_MAX ? static_cast<std::uint32_t>(num) / static_cast<std::uint32_t>(den)
                        : num / den;
  return static_cast<std::int64_t>(quotient) + 1;
}

// floor(sqrt(n)) for n >= 0: the double square root, corrected by one where rounding could
// have crossed an integer (never for n < 2^52).
inline std::int64_t IntSqrt(std::int64_t n) {
  auto r = static_cast<std::int64_t>(std::sqrt(static_cast<double>(n)));
  while (r * r > n) --r;
  while ((r + 1) * (r + 1) <= n) ++r;
  return r;
}

// First q' in [q, end) with g[q'] != value, or end. Compares four values at a time.
inline int PlateauEnd(const std::int32_t* g, int q, int end, std::int32_t value) {
#if defined(__SSE2__)
  const __m128i v = _mm_set1_epi32(value);
  for (; q + 4 <= end; q += 4) {
    const __m128i eq = _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(g + q)), v);
    if (_mm_movemask_epi8(eq) != 0xFFFF) break;
  }
#endif
  while (q < end && g[q] == value) ++q;
  return q;
}

// Second pass on one run [a, b] of same-kind cells of a row: for every q, D2(q) = min over
// sites s of (q - s)² + g[s]², the sites being the run's cells with g <= cap (< kColumnInf)
// plus, when present, the other-kind cells a - 1 and b + 1 (g = 0).
//
// Pruning (it never changes a result, because a skipped site can at best tie): a cell q of a
// run bounded on both sides is at most min(q - a + 1, b + 1 - q) <= floor((L + 1) / 2) cells
// from an end site (L = b - a + 1), so a site with g >= floor((L + 1) / 2) never beats the
// ends; with one end only the bound is L.
//
// Plateaus. Consecutive sites lo..hi of equal height f (runs of equal column distance, e.g.
// along a wall; on map1 265k sites form 47k plateaus) enter the envelope as ONE entry, the
// function
//   E(x) = f + dist(x, [lo, hi])² = f + max(0, lo - x, x - hi)²,
// which at every integer x equals the minimum of the plateau's parabolas (the nearest site of
// the plateau is clamp(x, lo, hi)). E is a left arm (x - lo)² + f, a flat bottom f and a right
// arm (x - hi)² + f. For entries A = [lo_A, p] and B = [r, hi_B] with p < r the difference
// D = E_B - E_A strictly falls with x on every piece: B's arm falls or is flat while A's rises
// or is flat, never both flat; where both are arms D is linear with slope -2 (apex distance).
// So, as for single parabolas, B is strictly lower exactly from some takeover point on, and
// the envelope algorithm (Meijster et al.'s form of Felzenszwalb-Huttenlocher) carries over:
// adding B, while B is no higher than the top entry at the top's start, the top can never be
// strictly needed again and is popped (D falls, so B stays no higher from there on);
// otherwise B takes over at the first integer w with D(w) < 0 (w > start(top), so every kept
// segment holds at least one integer), and is kept only if w <= b. All arithmetic is exact
// integer arithmetic, so the result is the same as with one entry per site.

// The takeover point of the envelope: the first integer at which plateau B = [r, hi_b] of
// height fb is strictly lower than plateau A = [lo_a, p] of height fa (p < r), given that
// D = E_B - E_A > 0 at A's start x0 >= 0. D falls, so the sign of D at the pieces' ends tells
// which piece holds D's root; there it is the crossing of two arms (ParabolaTakeover) or of an
// arm and a flat bottom (IntSqrt). ParabolaTakeover is used only where its crossing is D's
// root (beyond x0 >= 0) or lies beyond r >= 0, so that crossing is not negative.
std::int64_t PlateauTakeover(std::int32_t lo_a, std::int32_t p, std::int64_t fa, std::int32_t r,
                             std::int32_t hi_b, std::int64_t fb) {
  auto diff = [&](std::int64_t x) {
    return PlateauValue(r, hi_b, fb, x) - PlateauValue(lo_a, p, fa, x);
  };
  if (diff(p) < 0) {  // B lower already at A's right end
    // Left of lo_a both are left arms; on [lo_a, p] B's left arm meets A's bottom:
    // (r - x)² < fa - fb, i.e. r - x <= isqrt(fa - fb - 1) (here fa - fb > (r - p)² >= 1).
    if (diff(lo_a) < 0) return ParabolaTakeover(lo_a, fa, r, fb);
    return r - IntSqrt(fa - fb - 1);
  }
  // On [p, r] A's right arm meets B's left arm.
  const std::int64_t w = ParabolaTakeover(p, fa, r, fb);
  if (w <= r) return w;
  // Beyond r (so D(r) >= 0, fb - fa >= (r - p)²): on [r, hi_b] A's right arm meets B's
  // bottom, (x - p)² > fb - fa, i.e. x - p >= isqrt(fb - fa) + 1; beyond hi_b both are right
  // arms.
  if (diff(hi_b) < 0) return p + IntSqrt(fb - fa) + 1;
  return ParabolaTakeover(p, fa, hi_b, fb);
}

// Builds the lower envelope of run [a, b] (see above) in s; returns the index of its last
// entry, or -1 when the run has no site.
int BuildEnvelope(const std::int32_t* g, int a, int b, bool left, bool right, std::int32_t cap,
                  EnvelopeScratch* s) {
  std::int32_t* const lo = s->lo.data();
  std::int32_t* const hi = s->hi.data();
  std::int32_t* const start = s->start.data();
  std::int64_t* const f = s->f.data();
  std::int64_t* const low = s->low.data();
  const std::int32_t len = b - a + 1;
  std::int32_t limit = cap + 1;  // sites need g < limit
  if (left && right) {
    limit = std::min(limit, (len + 1) / 2);
  } else if (left || right) {
    limit = std::min(limit, len);
  }
  int k = -1;  // top of the envelope
  auto add = [&](std::int32_t r, std::int32_t hi_b, std::int64_t fb) {
    while (k >= 0) {
      if (low[k] < PlateauValue(r, hi_b, fb, start[k])) break;  // top stays lowest at its start
      --k;
    }
    std::int64_t w = a;
    if (k >= 0) {
      w = PlateauTakeover(lo[k], hi[k], f[k], r, hi_b, fb);
      if (w > b) return;
    }
    ++k;
    lo[k] = r;
    hi[k] = hi_b;
    start[k] = static_cast<std::int32_t>(w);
    f[k] = fb;
    low[k] = PlateauValue(r, hi_b, fb, w);
  };
  if (left) add(a - 1, a - 1, 0);
  for (int q = a; q <= b;) {
    const std::int32_t gq = g[q];
    const int first = q;
    ++q;
    if (gq >= limit) continue;
    q = PlateauEnd(g, q, b + 1, gq);
    add(first, q - 1, static_cast<std::int64_t>(gq) * gq);
  }
  if (right) add(b + 1, b + 1, 0);
  return k;
}

// Second pass on run [a, b]: hands D2 to `out` piece by piece (see SquaredOut).
template <class Out>
void EnvelopeRun(const std::int32_t* g, int a, int b, bool left, bool right, std::int32_t cap,
                 EnvelopeScratch* s, Out& out) {
  const int k = BuildEnvelope(g, a, b, left, right, cap, s);
  const std::int32_t* const lo = s->lo.data();
  const std::int32_t* const hi = s->hi.data();
  std::int32_t* const start = s->start.data();
  const std::int64_t* const f = s->f.data();
  if (k < 0) {
    out.NoSite(a, b);
    return;
  }
  // Hand over segment by segment: left arm, flat bottom, right arm.
  start[k + 1] = b + 1;
  for (int j = 0; j <= k; ++j) {
    const int end = start[j + 1];
    const int left_end = std::min(lo[j], end), flat_end = std::min(hi[j] + 1, end);
    int q = start[j];
    if (q < left_end) out.Parabola(q, left_end, lo[j], f[j]), q = left_end;
    if (q < flat_end) out.Flat(q, flat_end, f[j]), q = flat_end;
    if (q < end) out.Parabola(q, end, hi[j], f[j]);
  }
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

// Receivers of the second pass's values D2 for SquaredDistanceTransform and for Esdf. Each
// gets, run by run (Begin), the pieces of the envelope: D2(q) = (q - apex)² + f on
// [q0, q1) (Parabola), D2(q) = f (Flat), or no site at all (NoSite; only a blocked run when
// the grid has no free cell). Values are capped at kMax.
constexpr std::int64_t kMax = kNoTargetSquaredDistance - 1;

// Squared distances in cells² (SquaredDistanceTransform).
struct SquaredOut {
  std::int32_t* out;
  void Begin(bool /*blocked*/) {}
  void Parabola(int q0, int q1, std::int64_t apex, std::int64_t f) {
    for (int q = q0; q < q1; ++q) {
      out[q] = static_cast<std::int32_t>(std::min((q - apex) * (q - apex) + f, kMax));
    }
  }
  void Flat(int q0, int q1, std::int64_t f) {
    std::fill(out + q0, out + q1, static_cast<std::int32_t>(std::min(f, kMax)));
  }
  void NoSite(int q0, int q1) { std::fill(out + q0, out + q1 + 1, kNoTargetSquaredDistance); }
};

// Signed metres at cell centres (Esdf), written directly (no squared-distance buffer):
// sqrt(D2) * res - res / 2, negated in blocked cells (negating a rounded result is exact, so
// that equals res / 2 - sqrt(D2) * res). min(D2, kMax) is formed in double and still exact:
// when D2 <= kMax every intermediate is an integer below 2^31; when it is larger, rounding
// (monotone) cannot bring it below kMax, which is representable. A flat bottom costs one
// square root for all its cells.
struct MetresOut {
  MetresOut(double* out_, double res_, int width_, int height_)
      : out(out_), res(res_), half(0.5 * res_), width(width_), height(height_) {}
  double* out;
  double res, half;
  int width, height;  // of the grid
  bool negate = false;
  void Begin(bool blocked) { negate = blocked; }
  double Metres(double d2) const {
    const double r = std::sqrt(std::min(d2, static_cast<double>(kMax))) * res - half;
    return negate ? -r : r;
  }
  void Parabola(int q0, int q1, std::int64_t apex, std::int64_t f) {
    int q = q0;
    const double fd = static_cast<double>(f);
#if defined(__SSE2__)
    // Two cells per step; packed sqrt has no errno side path, unlike std::sqrt.
    const __m128d vres = _mm_set1_pd(res), vhalf = _mm_set1_pd(half), vf = _mm_set1_pd(fd);
    const __m128d vmax = _mm_set1_pd(static_cast<double>(kMax)), two = _mm_set1_pd(2.0);
    const __m128d sign = _mm_set1_pd(negate ? -0.0 : 0.0);
    __m128d dq = _mm_set_pd(static_cast<double>(q + 1 - apex), static_cast<double>(q - apex));
    for (; q + 2 <= q1; q += 2) {
      const __m128d d2 = _mm_min_pd(_mm_add_pd(_mm_mul_pd(dq, dq), vf), vmax);
      const __m128d r = _mm_sub_pd(_mm_mul_pd(_mm_sqrt_pd(d2), vres), vhalf);
      _mm_storeu_pd(out + q, _mm_xor_pd(r, sign));
      dq = _mm_add_pd(dq, two);
    }
#endif
    for (; q < q1; ++q) {
      const double d = static_cast<double>(q - apex);
      out[q] = Metres(d * d + fd);
    }
  }
  void Flat(int q0, int q1, std::int64_t f) {
    std::fill(out + q0, out + q1, Metres(static_cast<double>(f)));
  }
  // A grid without free cells gets -hypot(width, height) * res in every cell.
  void NoSite(int q0, int q1) {
    std::fill(out + q0, out + q1 + 1, -std::hypot(static_cast<double>(width), height) * res);
  }
};

// Second pass over a whole row, run by run.
template <class Out>
void RowPass(const Cell* cells, const std::int32_t* g, int width, std::int32_t cap,
             EnvelopeScratch* s, Out& out) {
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
    out.Begin(blocked);
    EnvelopeRun(g, a, b, left, right, cap, s, out);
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
    SquaredOut sink{out.data() + row};
    RowPass(grid.cells().data() + row, g.data() + row, width, cap, &scratch, sink);
  }
  return out;
}

struct Esdf::RowScratch : EnvelopeScratch {
  using EnvelopeScratch::EnvelopeScratch;
};

void Esdf::ComputeRow(const OccupancyGrid& grid, int iy, RowScratch* scratch) {
  const std::size_t row = static_cast<std::size_t>(iy) * width_;
  MetresOut sink(dist_.data() + row, resolution_, width_, height_);
  RowPass(grid.cells().data() + row, column_.data() + row, width_, kColumnInf - 1, scratch, sink);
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
