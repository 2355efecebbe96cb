#pragma once
// 8-connected grid A* in a rectangular window of an occupancy grid: the detour search the
// EGO-style collision pairs are built from
// (docs/backend.md#collision-pairs-rebound-weight-doubling). Scratch memory is reused between
// calls.
#include <cstdint>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/occupancy_grid.hpp"

namespace stwp::backend {

enum class GridAStarStatus {
  kFound,         ///< a path from start to goal inside the window
  kNoPath,        ///< the window holds no path
  kBudget,        ///< the expansion budget ran out
  kInvalidStart,  ///< start blocked or outside the window
  kInvalidGoal,   ///< goal blocked or outside the window
};
/// The names of GridAStarStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<GridAStarStatus> kGridAStarStatusNames[] = {
    {GridAStarStatus::kFound, "found"},
    {GridAStarStatus::kNoPath, "no_path"},
    {GridAStarStatus::kBudget, "budget"},
    {GridAStarStatus::kInvalidStart, "invalid_start"},
    {GridAStarStatus::kInvalidGoal, "invalid_goal"},
};
inline const char* ToString(GridAStarStatus value) { return NameOf(kGridAStarStatusNames, value); }

class GridAStar {
 public:
  struct Result {
    GridAStarStatus status = GridAStarStatus::kNoPath;
    std::vector<Vec2> path;  ///< cell centres from start to goal (world frame)
    int expansions = 0;
  };

  /// Searches from the cell of `start` to the cell of `goal` over free cells of `grid`,
  /// restricted to the cell window [lo, hi] (inclusive, clipped to the grid). Costs are
  /// Euclidean (1 and sqrt 2 per step), the heuristic is the octile distance times
  /// heuristic_weight (>= 1; > 1 is a weighted A*: a detour within that factor of the
  /// shortest, found with far fewer expansions); diagonal moves may not cut a blocked corner.
  Result Search(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal, Vec2i lo, Vec2i hi,
                int max_expansions, double heuristic_weight = 1.0);

 private:
  // Per window cell; valid in this search iff stamp == search_id_ (no clearing between calls).
  struct Node {
    float g = 0.0f;
    std::int32_t parent = -1;
    std::uint32_t stamp = 0;
    std::uint8_t closed = 0;
  };
  std::vector<Node> nodes_;
  std::uint32_t search_id_ = 0;
  struct HeapItem {
    float f;
    std::int32_t cell;
  };
  std::vector<HeapItem> heap_;
};

}  // namespace stwp::backend
