#include "stwp/sim/svg.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "stwp/core/static_map.hpp"
#include "stwp/sim/simulator.hpp"

namespace stwp {
namespace {

struct RectPx {
  double x, y, w, h;
  std::string fill;
};

std::vector<RectPx> Rects(const std::string& svg) {
  static const std::regex re(
      "<rect x=\"([-0-9.]+)\" y=\"([-0-9.]+)\" width=\"([-0-9.]+)\" height=\"([-0-9.]+)\"[^>]*"
      "fill=\"([^\"]+)\"");
  std::vector<RectPx> out;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]),
                   std::stod((*it)[4]), (*it)[5]});
  }
  return out;
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

OccupancyGrid PatternGrid() {
  // 40 x 30 cells of 0.1 m, a full row, a block and scattered cells; one unknown patch.
  OccupancyGrid g(40, 30, 0.1, Vec2(-1.0, 2.0));
  for (int x = 0; x < 40; ++x) g.set(x, 3, Cell::kOccupied);
  for (int y = 10; y < 16; ++y) {
    for (int x = 5; x < 12; ++x) g.set(x, y, Cell::kOccupied);
  }
  for (int i = 0; i < 30; ++i) {
    const int x = (i * 7) % 40, y = (i * 11) % 30;
    if (x >= 4 && x <= 12 && y >= 9 && y <= 16) continue;  // keep the block's outline clean
    g.set(x, y, Cell::kOccupied);
  }
  for (int y = 20; y < 24; ++y) {
    for (int x = 30; x < 35; ++x) g.set(x, y, Cell::kUnknown);
  }
  return g;
}

TEST(SvgWriter, MapRectanglesCoverExactlyTheBlockedCells) {
  const OccupancyGrid g = PatternGrid();
  SvgWriter svg(g.min_corner(), g.max_corner(), 400.0, 0.0);  // 10 px per cell
  svg.Map(g, 0.1, "#111111", "#999999");
  const std::vector<RectPx> rects = Rects(svg.str());
  std::vector<int> covered(static_cast<std::size_t>(g.width() * g.height()), 0);
  for (const RectPx& r : rects) {
    const int x0 = static_cast<int>(std::lround(r.x / 10.0));
    const int x1 = static_cast<int>(std::lround((r.x + r.w) / 10.0));
    // Pixel row 0 is the top = grid row height-1.
    const int ytop = static_cast<int>(std::lround(r.y / 10.0));
    const int ybot = static_cast<int>(std::lround((r.y + r.h) / 10.0));
    for (int iy = g.height() - ybot; iy < g.height() - ytop; ++iy) {
      for (int ix = x0; ix < x1; ++ix) {
        ASSERT_TRUE(g.InBounds(ix, iy));
        ++covered[static_cast<std::size_t>(g.Index(ix, iy))];
        const Cell c = g.at(ix, iy);
        EXPECT_EQ(r.fill, c == Cell::kOccupied ? "#111111" : "#999999");
      }
    }
  }
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      EXPECT_EQ(covered[static_cast<std::size_t>(g.Index(ix, iy))], g.IsBlocked(ix, iy) ? 1 : 0)
          << "cell " << ix << "," << iy;
    }
  }
  // Runs are merged: the full row is one rectangle, the 7 x 6 block one more.
  int wide = 0, block = 0;
  for (const RectPx& r : rects) {
    wide += std::abs(r.w - 400.0) < 1e-6;
    block += std::abs(r.w - 70.0) < 1e-6 && std::abs(r.h - 60.0) < 1e-6;
  }
  EXPECT_EQ(wide, 1);
  EXPECT_EQ(block, 1);
}

TEST(SvgWriter, CoarseMapMarksAnyBlockedFineCell) {
  OccupancyGrid g(20, 20, 0.05, Vec2::Zero());
  g.set(7, 13, Cell::kOccupied);  // coarse 4x4 block (1, 3)
  SvgWriter svg(g.min_corner(), g.max_corner(), 100.0, 0.0);
  svg.Map(g, 0.2);
  const std::vector<RectPx> rects = Rects(svg.str());
  ASSERT_EQ(rects.size(), 1u);
  // 0.2 m = 20 px; block (1, 3) counted from the bottom is pixel row 5 - 4 = 1.
  EXPECT_NEAR(rects[0].x, 20.0, 1e-6);
  EXPECT_NEAR(rects[0].y, 20.0, 1e-6);
  EXPECT_NEAR(rects[0].w, 20.0, 1e-6);
  EXPECT_NEAR(rects[0].h, 20.0, 1e-6);
}

TEST(SvgWriter, CoordinatesTextAndBadInput) {
  SvgWriter svg(Vec2(0, 0), Vec2(10, 5), 200.0, 10.0);
  EXPECT_DOUBLE_EQ(svg.pixels_per_metre(), 20.0);
  EXPECT_DOUBLE_EQ(svg.width_px(), 220.0);
  EXPECT_DOUBLE_EQ(svg.height_px(), 120.0);
  EXPECT_TRUE(svg.ToPixel(Vec2(0, 5)).isApprox(Vec2(10, 10)));
  EXPECT_TRUE(svg.ToPixel(Vec2(10, 0)).isApprox(Vec2(210, 110)));
  svg.Text(Vec2(1, 1), "a<b & \"c\">");
  const std::string s = svg.str();
  EXPECT_NE(s.find("a&lt;b &amp; &quot;c&quot;&gt;"), std::string::npos);
  EXPECT_EQ(s.rfind("</svg>\n"), s.size() - 7);
  EXPECT_THROW(SvgWriter(Vec2(0, 0), Vec2(0, 5)), InputError);
  EXPECT_THROW(SvgWriter(Vec2(0, 0), Vec2(1, 1), -5.0), InputError);
  EXPECT_EQ(TimeRampColor(0.0), "#440154");
  EXPECT_EQ(TimeRampColor(1.0), "#fde725");
  EXPECT_EQ(TimeRampColor(7.0), TimeRampColor(1.0));
}

