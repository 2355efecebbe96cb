#pragma once
// A tiny SVG writer for pictures of maps, paths and episodes, and a renderer of an episode
// trace (map, robot path coloured by time, obstacle paths, collisions, subgoals).
//
// Drawing calls take world coordinates (metres, y up); the writer maps them to pixels
// (y down). Stroke widths, dot and text sizes are in pixels.
#include <optional>
#include <string>
#include <vector>

#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/types.hpp"
#include "stwp/sim/trace.hpp"

namespace stwp {

struct SvgStyle {
  std::string stroke = "black";  ///< SVG colour, "none" for no outline
  double stroke_width = 1.0;     ///< [px]
  std::string fill = "none";     ///< SVG colour, "none" for no fill
  double opacity = 1.0;          ///< in [0, 1]
  std::string dash;              ///< stroke-dasharray, e.g. "4 2"; empty = solid
};

struct SvgLegendEntry {
  std::string label;
  SvgStyle style;
  bool line = true;  ///< a line swatch; false = a dot swatch
};

class SvgWriter {
 public:
  /// The world box [world_min, world_max] is drawn `width_px` wide (height from the aspect
  /// ratio) inside a margin of `margin_px`. Throws InputError for an empty box, a non-positive
  /// width or a negative margin.
  SvgWriter(const Vec2& world_min, const Vec2& world_max, double width_px = 1000.0,
            double margin_px = 10.0);

  double width_px() const { return width_px_ + 2 * margin_px_; }
  double height_px() const { return height_px_ + 2 * margin_px_; }
  double pixels_per_metre() const { return scale_; }
  /// Pixel coordinates of a world point.
  Vec2 ToPixel(const Vec2& p) const;

  void Rect(const Vec2& min, const Vec2& max, const SvgStyle& style);
  /// A rectangle in pixel coordinates (top-left corner and size), e.g. behind labels.
  void RectPx(const Vec2& top_left_px, const Vec2& size_px, const SvgStyle& style);
  void Circle(const Vec2& center, double radius_m, const SvgStyle& style);
  /// A circle of fixed pixel radius (markers that must stay visible at any scale).
  void Dot(const Vec2& center, double radius_px, const std::string& fill);
  void Line(const Vec2& a, const Vec2& b, const SvgStyle& style);
  void Polyline(const std::vector<Vec2>& points, const SvgStyle& style);
  /// Text anchored at a world point ("start" | "middle" | "end").
  void Text(const Vec2& at, const std::string& text, double size_px = 12.0,
            const std::string& fill = "black", const std::string& anchor = "start");
  /// Text at pixel coordinates.
  void TextPx(const Vec2& at_px, const std::string& text, double size_px = 12.0,
              const std::string& fill = "black", const std::string& anchor = "start");
  /// Blocked cells of `grid` as rectangles at a coarse cell size (a coarse cell is drawn when
  /// any fine cell in it is blocked); runs along x are merged. Occupied cells in `occupied`,
  /// unknown ones in `unknown`.
  void Map(const OccupancyGrid& grid, double cell_size_m = 0.1,
           const std::string& occupied = "#404040", const std::string& unknown = "#b0b0b0");
  /// A legend box in the top-left corner of the picture.
  void Legend(const std::vector<SvgLegendEntry>& entries, double size_px = 12.0);

  /// The document so far, closed.
  std::string str() const;
  /// Writes str() to `path`; throws InputError when the file cannot be written.
  void Save(const std::string& path) const;

 private:
  std::string Style(const SvgStyle& s) const;
  Vec2 min_, max_;
  double width_px_, height_px_, margin_px_, scale_;
  std::string body_;
};

struct EpisodeSvgOptions {
  double width_px = 1000.0;     ///< drawing width [px]; > 0
  double map_cell_m = 0.1;      ///< coarse cell size of the map picture [m]; > 0
  bool crop_to_episode = true;  ///< show only the box around the episode (plus margin)
  double crop_margin_m = 2.0;   ///< margin around the episode box [m]; >= 0
  bool draw_obstacle_paths = true;
  bool draw_obstacle_discs = true;  ///< obstacle discs at their last traced position
  bool draw_subgoals = true;
  bool draw_plans = true;  ///< planned paths (the last `max_plans` snapshots)
  int max_plans = 5;       ///< >= 0
  bool draw_global_path = true;
  bool draw_watchers = true;
  std::string title;  ///< drawn at the top when not empty
};

/// Renders an episode trace over its map. Throws InputError for bad options or a trace whose
/// arrays disagree in size.
std::string RenderEpisodeSvg(const EpisodeTrace& trace, const OccupancyGrid& map,
                             const EpisodeSvgOptions& options = EpisodeSvgOptions());

/// Frame `frame` of an episode, for animations: the map, watchers, global path, the plan in
/// force at the frame's time (the last snapshot at or before it), the obstacles there (filled
/// orange when their centre is within the sensing range), the sensing range around the robot
/// (dashed blue), the robot's path so far (time ramp), the robot disc with its heading, the
/// subgoals so far with the current one large and joined to the robot, the collisions so far,
/// start, goal, a status line (time, obstacles sensed, subgoals, collisions) and the title.
/// The picture shows the same box as RenderEpisodeSvg for every frame, so the frames of an
/// episode have one size. Throws InputError for bad options or a trace whose arrays disagree
/// in size, std::invalid_argument (a programming error) for a frame outside [0, num_frames()).
std::string RenderEpisodeFrameSvg(const EpisodeTrace& trace, const OccupancyGrid& map, int frame,
                                  const EpisodeSvgOptions& options = EpisodeSvgOptions());

/// A colour of the time ramp used for robot paths, t in [0, 1] (dark blue -> yellow).
std::string TimeRampColor(double t);

}  // namespace stwp
