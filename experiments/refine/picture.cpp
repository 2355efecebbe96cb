#include "picture.hpp"

#include <algorithm>
#include <cmath>

#include "stwp/core/image.hpp"

namespace stwp::refine {

void WriteRefinePicture(const backend::RefineProblem& problem, const backend::RefineResult& result,
                        const std::string& path) {
  const StaticMap& map = *problem.map;
  const double res = map.raw.resolution();
  const int scale = 3;  // pixels per cell
  Vec2 lo = problem.initial.control_points().rowwise().minCoeff();
  Vec2 hi = problem.initial.control_points().rowwise().maxCoeff();
  if (!result.refined.empty()) {
    lo = lo.cwiseMin(Vec2(result.refined.control_points().rowwise().minCoeff()));
    hi = hi.cwiseMax(Vec2(result.refined.control_points().rowwise().maxCoeff()));
  }
  lo -= Vec2(1.5, 1.5);
  hi += Vec2(1.5, 1.5);
  const Vec2i c0 = map.raw.WorldToCell(lo), c1 = map.raw.WorldToCell(hi);
  const int w = (c1.x() - c0.x() + 1) * scale, h = (c1.y() - c0.y() + 1) * scale;
  RgbImage img(w, h);
  auto px = [&](const Vec2& p, int rgb[3], int radius) {
    const int x = static_cast<int>(((p.x() - map.raw.origin().x()) / res - c0.x()) * scale);
    const int y = h - 1 - static_cast<int>(((p.y() - map.raw.origin().y()) / res - c0.y()) * scale);
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        if (x + dx < 0 || y + dy < 0 || x + dx >= w || y + dy >= h) continue;
        img.Set(x + dx, y + dy, rgb[0], rgb[1], rgb[2]);
      }
    }
  };
  for (int iy = c0.y(); iy <= c1.y(); ++iy) {
    for (int ix = c0.x(); ix <= c1.x(); ++ix) {
      std::uint8_t v = 255;
      if (map.raw.IsBlocked(ix, iy)) {
        v = 0;
      } else if (map.inflated.IsBlocked(ix, iy)) {
        v = 190;
      }
      for (int sy = 0; sy < scale; ++sy) {
        for (int sx = 0; sx < scale; ++sx) {
          img.Set((ix - c0.x()) * scale + sx, h - 1 - ((iy - c0.y()) * scale + sy), v, v, v);
        }
      }
    }
  }
  auto line = [&](const Vec2& a, const Vec2& b, int rgb[3], int radius) {
    const int m = std::max(1, static_cast<int>((b - a).norm() / (0.25 * res)));
    for (int k = 0; k <= m; ++k) px(a + (b - a) * (static_cast<double>(k) / m), rgb, radius);
  };
  int red[3] = {220, 30, 30}, blue[3] = {30, 60, 220}, green[3] = {20, 160, 40},
      orange[3] = {240, 140, 0}, dark[3] = {0, 0, 120};
  const Eigen::Matrix2Xd& q0 = problem.initial.control_points();
  for (int j = 0; j + 1 < q0.cols(); ++j) line(q0.col(j), q0.col(j + 1), red, 0);
  // Obstacles: disc at t = 0, their predicted track over the horizon, and (magenta) the
  // robot and the obstacles at the first obstacle violation of the returned spline.
  const double horizon =
      result.spline.empty() ? problem.initial.duration() : result.spline.duration();
  auto disc = [&](const Vec2& c, double r, int rgb[3]) {
    for (int k = 0; k < 64; ++k) {
      const double a = 2.0 * M_PI * k / 64;
      px(c + r * Vec2(std::cos(a), std::sin(a)), rgb, 1);
    }
  };
  for (const auto& o : problem.obstacles) {
    disc(o.position, o.radius, orange);
    line(o.position, o.PositionAt(horizon), orange, 0);
  }
  if (result.check.first_obstacle_hit_time >= 0.0 && !result.spline.empty()) {
    int magenta[3] = {200, 0, 200};
    const double t = result.check.first_obstacle_hit_time;
    disc(result.spline.Evaluate(t), map.robot_radius, magenta);
    for (const auto& o : problem.obstacles) disc(o.PositionAt(t), o.radius, magenta);
  }
  for (const auto& pair : result.constraints.pairs) {
    px(pair.p, green, 2);
    line(pair.p, pair.p + 0.4 * pair.v, green, 0);
  }
  if (!result.refined.empty()) {
    const auto samples = result.refined.Sample(0.01);
    for (size_t k = 0; k + 1 < samples.size(); ++k) line(samples[k], samples[k + 1], blue, 1);
    const Eigen::Matrix2Xd& q = result.refined.control_points();
    for (int j = 0; j < q.cols(); ++j) px(q.col(j), dark, 2);
  }
  WritePng(img, path);
}

}  // namespace stwp::refine
