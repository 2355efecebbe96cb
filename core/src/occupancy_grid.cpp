#include "stwp/core/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stwp/core/esdf.hpp"

namespace stwp {

namespace {

constexpr const char* kGridSource = "<occupancy grid>";

// floor(x) as an int, saturated so that far-away or non-finite points stay out of bounds
// without undefined behaviour.
int SaturatedFloor(double x) {
  constexpr double kLimit = 1 << 30;
  if (std::isnan(x)) return std::numeric_limits<int>::min();
  return static_cast<int>(std::floor(std::clamp(x, -kLimit, kLimit)));
}

}  // namespace

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, const Vec2& origin,
                             Cell fill) {
  if (width <= 0) {
    throw InputError(kGridSource, "width", std::to_string(width), "must be > 0");
  }
  if (height <= 0) {
    throw InputError(kGridSource, "height", std::to_string(height), "must be > 0");
  }
  if (static_cast<long long>(width) * height > (1LL << 31) - 1) {
    throw InputError(kGridSource, "width*height",
                     std::to_string(static_cast<long long>(width) * height),
                     "must be < 2^31 cells");
  }
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    throw InputError(kGridSource, "resolution", FormatNumber(resolution), "must be finite and > 0");
  }
  if (!origin.allFinite()) {
    throw InputError(kGridSource, "origin",
                     FormatNumber(origin.x()) + ", " + FormatNumber(origin.y()), "must be finite");
  }
  width_ = width;
  height_ = height;
  resolution_ = resolution;
  origin_ = origin;
  cells_.assign(static_cast<std::size_t>(width) * height, fill);
}

bool OccupancyGrid::InBoundsWorld(const Vec2& p) const {
  const Vec2i c = WorldToCell(p);
  return InBounds(c.x(), c.y());
}

bool OccupancyGrid::IsBlockedWorld(const Vec2& p) const {
  const Vec2i c = WorldToCell(p);
  return IsBlocked(c.x(), c.y());
}

Vec2i OccupancyGrid::WorldToCell(const Vec2& p) const {
  return Vec2i(SaturatedFloor((p.x() - origin_.x()) / resolution_),
               SaturatedFloor((p.y() - origin_.y()) / resolution_));
}

Vec2 OccupancyGrid::CellToWorld(int ix, int iy) const {
  return origin_ + resolution_ * Vec2(ix + 0.5, iy + 0.5);
}

void OccupancyGrid::FillCircle(const Vec2& center, double radius, Cell value) {
  if (!center.allFinite()) {
    throw InputError(kGridSource, "circle.center",
                     FormatNumber(center.x()) + ", " + FormatNumber(center.y()), "must be finite");
  }
  if (!std::isfinite(radius) || radius < 0.0) {
    throw InputError(kGridSource, "circle.radius", FormatNumber(radius), "must be finite and >= 0");
  }
  if (empty()) return;
  const Vec2i lo = WorldToCell(center - Vec2::Constant(radius));
  const Vec2i hi = WorldToCell(center + Vec2::Constant(radius));
  const int x0 = std::max(lo.x(), 0), x1 = std::min(hi.x(), width_ - 1);
  const int y0 = std::max(lo.y(), 0), y1 = std::min(hi.y(), height_ - 1);
  const double r2 = radius * radius;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if ((CellToWorld(ix, iy) - center).squaredNorm() <= r2) set(ix, iy, value);
    }
  }
}

void OccupancyGrid::FillPolygon(const std::vector<Vec2>& vertices, Cell value) {
  if (vertices.size() < 3) {
    throw InputError(kGridSource, "polygon.vertices", std::to_string(vertices.size()),
                     "needs at least 3 vertices");
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      throw InputError(kGridSource, "polygon.vertices[" + std::to_string(i) + "]",
                       FormatNumber(vertices[i].x()) + ", " + FormatNumber(vertices[i].y()),
                       "must be finite");
    }
  }
  if (empty()) return;
  double ymin = vertices[0].y(), ymax = ymin;
  for (const Vec2& v : vertices) {
    ymin = std::min(ymin, v.y());
    ymax = std::max(ymax, v.y());
  }
  const int y0 = std::max(WorldToCell(Vec2(origin_.x(), ymin)).y(), 0);
  const int y1 = std::min(WorldToCell(Vec2(origin_.x(), ymax)).y(), height_ - 1);
  std::vector<double> xs;
  const std::size_t n = vertices.size();
  // Scanline over cell-centre rows; a centre is inside when an odd number of edges cross the
  // ray to its left (half-open edge rule, so shared vertices are counted once).
  for (int iy = y0; iy <= y1; ++iy) {
    const double yc = origin_.y() + (iy + 0.5) * resolution_;
    xs.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& a = vertices[i];
      const Vec2& b = vertices[(i + 1) % n];
      if ((a.y() <= yc && yc < b.y()) || (b.y() <= yc && yc < a.y())) {
        xs.push_back(a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      // Centres cx = origin + (ix + 0.5) res with xs[k] <= cx < xs[k+1].
      const double a = (xs[k] - origin_.x()) / resolution_ - 0.5;
      const double b = (xs[k + 1] - origin_.x()) / resolution_ - 0.5;
      const int ix0 = std::max(-SaturatedFloor(-a), 0);               // ceil(a)
      const int ix1 = std::min(-SaturatedFloor(-b) - 1, width_ - 1);  // ceil(b) - 1
      for (int ix = ix0; ix <= ix1; ++ix) set(ix, iy, value);
    }
  }
}

OccupancyGrid OccupancyGrid::Inflated(double radius) const {
  if (!std::isfinite(radius) || radius < 0.0) {
    throw InputError(kGridSource, "inflation radius", FormatNumber(radius),
                     "must be finite and >= 0");
  }
  OccupancyGrid out = *this;
  if (empty()) return out;
  // A cell is inflated when its squared centre distance in cells, an integer, is at most
  // (radius / resolution)². The small relative slack keeps radius = k * resolution exact
  // despite rounding in the division (0.3 / 0.05 = 6.000000000000001).
  const double r_cells = radius / resolution_;
  const double limit = std::floor(r_cells * r_cells * (1.0 + 1e-12) + 1e-9);
  const double bound = std::min(std::ceil(r_cells) + 1.0, 1e9);
  const std::vector<std::int32_t> d2 =
      SquaredDistanceTransform(*this, static_cast<std::int32_t>(bound));
  const std::int64_t r2 = static_cast<std::int64_t>(std::min(limit, 4.0e18));
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    if (cells_[i] == Cell::kFree && d2[i] <= r2) out.cells_[i] = Cell::kOccupied;
  }
  return out;
}

OccupancyGrid OccupancyGrid::Subdivided(int k) const {
  if (k < 1) throw InputError(kGridSource, "subdivision", std::to_string(k), "must be >= 1");
  if (k == 1) return *this;
  OccupancyGrid out(width_ * k, height_ * k, resolution_ / k, origin_);
  for (int iy = 0; iy < out.height_; ++iy) {
    const Cell* src = cells_.data() + static_cast<std::size_t>(iy / k) * width_;
    Cell* dst = out.cells_.data() + static_cast<std::size_t>(iy) * out.width_;
    for (int ix = 0; ix < out.width_; ++ix) dst[ix] = src[ix / k];
  }
  return out;
}

int OccupancyGrid::CountBlocked() const {
  return static_cast<int>(
      std::count_if(cells_.begin(), cells_.end(), [](Cell c) { return c != Cell::kFree; }));
}

}  // namespace stwp
