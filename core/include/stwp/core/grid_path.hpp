#pragma once
// 8-connected A* shortest path on an occupancy grid (cell centres, no corner cutting). Used
// to lay scenarios across a map's route and as a reference length for planners' tests.
#include <cstdint>
#include <string>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

enum class GridPathStatus { kFound, kInvalidStart, kInvalidGoal, kNoPath, kTimeout };
const char* ToString(GridPathStatus s);

struct GridPathResult {
  GridPathStatus status = GridPathStatus::kNoPath;
  std::string message;
  std::vector<Vec2i> cells;  ///< start cell ... goal cell
  std::vector<Vec2> points;  ///< world points: start, the cell centres between, goal
  double length = 0.0;       ///< [m] polyline length of `points`
  std::int64_t expansions = 0;
  double seconds = 0.0;
  bool found() const { return status == GridPathStatus::kFound; }
};

/// Shortest 8-connected path between the cells containing start and goal over the free cells
/// of `grid` (pass the inflated grid for a robot of non-zero radius). A diagonal step needs
/// both orthogonal neighbours free. Step costs are 1 and sqrt(2) cells; the octile heuristic
/// is exact for an empty grid, so the result is optimal. One budget iteration = one expansion.
/// Deterministic (ties broken by insertion order).
GridPathResult FindGridPath(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                            const Budget& budget = Budget());

}  // namespace stwp
