#pragma once
// Map readers and writers: ROS map_server YAML + PGM/PNG, MovingAI .map/.scen
// (docs/core-maps.md#map-files).
#include <string>
#include <vector>

#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

struct RosMapMetadata {
  std::string image;           ///< image path as written in the YAML
  double resolution = 0.05;    ///< metres per cell, > 0
  Vec2 origin = Vec2::Zero();  ///< pose of the BOTTOM-LEFT pixel
  double origin_yaw = 0.0;     ///< must be 0 (rotated maps are rejected)
  bool negate = false;
  double occupied_thresh = 0.65;  ///< in [0, 1], > free_thresh
  double free_thresh = 0.196;     ///< in [0, 1]
  std::string mode = "trinary";   ///< trinary | scale | raw
};

/// Loads a map_server YAML and its image (path relative to the YAML). p = (255 - v)/255
/// (v/255 when negated); p > occupied_thresh -> occupied, p < free_thresh -> free, else
/// unknown; alpha = 0 pixels are unknown in scale mode. Throws InputError (file, field, value).
OccupancyGrid LoadRosMap(const std::string& yaml_path, RosMapMetadata* metadata = nullptr);

/// Writes `<yaml_path>` and a trinary P5 PGM beside it (same stem, .pgm).
void SaveRosMap(const OccupancyGrid& grid, const std::string& yaml_path);

/// MovingAI grid: `type octile`, `height H`, `width W`, `map`, then H rows; '.', 'G', 'S'
/// free, everything else blocked. Row 0 of the file is the top. Cell size = resolution.
OccupancyGrid LoadMovingAiMap(const std::string& path, double resolution = 1.0,
                              const Vec2& origin = Vec2::Zero());

struct MovingAiScenEntry {
  int bucket = 0;
  std::string map;
  int width = 0, height = 0;
  int start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;  ///< file coordinates (y down)
  double optimal_length = 0.0;
};
/// Reads a `version 1` .scen file.
std::vector<MovingAiScenEntry> LoadMovingAiScen(const std::string& path);

}  // namespace stwp
