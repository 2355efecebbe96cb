#pragma once
// 8-connected A* shortest path on an occupancy grid (cell centres, no corner cutting). Used
// to lay scenarios across a map's route and as a reference length for planners' tests.
#include <cstdint>
#include <string>
#include <utility>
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
  double time_s = 0.0;
  bool ok() const { return status == GridPathStatus::kFound; }
};

/// Shortest 8-connected path between the cells containing start and goal over the free cells
/// of `grid` (pass the inflated grid for a robot of non-zero radius). A diagonal step needs
/// both orthogonal neighbours free. Step costs are 1 and sqrt(2) cells; the octile heuristic
/// is exact for an empty grid, so the result is optimal. One budget iteration = one expansion.
/// Deterministic (ties broken by insertion order).
GridPathResult FindGridPath(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                            const Budget& budget = Budget());

/// A min-priority queue of cell indices keyed by a double, popping the smallest key first and,
/// among equal keys, the earliest pushed: the (key, insertion order) order of a binary heap
/// with an insertion counter, which grid searches need for deterministic ties. On grids most
/// keys repeat (every key is a + b sqrt(2) cells; an A* search on the office map pushes ~12
/// entries per distinct key), so entries wait in one FIFO bucket per distinct key and only
/// the distinct keys are in a heap: a push is a hash look-up and an append, a pop a read from
/// the front bucket. Keys are compared exactly (as doubles); NaN keys are not allowed.
class GridOpenList {
 public:
  bool empty() const { return heap_.empty(); }
  /// Removes every entry; keeps the storage for the next search.
  void clear();
  void push(double key, int item);
  /// The entry with the smallest key (the earliest pushed among equal keys), removed; its
  /// key in *key. Requires !empty().
  int pop(double* key);

 private:
  struct Bucket {
    double key = 0.0;
    std::vector<int> items;
    std::size_t head = 0;  ///< items before head were popped
  };
  int FindSlot(std::uint64_t bits) const;
  void Grow();
  void Erase(std::uint64_t bits);

  std::vector<Bucket> buckets_;            ///< pool; buckets of keys in the queue + free ones
  std::vector<int> free_buckets_;          ///< unused pool entries
  std::vector<std::pair<double, int>> heap_;  ///< (distinct key, bucket), min-heap on the key
  // Open addressing (linear probing) from the key's bits to its bucket; -1 = empty slot.
  std::vector<std::uint64_t> slot_keys_;
  std::vector<int> slot_buckets_;
  int last_bucket_ = -1;  ///< the bucket of the last push, while it is in the queue
};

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


 private:
  struct Node {
    double cost;
    int parent;
    /// 2 * generation_: reached by this search (cost and parent valid); + 1: closed; less:
    /// untouched by this search.
    std::uint32_t stamp;
  };
  std::vector<std::uint8_t> free_;  ///< the grid's free cells with a blocked ring
  std::vector<Node> nodes_;         ///< per padded cell
  std::uint32_t generation_ = 0;
  GridOpenList open_;  ///< keyed by f = cost + heuristic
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
