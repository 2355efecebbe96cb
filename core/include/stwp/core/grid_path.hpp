#pragma once
// The one 8-connected grid A* of the library (cell centres, no corner cutting): scenario
// layout and reference routes, CADRL's stall recovery, the global planner's grid fallback and
// the back-end's collision-pair detours (docs/core-maps.md#grid-route-search).
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/core/occupancy_grid.hpp"

namespace stwp {

/// kTimeout: the Budget ran out, by its iteration limit (one iteration = one expansion) or its
/// wall clock; the window searches of the back-end use it as their expansion budget.
enum class GridPathStatus {
  kFound,
  kInvalidStart,  ///< start not finite, outside the window / grid, or in a blocked cell
  kInvalidGoal,   ///< the same for the goal
  kNoPath,        ///< no path through the free cells of the window
  kTimeout,       ///< the budget ran out (expansions or seconds)
  kInvalidOptions,
};
/// The names of GridPathStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<GridPathStatus> kGridPathStatusNames[] = {
    {GridPathStatus::kFound, "found"},
    {GridPathStatus::kInvalidStart, "invalid_start"},
    {GridPathStatus::kInvalidGoal, "invalid_goal"},
    {GridPathStatus::kNoPath, "no_path"},
    {GridPathStatus::kTimeout, "timeout"},
    {GridPathStatus::kInvalidOptions, "invalid_options"},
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

/// What a GridPathSearch may use beyond start, goal and budget. The defaults are the plain
/// search of FindGridPath: the whole grid, weight 1, no extra bound.
struct GridSearchOptions {
  /// A lower bound [cells] of the path length from cell (ix, iy) to the goal's cell, such as a
  /// coarse distance field: the search ranks cells by max(octile, it), which expands far fewer
  /// cells on maps with long detours. With a bound that is admissible but not consistent the
  /// path may be longer than the shortest one (closed cells are not reopened).
  using LowerBound = std::function<double(int ix, int iy)>;

  /// The cell window [window_lo, window_hi] (inclusive, clipped to the grid) the path must
  /// stay in: cells outside count as blocked. Only the window is indexed, and only the rows of
  /// it the search reaches are copied, so a search in a small window of a large grid pays
  /// for what it expands, not for the grid.
  Vec2i window_lo = Vec2i(0, 0);
  Vec2i window_hi = Vec2i::Constant(std::numeric_limits<int>::max());
  /// w >= 1 (finite): cells are ranked by cost + w max(octile, lower_bound), so the path is at
  /// most w times the shortest (for an admissible bound), found with far fewer expansions
  /// where many paths are equally short (open areas).
  double heuristic_weight = 1.0;
  LowerBound lower_bound;  ///< may be empty
  /// `grid` and the window are those of the previous call on this object, the grid unchanged,
  /// so the rows of its padded copy made so far are kept.
  bool same_grid = false;

  bool IsValid(std::string* error) const;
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
/// decision or the back-end's detours at every refinement, pays for allocating and clearing
/// them once instead of per search (a generation stamp per cell tells this search's entries
/// from older ones). Find returns exactly what a fresh object returns for the same arguments
/// (same cells, points, length, expansions, status). Not thread-safe: one object per thread.
class GridPathSearch {
 public:
  using LowerBound = GridSearchOptions::LowerBound;

  /// The search of FindGridPath.
  GridPathResult Find(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                      const Budget& budget = Budget());
  /// The search in a window, with a weight and an extra lower bound (GridSearchOptions).
  /// Invalid options give kInvalidOptions with the field in `message`.
  GridPathResult Find(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                      const Budget& budget, const GridSearchOptions& options);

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
  /// The window's free cells with a blocked ring, row-major (may be longer than the window);
  /// padded row r is valid when row_copied_[r].
  std::vector<std::uint8_t> free_;
  std::vector<std::uint8_t> row_copied_;
  Vec2i padded_lo_ = Vec2i::Zero(), padded_hi_ = Vec2i::Constant(-1);  ///< free_'s window
  /// Per padded window cell (a larger array from an earlier, larger window is kept); stamp 0:
  /// untouched.
  std::vector<Node, ZeroedAllocator<Node>> nodes_;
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
