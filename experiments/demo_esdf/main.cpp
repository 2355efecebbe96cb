// stwp-demo-esdf: computes the exact signed ESDF of the built-in office map (or --map YAML)
// and writes it as a PNG: free space coloured by clearance, obstacles in grey shades by
// depth, the zero level (obstacle boundaries) in white, the robot-radius level in orange,
// and for the office the route from OfficeStart() to OfficeGoal() in red.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "../common/exit_codes.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/esdf.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/image.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/sim/office_map.hpp"

namespace {

using stwp::Vec2;

// Perceptually ordered colour ramp (dark blue -> teal -> green -> yellow), t in [0, 1].
std::array<std::uint8_t, 3> Ramp(double t) {
  static const double kStops[][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(static_cast<int>(t), 3);
  const double f = t - i;
  std::array<std::uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) {
    c[k] = static_cast<std::uint8_t>(
        std::lround(kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k])));
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the signed ESDF of the office map (or --map) as a PNG picture."};
  std::string map_path;
  std::string out = "esdf.png";
  int scale = 2;
  double robot_radius = 0.3;
  double max_distance = 0.0;
  bool route = true;
  std::string write_map;
  app.add_option("--map", map_path, "map_server YAML (default: the built-in office map)");
  app.add_option("--out", out, "output PNG")->capture_default_str();
  app.add_option("--scale", scale, "pixels per cell side")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  app.add_option("--robot-radius", robot_radius, "draw this clearance level in orange (0: off)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app.add_option("--max-distance", max_distance,
                 "clearance [m] at the top of the colour ramp (0: the map's maximum)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("!--no-route", route, "do not draw the start-goal route on the office map");
  app.add_option("--write-map", write_map,
                 "also save the map as map_server YAML + trinary PGM (how sim/data/office/ "
                 "is produced)");
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;

  try {
    const bool office = map_path.empty();
    const stwp::OccupancyGrid grid = office ? stwp::MakeOfficeMap() : stwp::LoadRosMap(map_path);
    if (!write_map.empty()) {
      stwp::SaveRosMap(grid, write_map);
      std::printf("saved map to %s\n", write_map.c_str());
    }
    stwp::Stopwatch watch;
    const stwp::Esdf esdf(grid);
    const double esdf_ms = 1e3 * watch.Seconds();
    const auto [lo, hi] = std::minmax_element(esdf.data().begin(), esdf.data().end());
    const double top = max_distance > 0.0 ? max_distance : std::max(*hi, 1e-9);
    const double bottom = std::min(*lo, -1e-9);

    const int w = grid.width() * scale, h = grid.height() * scale;
    const double px = grid.resolution() / scale;
    // Field sampled at pixel centres; image row 0 is the top (largest y).
    std::vector<double> d(static_cast<std::size_t>(w) * h);
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        const Vec2 p = grid.origin() + Vec2((c + 0.5) * px, (h - r - 0.5) * px);
        d[static_cast<std::size_t>(r) * w + c] = esdf.Distance(p);
      }
    }
    stwp::RgbImage image(w, h);
    auto crosses = [&](double a, double b, double level) {
      return (a - level) * (b - level) <= 0.0 && a != b;
    };
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        const double v = d[static_cast<std::size_t>(r) * w + c];
        const double right = c + 1 < w ? d[static_cast<std::size_t>(r) * w + c + 1] : v;
        const double down = r + 1 < h ? d[static_cast<std::size_t>(r + 1) * w + c] : v;
        if (crosses(v, right, 0.0) || crosses(v, down, 0.0)) {
          image.Set(c, r, 255, 255, 255);
        } else if (robot_radius > 0.0 &&
                   (crosses(v, right, robot_radius) || crosses(v, down, robot_radius))) {
          image.Set(c, r, 255, 150, 0);
        } else if (v > 0.0) {
          const auto col = Ramp(v / top);
          image.Set(c, r, col[0], col[1], col[2]);
        } else {
          const auto g =
              static_cast<std::uint8_t>(std::lround(110.0 - 80.0 * std::min(v / bottom, 1.0)));
          image.Set(c, r, g, g, g);
        }
      }
    }
    if (office && route) {
      const stwp::GridPathResult path =
          stwp::FindGridPath(grid.Inflated(0.3), stwp::OfficeStart(), stwp::OfficeGoal());
      auto to_pixel = [&](const Vec2& p) {
        const Vec2 q = (p - grid.origin()) / px;
        return std::array<int, 2>{static_cast<int>(q.x()), h - 1 - static_cast<int>(q.y())};
      };
      for (std::size_t i = 0; i + 1 < path.points.size(); ++i) {
        for (int k = 0; k <= 8; ++k) {
          const Vec2 p = path.points[i] + (path.points[i + 1] - path.points[i]) * (k / 8.0);
          const auto q = to_pixel(p);
          image.Set(q[0], q[1], 230, 30, 30);
        }
      }
      for (const Vec2& p : {stwp::OfficeStart(), stwp::OfficeGoal()}) {
        const auto q = to_pixel(p);
        for (int dy = -3 * scale; dy <= 3 * scale; ++dy) {
          for (int dx = -3 * scale; dx <= 3 * scale; ++dx) {
            if (dx * dx + dy * dy <= 9 * scale * scale)
              image.Set(q[0] + dx, q[1] + dy, 230, 30, 30);
          }
        }
      }
      std::printf("route: %s, %.2f m\n", stwp::ToString(path.status), path.length);
    }
    stwp::WritePng(image, out);
    std::printf("map %s: %d x %d cells at %.3f m; ESDF %.2f ms; distance in [%.2f, %.2f] m\n",
                office ? "office (built-in)" : map_path.c_str(), grid.width(), grid.height(),
                grid.resolution(), esdf_ms, *lo, *hi);
    std::printf("wrote %s (%d x %d px)\n", out.c_str(), w, h);
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-demo-esdf", e);
  }
  return stwp::experiments::kExitDone;
}
