#pragma once
// Internal to the scene family (scene_family.cpp): the static layout of each SceneKind.
#include <random>
#include <vector>

#include "stwp/sim/scene_family.hpp"

namespace stwp::scene_detail {

/// Axis-aligned box [x0, x1] x [y0, y1] in metres.
struct Box {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

/// A kind's static world and where start and goal may go.
struct SceneLayout {
  OccupancyGrid grid;
  std::vector<OfficeDoor> doors;     ///< real doors
  std::vector<OfficeDoor> passages;  ///< other parking spots (maze passages, aisle mouths)
  std::vector<SceneCorridor> corridors;
  std::vector<Box> start_regions;  ///< start is drawn from one of these
  std::vector<Box> goal_regions;   ///< goal is drawn from one of these
  int clutter = 0;                 ///< furniture, pallets, trees, boxes placed
};

/// The layout of `kind`, drawn from `rng` within the options' size, door and corridor ranges.
SceneLayout MakeLayout(SceneKind kind, const SceneFamilyOptions& options, std::mt19937_64* rng);

}  // namespace stwp::scene_detail
