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

/// FindGridPath with its per-cell arrays kept between searches: a caller that searches the
/// same grid (or grids of the same size) many times, such as CADRL's stall recovery at every
/// decision, pays for allocating and clearing them once instead of per search (a generation
/// stamp per cell tells this search's entries from older ones). Find returns exactly what
/// FindGridPath returns for the same arguments (same cells, points, length, expansions,
/// status). Not thread-safe: one object per thread.
class GridPathSearch {
 public:
  GridPathResult Find(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                      const Budget& budget = Budget());

  /// One entry of the open list: f = cost + heuristic, ties broken by insertion order.
  struct QueueEntry {
    double f;
    std::int64_t order;
    int index;
  };

 private:
  std::vector<double> cost_;
  std::vector<int> parent_;
  /// 2 * generation_: reached by this search (cost_ and parent_ valid); + 1: closed; less:
  /// untouched by this search.
  std::vector<std::uint32_t> stamp_;
  std::uint32_t generation_ = 0;
  std::vector<QueueEntry> open_;  ///< binary min-heap on (f, order)
};

/// Path distance to a goal from every free cell of a grid: Dijkstra over the same 8-connected
/// moves as FindGridPath (no corner cutting), seeded with every free cell within
/// `goal_radius` of the goal at its straight distance. Cost O(cells log cells) once; a query
/// is O(1) plus a small window. Used to measure progress along the map, not as the crow flies.
class GridDistanceField {
 public:
  GridDistanceField() = default;
  /// Pass the inflated grid for a robot of non-zero radius. No seed (the goal region is
  /// blocked or outside the grid) leaves every distance infinite.
  GridDistanceField(const OccupancyGrid& grid, const Vec2& goal, double goal_radius);

  /// Distance [m] from p to the goal: the smallest field value + offset over the free cells
  /// within `search_radius` of p (a robot close to a wall stands in an inflated cell);
  /// +infinity when none reaches the goal.
  double At(const Vec2& p, double search_radius = 0.5) const;
  bool has_seed() const { return has_seed_; }

 private:
  OccupancyGrid grid_;
  std::vector<float> dist_;
  bool has_seed_ = false;
};

}  // namespace stwp
