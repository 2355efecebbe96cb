#include "stwp/sim/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "stwp/core/validation.hpp"

namespace stwp {
namespace {

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", x);
  return buf;
}

std::string Num1(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", x);
  return buf;
}

std::string Escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

struct Box {
  Vec2 min = Vec2::Constant(std::numeric_limits<double>::infinity());
  Vec2 max = Vec2::Constant(-std::numeric_limits<double>::infinity());
  void Add(const Vec2& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool valid() const { return min.x() <= max.x() && min.y() <= max.y(); }
};

}  // namespace

SvgWriter::SvgWriter(const Vec2& world_min, const Vec2& world_max, double width_px,
                     double margin_px)
    : min_(world_min), max_(world_max), width_px_(width_px), margin_px_(margin_px) {
  const Vec2 size = world_max - world_min;
  if (!AllFinite(size) || size.x() <= 0.0 || size.y() <= 0.0) {
    throw InputError("<options>", "SvgWriter.world_max - world_min",
                     FormatNumber(size.x()) + " x " + FormatNumber(size.y()), "finite and > 0");
  }
  if (!IsPositive(width_px)) {
    throw InputError("<options>", "SvgWriter.width_px", FormatNumber(width_px), "finite and > 0");
  }
  if (!IsNonNegative(margin_px)) {
    throw InputError("<options>", "SvgWriter.margin_px", FormatNumber(margin_px),
                     "finite and >= 0");
  }
  scale_ = width_px / size.x();
  height_px_ = size.y() * scale_;
}

Vec2 SvgWriter::ToPixel(const Vec2& p) const {
  return Vec2(margin_px_ + (p.x() - min_.x()) * scale_, margin_px_ + (max_.y() - p.y()) * scale_);
}

std::string SvgWriter::Style(const SvgStyle& s) const {
  std::string out = " stroke=\"" + s.stroke + "\" stroke-width=\"" + Num(s.stroke_width) +
                    "\" fill=\"" + s.fill + "\"";
  if (s.opacity < 1.0) out += " opacity=\"" + Num(s.opacity) + "\"";
  if (!s.dash.empty()) out += " stroke-dasharray=\"" + s.dash + "\"";
  return out;
}

void SvgWriter::Rect(const Vec2& a, const Vec2& b, const SvgStyle& style) {
  const Vec2 p0 = ToPixel(Vec2(std::min(a.x(), b.x()), std::max(a.y(), b.y())));
  const Vec2 p1 = ToPixel(Vec2(std::max(a.x(), b.x()), std::min(a.y(), b.y())));
  body_ += "<rect x=\"" + Num(p0.x()) + "\" y=\"" + Num(p0.y()) + "\" width=\"" +
           Num(p1.x() - p0.x()) + "\" height=\"" + Num(p1.y() - p0.y()) + "\"" + Style(style) +
           "/>\n";
}

void SvgWriter::RectPx(const Vec2& top_left_px, const Vec2& size_px, const SvgStyle& style) {
  body_ += "<rect x=\"" + Num(top_left_px.x()) + "\" y=\"" + Num(top_left_px.y()) + "\" width=\"" +
           Num(size_px.x()) + "\" height=\"" + Num(size_px.y()) + "\"" + Style(style) + "/>\n";
}

void SvgWriter::Circle(const Vec2& center, double radius_m, const SvgStyle& style) {
  const Vec2 c = ToPixel(center);
  body_ += "<circle cx=\"" + Num(c.x()) + "\" cy=\"" + Num(c.y()) + "\" r=\"" +
           Num(radius_m * scale_) + "\"" + Style(style) + "/>\n";
}

void SvgWriter::Dot(const Vec2& center, double radius_px, const std::string& fill) {
  const Vec2 c = ToPixel(center);
  body_ += "<circle cx=\"" + Num(c.x()) + "\" cy=\"" + Num(c.y()) + "\" r=\"" + Num(radius_px) +
           "\" fill=\"" + fill + "\" stroke=\"none\"/>\n";
}

void SvgWriter::Line(const Vec2& a, const Vec2& b, const SvgStyle& style) {
  const Vec2 p = ToPixel(a), q = ToPixel(b);
  body_ += "<line x1=\"" + Num(p.x()) + "\" y1=\"" + Num(p.y()) + "\" x2=\"" + Num(q.x()) +
           "\" y2=\"" + Num(q.y()) + "\"" + Style(style) + "/>\n";
}

void SvgWriter::Polyline(const std::vector<Vec2>& points, const SvgStyle& style) {
  if (points.size() < 2) return;
  body_ += "<polyline points=\"";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 p = ToPixel(points[i]);
    if (i) body_ += ' ';
    body_ += Num(p.x()) + "," + Num(p.y());
  }
  body_ += "\"" + Style(style) + " stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
}