class Straight : public LocalPlanner {
 public:
  std::string name() const override { return "straight"; }
  VelocityCommand Act(const LocalObservation& o) override {
    VelocityCommand c;
    const Vec2 d = o.subgoal - o.robot.position;
    c.velocity = d.normalized() * std::min(o.params.v_max, d.norm());
    return c;
  }
};

/// A holonomic robot driving straight from (1, 3) to (9, 3) through three obstacles swaying
/// across its way at x = 3, 5, 7 (three collisions), between two walls.
EpisodeResult ThreeCollisionEpisode(double sensing_range, std::shared_ptr<const StaticMap>* map) {
  OccupancyGrid g(200, 120, 0.05, Vec2::Zero());
  for (int x = 0; x < 200; ++x) {
    g.set(x, 0, Cell::kOccupied);
    g.set(x, 119, Cell::kOccupied);
  }
  Scenario s;
  s.name = "svg";
  s.start = Vec2(1.0, 3.0);
  s.goal = Vec2(9.0, 3.0);
  for (int i = 0; i < 3; ++i) {
    DynamicObstacle o;
    o.name = "o" + std::to_string(i);
    o.speed = 0.4;
    o.path = {Vec2(3.0 + 2.0 * i, 2.8), Vec2(3.0 + 2.0 * i, 3.2)};
    s.dynamic_obstacles.push_back(o);
  }
  *map = StaticMap::Build(g, 0.3);
  Straight planner;
  SimOptions opt;
  opt.holonomic = true;
  opt.record_trace = true;
  opt.sensing_range = sensing_range;
  return RunEpisode(s, *map, nullptr, &planner, opt, 1);
}

TEST(RenderEpisodeSvg, DrawsEveryCollisionAndObstacle) {
  std::shared_ptr<const StaticMap> map;
  const EpisodeResult r = ThreeCollisionEpisode(3.5, &map);
  ASSERT_EQ(r.collisions, 3) << r.message;
  EpisodeSvgOptions so;
  so.title = "straight <through>";
  const std::string svg = RenderEpisodeSvg(r.trace, map->raw, so);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(Count(svg, "fill=\"red\" stroke=\"none\"/>"), 3);  // dots, not the legend swatch
  // Obstacle paths (one polyline each) and the discs at their last position.
  EXPECT_GE(Count(svg, "stroke=\"black\" stroke-width=\"0.80\""), 3);
  EXPECT_NE(svg.find("straight &lt;through&gt;"), std::string::npos);
  EXPECT_NE(svg.find("collisions (3)"), std::string::npos);
  EXPECT_EQ(Count(svg, "<svg"), 1);
  EXPECT_EQ(Count(svg, "</svg>"), 1);

  EpisodeTrace broken = r.trace;
  broken.obstacle_xy.pop_back();
  EXPECT_THROW(RenderEpisodeSvg(broken, map->raw), InputError);
  so.map_cell_m = 0.0;
  EXPECT_THROW(RenderEpisodeSvg(r.trace, map->raw, so), InputError);
}

TEST(RenderEpisodeFrameSvg, DrawsTheFrameAndOnlyWhatHappenedBeforeIt) {
  std::shared_ptr<const StaticMap> map;
  const EpisodeResult r = ThreeCollisionEpisode(1.5, &map);
  ASSERT_EQ(r.collisions, 3) << r.message;
  const EpisodeTrace& tr = r.trace;
  EpisodeSvgOptions so;
  so.width_px = 300.0;
  const std::string first = RenderEpisodeFrameSvg(tr, map->raw, 0, so);
  const std::string last = RenderEpisodeFrameSvg(tr, map->raw, tr.num_frames() - 1, so);
  // One size for every frame of the episode.
  const auto size = [](const std::string& svg) { return svg.substr(0, svg.find("viewBox")); };
  EXPECT_EQ(size(first), size(last));
  EXPECT_EQ(Count(first, "<svg"), 1);
  EXPECT_EQ(Count(last, "</svg>"), 1);
  // Collisions: none at t = 0, all three at the end.
  EXPECT_EQ(Count(first, "fill=\"red\" stroke=\"none\"/>"), 0);
  EXPECT_EQ(Count(last, "fill=\"red\" stroke=\"none\"/>"), 3);
  EXPECT_NE(first.find("t = 0.0 s | 0 of 3 obstacles in range | 0 subgoals | 0 collisions"),
            std::string::npos);
  EXPECT_NE(last.find("| 3 collisions"), std::string::npos);
  // The obstacle at x = 3 is 2 m from the start: out of the 1.5 m range at frame 0; the last
  // frame (robot at the goal, x = 9) has the one at x = 7 out of range too.
  EXPECT_EQ(Count(first, "fill=\"#ff9a30\""), 1);  // the legend swatch only
  EXPECT_THROW(RenderEpisodeFrameSvg(tr, map->raw, tr.num_frames(), so), std::invalid_argument);
  EXPECT_THROW(RenderEpisodeFrameSvg(tr, map->raw, -1, so), std::invalid_argument);
}

}  // namespace
}  // namespace stwp
