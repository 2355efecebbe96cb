#pragma once
// 8-connected A* shortest path on an occupancy grid (cell centres, no corner cutting). Used
// to lay scenarios across a map's route and as a reference length for planners' tests.
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

enum class GridPathStatus { kFound, kInvalidStart, kInvalidGoal, kNoPath, kTimeout };
/// The names of GridPathStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<GridPathStatus> kGridPathStatusNames[] = {
    {GridPathStatus::kFound, "found"},
    {GridPathStatus::kInvalidStart, "invalid_start"},
    {GridPathStatus::kInvalidGoal, "invalid_goal"},
    {GridPathStatus::kNoPath, "no_path"},
    {GridPathStatus::kTimeout, "timeout"},
};
inline const char* ToString(GridPathStatus value) { return NameOf(kGridPathStatusNames, value); }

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

  /// A lower bound [cells] of the path length from cell (ix, iy) to the goal's cell, such as a
  /// coarse distance field: the search ranks cells by max(octile, it), which expands far fewer
  /// cells on maps with long detours. With a bound that is admissible but not consistent the
  /// path may be longer than the shortest one (closed cells are not reopened).
  using LowerBound = std::function<double(int ix, int iy)>;
  /// Find with an extra lower bound (may be empty) and a weight w >= 1 on the heuristic:
  /// cells are ranked by cost + w max(octile, lower_bound), so the path is at most w times
  /// the shortest (for an admissible bound) and far fewer cells are expanded where many
  /// paths are equally short (open areas). `same_grid`: `grid` is the grid of the previous
  /// call on this object, unchanged, so its padded copy is kept (saves a pass over a large
  /// grid).
  GridPathResult Find(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                      const Budget& budget, const LowerBound& lower_bound, double weight,
                      bool same_grid);


 private:
  struct Node {
    double cost;
    int parent;
    /// 2 * generation_: reached by this search (cost and parent valid); + 1: closed; less:
    /// untouched by this search.
    std::uint32_t stamp;
  };
  /// Memory from calloc, elements left as allocated (zero): a large array's pages are
  /// mapped only when a search first touches them, so a search that expands a band of a
  /// 25-million-cell grid pays for that band, not for clearing the whole array.
  template <class T>
  struct ZeroedAllocator {
    using value_type = T;
    ZeroedAllocator() = default;
    template <class U>
    ZeroedAllocator(const ZeroedAllocator<U>&) {}
    T* allocate(std::size_t n) {
      void* p = std::calloc(n, sizeof(T));
      if (p == nullptr) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t) { std::free(p); }
    template <class U>
    void construct(U*) {}  // already zero
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const ZeroedAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const ZeroedAllocator<U>&) const { return false; }
  };
  std::vector<std::uint8_t> free_;  ///< the grid's free cells with a blocked ring
  std::vector<Node, ZeroedAllocator<Node>> nodes_;  ///< per padded cell; stamp 0: untouched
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