void SvgWriter::Text(const Vec2& at, const std::string& text, double size_px,
                     const std::string& fill, const std::string& anchor) {
  TextPx(ToPixel(at), text, size_px, fill, anchor);
}

void SvgWriter::TextPx(const Vec2& at_px, const std::string& text, double size_px,
                       const std::string& fill, const std::string& anchor) {
  body_ += "<text x=\"" + Num(at_px.x()) + "\" y=\"" + Num(at_px.y()) + "\" font-size=\"" +
           Num(size_px) + "\" font-family=\"sans-serif\" fill=\"" + fill + "\" text-anchor=\"" +
           anchor + "\">" + Escape(text) + "</text>\n";
}

void SvgWriter::Map(const OccupancyGrid& grid, double cell_size_m, const std::string& occupied,
                    const std::string& unknown) {
  if (grid.empty()) return;
  if (!std::isfinite(cell_size_m) || cell_size_m <= 0.0) {
    throw InputError("<options>", "SvgWriter::Map.cell_size_m", FormatNumber(cell_size_m),
                     "finite and > 0");
  }
  const int k = std::max(1, static_cast<int>(std::lround(cell_size_m / grid.resolution())));
  const int bw = (grid.width() + k - 1) / k, bh = (grid.height() + k - 1) / k;
  const double size = k * grid.resolution();
  // 0 free, 1 occupied, 2 unknown (occupied wins when a coarse cell has both).
  std::vector<std::uint8_t> coarse(static_cast<std::size_t>(bw) * bh, 0);
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      const Cell c = grid.at(ix, iy);
      if (c == Cell::kFree) continue;
      std::uint8_t& b = coarse[static_cast<std::size_t>(iy / k) * bw + ix / k];
      if (c == Cell::kOccupied) {
        b = 1;
      } else if (b == 0) {
        b = 2;
      }
    }
  }
  // Runs along x, merged upwards while the next row has the identical run; drawn with crisp
  // edges so abutting rectangles leave no anti-aliasing seams.
  struct Run {
    int x0, x1;
    std::uint8_t value;
    int y0;
  };
  const double map_w = grid.width() * grid.resolution(), map_h = grid.height() * grid.resolution();
  SvgStyle style;
  style.stroke = "none";
  style.stroke_width = 0.0;
  body_ += "<g shape-rendering=\"crispEdges\">\n";
  const auto emit = [&](const Run& r, int y1) {
    style.fill = r.value == 1 ? occupied : unknown;
    const Vec2 lo = grid.origin() + Vec2(r.x0 * size, r.y0 * size);
    const Vec2 hi = grid.origin() + Vec2(std::min(r.x1 * size, map_w), std::min(y1 * size, map_h));
    Rect(lo, hi, style);
  };
  std::vector<Run> open, next;
  for (int by = 0; by <= bh; ++by) {
    next.clear();
    if (by < bh) {
      const std::uint8_t* row = &coarse[static_cast<std::size_t>(by) * bw];
      for (int bx = 0; bx < bw;) {
        if (row[bx] == 0) {
          ++bx;
          continue;
        }
        int end = bx + 1;
        while (end < bw && row[end] == row[bx]) ++end;
        next.push_back(Run{bx, end, row[bx], by});
        bx = end;
      }
    }
    // Both lists are sorted by x0: a run continues when the previous row had the same one.
    std::size_t i = 0;
    for (Run& r : next) {
      while (i < open.size() && open[i].x0 < r.x0) emit(open[i++], by);
      if (i < open.size() && open[i].x0 == r.x0 && open[i].x1 == r.x1 && open[i].value == r.value) {
        r.y0 = open[i++].y0;
      }
    }
    while (i < open.size()) emit(open[i++], by);
    std::swap(open, next);
  }
  body_ += "</g>\n";
}

void SvgWriter::Legend(const std::vector<SvgLegendEntry>& entries, double size_px) {
  if (entries.empty()) return;
  const double row = size_px * 1.5;
  std::size_t longest = 0;
  for (const auto& e : entries) longest = std::max(longest, e.label.size());
  const double w = 34.0 + 0.6 * size_px * static_cast<double>(longest);
  const double h = row * static_cast<double>(entries.size()) + size_px * 0.5;
  const double x0 = margin_px_ + 6.0, y0 = margin_px_ + 6.0;
  body_ += "<rect x=\"" + Num(x0) + "\" y=\"" + Num(y0) + "\" width=\"" + Num(w) + "\" height=\"" +
           Num(h) +
           "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#808080\" stroke-width=\"0.5\"/>\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const SvgLegendEntry& e = entries[i];
    const double y = y0 + row * (static_cast<double>(i) + 0.5) + size_px * 0.25;
    if (e.line) {
      body_ += "<line x1=\"" + Num(x0 + 6) + "\" y1=\"" + Num(y) + "\" x2=\"" + Num(x0 + 26) +
               "\" y2=\"" + Num(y) + "\"" + Style(e.style) + "/>\n";
    } else {
      const std::string fill = e.style.fill == "none" ? e.style.stroke : e.style.fill;
      body_ += "<circle cx=\"" + Num(x0 + 16) + "\" cy=\"" + Num(y) + "\" r=\"" +
               Num(size_px * 0.35) + "\" fill=\"" + fill + "\" stroke=\"" + e.style.stroke +
               "\" stroke-width=\"" + Num(e.style.stroke_width) + "\"/>\n";
    }
    TextPx(Vec2(x0 + 32, y + size_px * 0.35), e.label, size_px);
  }
}

std::string SvgWriter::str() const {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
         Num(width_px()) + "\" height=\"" + Num(height_px()) + "\" viewBox=\"0 0 " +
         Num(width_px()) + " " + Num(height_px()) + "\">\n" + body_ + "</svg>\n";
}

void SvgWriter::Save(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw InputError(path, "<file>", path, "cannot open for writing");
  out << str();
  if (!out) throw InputError(path, "<file>", path, "write failed");
}

std::string TimeRampColor(double t) {
  // Five anchors of a perceptually ordered dark-blue -> teal -> yellow ramp.
  static const double kAnchors[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  if (!std::isfinite(t)) t = 0.0;
  t = std::min(1.0, std::max(0.0, t)) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  char buf[8];
  int c[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = static_cast<int>(std::lround(kAnchors[i][k] * (1 - f) + kAnchors[i + 1][k] * f));
  }
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

namespace {

/// Checks the options and the trace's array sizes (`who` names the caller in the message).
void CheckEpisodeInputs(const EpisodeTrace& tr, const EpisodeSvgOptions& opt, const char* who) {
  const struct {
    const char* field;
    double value;
    bool ok;
    const char* bound;
  } checks[] = {{"map_cell_m", opt.map_cell_m, IsPositive(opt.map_cell_m), "finite and > 0"},
                {"width_px", opt.width_px, IsPositive(opt.width_px), "finite and > 0"},
                {"crop_margin_m", opt.crop_margin_m, IsNonNegative(opt.crop_margin_m),
                 "finite and >= 0"},
                {"max_plans", static_cast<double>(opt.max_plans), opt.max_plans >= 0, ">= 0"}};
  for (const auto& c : checks) {
    if (!c.ok) {
      throw InputError("<options>", std::string("EpisodeSvgOptions.") + c.field,
                       FormatNumber(c.value), c.bound);
    }
  }
  // The trace is data (it may come from a file): its sizes are input, checked as such.
  if (tr.robot_xy.size() != tr.time.size() ||
      tr.obstacle_xy.size() != static_cast<std::size_t>(tr.num_frames()) * tr.obstacle_radius.size()) {
    throw InputError("<trace>", std::string(who) + ": EpisodeTrace sizes",
                     "robot_xy " + std::to_string(tr.robot_xy.size()) + ", time " +
                         std::to_string(tr.time.size()) + ", obstacle_xy " +
                         std::to_string(tr.obstacle_xy.size()),
                     "robot_xy and time of one size, obstacle_xy frames x obstacles");
  }
}

/// The world box an episode picture shows: the map, or the episode's box plus the margin.
Box EpisodeBox(const EpisodeTrace& tr, const OccupancyGrid& map, const EpisodeSvgOptions& opt) {
  Box box;
  if (!opt.crop_to_episode && !map.empty()) {
    box.Add(map.min_corner());
    box.Add(map.max_corner());
  } else {
    box.Add(tr.start);
    box.Add(tr.goal);
    for (const Vec2& p : tr.robot_xy) box.Add(p);
    for (const Vec2& p : tr.global_path) box.Add(p);
    for (const SubgoalChange& s : tr.subgoals) box.Add(s.subgoal);
    box.min -= Vec2::Constant(opt.crop_margin_m);
    box.max += Vec2::Constant(opt.crop_margin_m);
    if (!map.empty()) {
      box.min = box.min.cwiseMax(map.min_corner());
      box.max = box.max.cwiseMin(map.max_corner());
    }
  }
  if (!box.valid() || (box.max - box.min).minCoeff() <= 0.0) {
    box = Box();
    box.Add(tr.start - Vec2::Constant(1.0));
    box.Add(tr.start + Vec2::Constant(1.0));
  }

  return box;
}

/// White background and the map's blocked cells.
void DrawBackground(SvgWriter* svg, const Box& box, const OccupancyGrid& map, double cell_m) {
  SvgStyle bg;
  bg.stroke = "none";
  bg.fill = "white";
  svg->Rect(box.min, box.max, bg);
  svg->Map(map, cell_m);
}

/// The title at the top centre, on a white box so walls do not run through the text.
void DrawTitle(SvgWriter* svg, const std::string& title) {
  if (title.empty()) return;
  const double size = 14.0, w = 0.6 * size * static_cast<double>(title.size()) + 12.0;
  SvgStyle s;
  s.stroke = "#808080";
  s.stroke_width = 0.5;
  s.fill = "white";
  s.opacity = 0.9;
  const Vec2 c(0.5 * svg->width_px(), 26.0);
  svg->RectPx(Vec2(c.x() - 0.5 * w, c.y() - size), Vec2(w, 1.4 * size), s);
  svg->TextPx(c, title, size, "black", "middle");
}

/// A 1 m or 5 m bar in the bottom-right corner.
void DrawScaleBar(SvgWriter* svg, const Box& box) {
  const double scale_bar = (box.max.x() - box.min.x()) > 12.0 ? 5.0 : 1.0;
  const Vec2 a(box.max.x() - 0.5 - scale_bar, box.min.y() + 0.5);
  SvgStyle s;
  s.stroke_width = 2.0;
  svg->Line(a, a + Vec2(scale_bar, 0.0), s);
  svg->Text(a + Vec2(0.5 * scale_bar, 0.15), Num1(scale_bar) + " m", 11.0, "black", "middle");
}

/// Start (green square) and goal with its tolerance (green circle).
SvgStyle DrawStartGoal(SvgWriter* svg, const EpisodeTrace& tr) {
  SvgStyle goal_style;
  goal_style.stroke = "#00a000";
  goal_style.stroke_width = 2.0;
  svg->Circle(tr.goal, tr.goal_tolerance, goal_style);
  svg->Dot(tr.goal, 3.0, "#00a000");
  SvgStyle s;
  s.stroke = "#00a000";
  s.fill = "#00a000";
  svg->Rect(tr.start - Vec2::Constant(0.15), tr.start + Vec2::Constant(0.15), s);
  return goal_style;
}

/// Watchers (dashed orange) and the global path (dashed grey, returned style for the legend).
SvgStyle DrawWatchersAndGlobalPath(SvgWriter* svg, const EpisodeTrace& tr,
                                   const EpisodeSvgOptions& opt) {
  if (opt.draw_watchers) {
    SvgStyle s;
    s.stroke = "#e08000";
    s.dash = "4 3";
    for (std::size_t i = 0; i < tr.watcher_pos.size() && i < tr.watcher_range.size(); ++i) {
      svg->Circle(tr.watcher_pos[i], tr.watcher_range[i], s);
    }
  }
  SvgStyle global_style;
  global_style.stroke = "#909090";
  global_style.stroke_width = 2.0;
  global_style.dash = "6 4";
  if (opt.draw_global_path) svg->Polyline(tr.global_path, global_style);
  return global_style;
}

/// The robot path over frames 0..last, coloured by time over the whole episode (t_end), in up
/// to max_pieces pieces.
void DrawRobotPath(SvgWriter* svg, const EpisodeTrace& tr, int last, int max_pieces, double t_end) {
  if (last < 1) return;
  const int pieces = std::min(max_pieces, last);
  SvgStyle s;
  s.stroke_width = 2.5;
  std::vector<Vec2> pts;
  for (int k = 0; k < pieces; ++k) {
    const int a = static_cast<int>(static_cast<long long>(k) * last / pieces);
    const int b = static_cast<int>(static_cast<long long>(k + 1) * last / pieces);
    pts.assign(tr.robot_xy.begin() + a, tr.robot_xy.begin() + b + 1);
    s.stroke = TimeRampColor(0.5 * (tr.time[a] + tr.time[b]) / t_end);
    svg->Polyline(pts, s);
  }
}

}  // namespace

std::string RenderEpisodeSvg(const EpisodeTrace& tr, const OccupancyGrid& map,
                             const EpisodeSvgOptions& opt) {
  CheckEpisodeInputs(tr, opt, "RenderEpisodeSvg");
  const int frames = tr.num_frames(), nobs = tr.num_obstacles();
  const Box box = EpisodeBox(tr, map, opt);
  SvgWriter svg(box.min, box.max, opt.width_px, 10.0);
  DrawBackground(&svg, box, map, opt.map_cell_m);
  const SvgStyle global_style = DrawWatchersAndGlobalPath(&svg, tr, opt);

  SvgStyle obstacle_path;
  obstacle_path.stroke = "black";
  obstacle_path.stroke_width = 0.8;
  obstacle_path.opacity = 0.6;
  if (opt.draw_obstacle_paths && frames > 1) {
    std::vector<Vec2> pts;
    for (int i = 0; i < nobs; ++i) {
      pts.clear();
      for (int f = 0; f < frames; ++f) {
        const Vec2& p = tr.ObstacleAt(f, i);
        if (pts.empty() || (p - pts.back()).norm() > 0.02) pts.push_back(p);
      }
      svg.Polyline(pts, obstacle_path);
    }
  }
  if (opt.draw_obstacle_discs && frames > 0) {
    SvgStyle s;
    s.stroke = "black";
    s.fill = "#c8c8c8";
    s.opacity = 0.8;
    for (int i = 0; i < nobs; ++i)
      svg.Circle(tr.ObstacleAt(frames - 1, i), tr.obstacle_radius[i], s);
  }

  SvgStyle plan_style;
  plan_style.stroke = "#b000b0";
  plan_style.stroke_width = 1.2;
  if (opt.draw_plans) {
    const std::size_t n = tr.plans.size();
    const std::size_t first = n > static_cast<std::size_t>(opt.max_plans) ? n - opt.max_plans : 0;
    for (std::size_t i = first; i < n; ++i) {
      plan_style.opacity =
          0.3 + 0.7 * static_cast<double>(i + 1 - first) / static_cast<double>(n - first);
      svg.Polyline(tr.plans[i].path, plan_style);
    }
    plan_style.opacity = 1.0;
  }

  // Robot path, coloured by time, in up to 256 pieces.
  const double t_end = frames > 0 ? std::max(tr.time.back(), 1e-9) : 1.0;
  if (frames > 1) {
    DrawRobotPath(&svg, tr, frames - 1, 256, t_end);
    SvgStyle disc;
    disc.stroke = TimeRampColor(1.0);
    disc.stroke_width = 1.5;
    svg.Circle(tr.robot_xy.back(), tr.robot_radius, disc);
  }

  const SvgStyle goal_style = DrawStartGoal(&svg, tr);
  if (opt.draw_subgoals) {
    for (const SubgoalChange& s : tr.subgoals) svg.Dot(s.subgoal, 2.5, "#1060ff");
  }
  for (const CollisionEvent& e : tr.collisions) svg.Dot(e.position, 4.5, "red");

  DrawScaleBar(&svg, box);
  DrawTitle(&svg, opt.title);

  std::vector<SvgLegendEntry> legend;
  SvgStyle robot_legend;
  robot_legend.stroke = TimeRampColor(0.5);
  robot_legend.stroke_width = 2.5;
  legend.push_back({"robot (time 0 -> " + Num1(t_end) + " s)", robot_legend, true});
  if (opt.draw_obstacle_paths && nobs > 0) legend.push_back({"obstacles", obstacle_path, true});
  if (opt.draw_global_path && !tr.global_path.empty()) {
    legend.push_back({"global path", global_style, true});
  }
  if (opt.draw_plans && !tr.plans.empty()) legend.push_back({"planned path", plan_style, true});
  if (opt.draw_subgoals && !tr.subgoals.empty()) {
    SvgStyle s;
    s.stroke = "none";
    s.fill = "#1060ff";
    legend.push_back({"subgoals (" + std::to_string(tr.subgoals.size()) + ")", s, false});
  }
  {
    SvgStyle s;
    s.stroke = "none";
    s.fill = "red";
    legend.push_back({"collisions (" + std::to_string(tr.collisions.size()) + ")", s, false});
  }
  legend.push_back({"goal", goal_style, false});
  svg.Legend(legend, 12.0);
  return svg.str();
}

std::string RenderEpisodeFrameSvg(const EpisodeTrace& tr, const OccupancyGrid& map, int frame,
                                  const EpisodeSvgOptions& opt) {
  CheckEpisodeInputs(tr, opt, "RenderEpisodeFrameSvg");
  const int frames = tr.num_frames(), nobs = tr.num_obstacles();
  if (frame < 0 || frame >= frames) {
    // An out-of-range frame index is the caller's programming error: std::invalid_argument.
    throw std::invalid_argument("RenderEpisodeFrameSvg: frame " + std::to_string(frame) +
                                " outside [0, " + std::to_string(frames) + ")");
  }
  const double t = tr.time[frame];
  const Vec2 robot = tr.robot_xy[frame];
  const Box box = EpisodeBox(tr, map, opt);
  SvgWriter svg(box.min, box.max, opt.width_px, 10.0);
  DrawBackground(&svg, box, map, opt.map_cell_m);
  const SvgStyle global_style = DrawWatchersAndGlobalPath(&svg, tr, opt);
  // The plan in force: the last snapshot taken at or before t.
  SvgStyle plan_style;
  plan_style.stroke = "#b000b0";
  plan_style.stroke_width = 1.5;
  const PlanSnapshot* plan = nullptr;
  for (const PlanSnapshot& p : tr.plans) {
    if (p.time > t + 1e-9) break;
    plan = &p;
  }
  if (opt.draw_plans && plan != nullptr) svg.Polyline(plan->path, plan_style);

  // Sensing range around the robot; obstacles inside it filled orange.
  SvgStyle range_style;
  range_style.stroke = "#1060ff";
  range_style.stroke_width = 1.0;
  range_style.dash = "5 4";
  svg.Circle(robot, tr.sensing_range, range_style);
  int sensed = 0;
  for (int i = 0; i < nobs; ++i) {
    const Vec2& p = tr.ObstacleAt(frame, i);
    const bool in_range = (p - robot).norm() <= tr.sensing_range;
    sensed += in_range ? 1 : 0;
    SvgStyle s;
    s.stroke = "black";
    s.fill = in_range ? "#ff9a30" : "#c8c8c8";
    s.opacity = 0.85;
    svg.Circle(p, tr.obstacle_radius[i], s);
  }

  // Robot path so far, coloured by time over the whole episode.
  const double t_end = std::max(tr.time.back(), 1e-9);
  DrawRobotPath(&svg, tr, frame, 48, t_end);
  const SvgStyle goal_style = DrawStartGoal(&svg, tr);
  // The subgoals so far; the last 40 of them drawn as small dots.
  int subgoals_so_far = 0;
  for (const SubgoalChange& sg : tr.subgoals) {
    if (sg.time > t + 1e-9) break;
    ++subgoals_so_far;
  }
  const SubgoalChange* current = subgoals_so_far > 0 ? &tr.subgoals[subgoals_so_far - 1] : nullptr;
  for (int i = std::max(0, subgoals_so_far - 40); i < subgoals_so_far && opt.draw_subgoals; ++i)
    svg.Dot(tr.subgoals[i].subgoal, 2.0, "#8fb0ff");
  if (opt.draw_subgoals && current != nullptr) {
    SvgStyle s;
    s.stroke = "#1060ff";
    s.stroke_width = 1.5;
    svg.Line(robot, current->subgoal, s);
    svg.Dot(current->subgoal, 5.0, "#1060ff");
  }
  {
    SvgStyle disc;
    disc.stroke = "black";
    disc.stroke_width = 1.5;
    disc.fill = TimeRampColor(t / t_end);
    svg.Circle(robot, tr.robot_radius, disc);
    const double yaw = tr.robot_yaw[frame];
    SvgStyle heading;
    heading.stroke = "black";
    heading.stroke_width = 2.0;
    svg.Line(robot, robot + tr.robot_radius * Vec2(std::cos(yaw), std::sin(yaw)), heading);
  }
  int collisions = 0;
  for (const CollisionEvent& e : tr.collisions) {
    if (e.time > t + 1e-9) break;
    ++collisions;
    svg.Dot(e.position, 4.5, "red");
  }
  DrawScaleBar(&svg, box);
  DrawTitle(&svg, opt.title);
  char status[160];
  std::snprintf(status, sizeof status, "t = %.1f s | %d of %d obstacles in range | %d subgoals | %d collisions",
                t, sensed, nobs, subgoals_so_far, collisions);
  svg.TextPx(Vec2(16.0, svg.height_px() - 16.0), status, 13.0, "black", "start");

  std::vector<SvgLegendEntry> legend;
  SvgStyle robot_legend;
  robot_legend.stroke = TimeRampColor(0.5);
  robot_legend.stroke_width = 2.5;
  legend.push_back({"robot", robot_legend, true});
  legend.push_back({"sensing range", range_style, true});
  if (opt.draw_plans && !tr.plans.empty()) legend.push_back({"planned path", plan_style, true});
  if (opt.draw_global_path && !tr.global_path.empty())
    legend.push_back({"global path", global_style, true});
  {
    SvgStyle s;
    s.stroke = "none";
    s.fill = "#1060ff";
    if (opt.draw_subgoals) legend.push_back({"subgoal", s, false});
    s.fill = "#ff9a30";
    legend.push_back({"obstacle in range", s, false});
  }
  legend.push_back({"goal", goal_style, false});
  svg.Legend(legend, 12.0);
  return svg.str();
}

}  // namespace stwp
