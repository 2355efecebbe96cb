#include "stwp/core/grid_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

double Octile(int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

// The 8-connected moves: four straight, then four diagonal.
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// The padded copy of the free cells of the window [lo, hi] of `grid` (inside the grid): the
/// window with a blocked ring of one cell around it, row-major with w + 2 columns for a window
/// of w columns, so cell (x, y) is at (y - lo.y + 1) * (w + 2) + x - lo.x + 1 and every
/// neighbour of a window cell is in the array (the moves need no bounds checks). This writes
/// padded row `row` (0 and h + 1 are the ring's rows) into `data`.
void CopyPaddedRow(const OccupancyGrid& grid, const Vec2i& lo, const Vec2i& hi, int row,
                   std::uint8_t* data) {
  const int w = hi.x() - lo.x() + 1;
  const int h = hi.y() - lo.y() + 1;
  std::uint8_t* out = data + static_cast<std::size_t>(row) * (w + 2);
  if (row == 0 || row == h + 1) {
    std::fill(out, out + w + 2, std::uint8_t{0});
    return;
  }
  const Cell* in = grid.cells().data() +
                   static_cast<std::size_t>(row - 1 + lo.y()) * grid.width() + lo.x();
  out[0] = 0;
  for (int x = 0; x < w; ++x) out[x + 1] = in[x] == Cell::kFree ? 1 : 0;
  out[w + 1] = 0;
}

/// The whole padded copy of `grid` (CopyPaddedRow with the window = the grid).
void PadFreeCells(const OccupancyGrid& grid, std::vector<std::uint8_t>* free) {
  const Vec2i lo(0, 0), hi(grid.width() - 1, grid.height() - 1);
  free->resize((static_cast<std::size_t>(grid.width()) + 2) * (grid.height() + 2));
  for (int row = 0; row < grid.height() + 2; ++row) CopyPaddedRow(grid, lo, hi, row, free->data());
}

/// Calls visit(padded neighbour index, move k) for every free neighbour of the cell at
/// padded index p (PadFreeCells, row length pw) that a move reaches without cutting a blocked
/// corner (a diagonal needs both orthogonal neighbours free), in the order of kDx / kDy (the
/// order decides ties in A*). Move k is diagonal for k >= 4.
template <typename Visit>
void ForEachMove(const std::uint8_t* free, int pw, int p, Visit&& visit) {
  const std::uint8_t* c = free + p;
  const bool east = c[1], west = c[-1], north = c[pw], south = c[-pw];
  if (east) visit(p + 1, 0);
  if (west) visit(p - 1, 1);
  if (north) visit(p + pw, 2);
  if (south) visit(p - pw, 3);
  if (east && north && c[pw + 1]) visit(p + pw + 1, 4);
  if (east && south && c[1 - pw]) visit(p + 1 - pw, 5);
  if (west && north && c[pw - 1]) visit(p + pw - 1, 6);
  if (west && south && c[-pw - 1]) visit(p - pw - 1, 7);
}

std::uint64_t KeyBits(double key) {
  std::uint64_t bits;
  std::memcpy(&bits, &key, sizeof bits);
  return bits;
}

std::size_t SlotHash(std::uint64_t bits, std::size_t mask) {
  return static_cast<std::size_t>((bits * 0x9E3779B97F4A7C15ull) >> 32) & mask;
}

}  // namespace

void GridOpenList::clear() {
  for (const auto& [key, bucket] : heap_) {
    (void)key;
    buckets_[bucket].items.clear();
    buckets_[bucket].head = 0;
    free_buckets_.push_back(bucket);
  }
  heap_.clear();
  std::fill(slot_buckets_.begin(), slot_buckets_.end(), -1);
  last_bucket_ = -1;
}

int GridOpenList::FindSlot(std::uint64_t bits) const {
  const std::size_t mask = slot_buckets_.size() - 1;
  std::size_t i = SlotHash(bits, mask);
  while (slot_buckets_[i] >= 0 && slot_keys_[i] != bits) i = (i + 1) & mask;
  return static_cast<int>(i);
}

void GridOpenList::Grow() {
  const std::size_t size = std::max<std::size_t>(64, 2 * slot_buckets_.size());
  slot_keys_.assign(size, 0);
  slot_buckets_.assign(size, -1);
  for (const auto& [key, bucket] : heap_) {
    const int slot = FindSlot(KeyBits(key));
    slot_keys_[slot] = KeyBits(key);
    slot_buckets_[slot] = bucket;
  }
}

void GridOpenList::Erase(std::uint64_t bits) {
  // Linear probing: remove the slot, then move later entries of its run back into the hole
  // where their home position allows, so that every look-up still finds its entry.
  const std::size_t mask = slot_buckets_.size() - 1;
  std::size_t hole = static_cast<std::size_t>(FindSlot(bits));
  slot_buckets_[hole] = -1;
  for (std::size_t i = (hole + 1) & mask; slot_buckets_[i] >= 0; i = (i + 1) & mask) {
    const std::size_t home = SlotHash(slot_keys_[i], mask);
    // The entry at i may fill the hole when its home is not in (hole, i] (cyclically).
    const bool home_in_range = hole < i ? (home > hole && home <= i) : (home > hole || home <= i);
    if (home_in_range) continue;
    slot_keys_[hole] = slot_keys_[i];
    slot_buckets_[hole] = slot_buckets_[i];
    slot_buckets_[i] = -1;
    hole = i;
  }
}

void GridOpenList::push(double key, int item) {
  if (key == 0.0) key = 0.0;  // -0 and +0 are one key
  // Searches push runs of equal keys (a third of an A* search's pushes have the key just
  // popped): the last bucket pushed to is tried before the hash table.
  if (last_bucket_ >= 0 && buckets_[last_bucket_].key == key) {
    buckets_[last_bucket_].items.push_back(item);
    return;
  }
  if (2 * (heap_.size() + 1) > slot_buckets_.size()) Grow();
  const std::uint64_t bits = KeyBits(key);
  const int slot = FindSlot(bits);
  if (slot_buckets_[slot] >= 0) {
    last_bucket_ = slot_buckets_[slot];
    buckets_[last_bucket_].items.push_back(item);
    return;
  }
  int bucket;
  if (free_buckets_.empty()) {
    bucket = static_cast<int>(buckets_.size());
    buckets_.emplace_back();
  } else {
    bucket = free_buckets_.back();
    free_buckets_.pop_back();
  }
  buckets_[bucket].key = key;
  buckets_[bucket].items.push_back(item);
  slot_keys_[slot] = bits;
  slot_buckets_[slot] = bucket;
  last_bucket_ = bucket;
  heap_.emplace_back(key, bucket);
  std::push_heap(heap_.begin(), heap_.end(),
                 [](const auto& x, const auto& y) { return x.first > y.first; });
}

int GridOpenList::pop(double* key) {
  const int b = heap_.front().second;
  Bucket& bucket = buckets_[b];
  const int item = bucket.items[bucket.head++];
  *key = bucket.key;
  if (bucket.head == bucket.items.size()) {
    Erase(KeyBits(bucket.key));
    std::pop_heap(heap_.begin(), heap_.end(),
                  [](const auto& x, const auto& y) { return x.first > y.first; });
    heap_.pop_back();
    bucket.items.clear();
    bucket.head = 0;
    free_buckets_.push_back(b);
    if (last_bucket_ == b) last_bucket_ = -1;
  }
  return item;
}

GridPathResult FindGridPath(const OccupancyGrid& grid, const Vec2& start, const Vec2& goal,
                            const Budget& budget) {
  GridPathSearch search;
  return search.Find(grid, start, goal, budget);
}

bool GridSearchOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "GridSearchOptions::");
  if (!std::isfinite(heuristic_weight) || heuristic_weight < 1.0) {
    return fail("heuristic_weight", heuristic_weight, "finite and >= 1");
  }
  if (window_lo.x() > window_hi.x() || window_lo.y() > window_hi.y()) {
    return fail("window_hi",
                "(" + std::to_string(window_hi.x()) + ", " + std::to_string(window_hi.y()) + ")",
                ">= window_lo = (" + std::to_string(window_lo.x()) + ", " +
                    std::to_string(window_lo.y()) + ")");
  }
  return true;
}

GridPathResult GridPathSearch::Find(const OccupancyGrid& grid, const Vec2& start,
                                    const Vec2& goal, const Budget& budget) {
  return Find(grid, start, goal, budget, GridSearchOptions());
}

GridPathResult GridPathSearch::Find(const OccupancyGrid& grid, const Vec2& start,
                                    const Vec2& goal, const Budget& budget,
                                    const GridSearchOptions& options) {
  Stopwatch watch;
  GridPathResult result;
  if (!options.IsValid(&result.message)) {
    result.status = GridPathStatus::kInvalidOptions;
    return result;
  }
  const Vec2i lo = options.window_lo.cwiseMax(Vec2i(0, 0));
  const Vec2i hi = options.window_hi.cwiseMin(Vec2i(grid.width() - 1, grid.height() - 1));
  const bool whole_grid = lo == Vec2i(0, 0) && hi == Vec2i(grid.width() - 1, grid.height() - 1);
  auto inside = [&](const Vec2i& c) {
    return c.x() >= lo.x() && c.y() >= lo.y() && c.x() <= hi.x() && c.y() <= hi.y();
  };
  auto where = [&](const char* what, const Vec2& p) {
    return std::string(what) + " (" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) +
           ") is outside the " + (whole_grid ? "grid" : "search window") +
           " or in a blocked cell";
  };
  const Vec2i s = grid.WorldToCell(start);
  const Vec2i g = grid.WorldToCell(goal);
  if (!start.allFinite() || !inside(s) || grid.IsBlocked(s.x(), s.y())) {
    result.status = GridPathStatus::kInvalidStart;
    result.message = where("start", start);
    return result;
  }
  if (!goal.allFinite() || !inside(g) || grid.IsBlocked(g.x(), g.y())) {
    result.status = GridPathStatus::kInvalidGoal;
    result.message = where("goal", goal);
    return result;
  }
  // The padded copy of the window (CopyPaddedRow) is made row by row as the search reaches
  // the rows: a short detour in a large window copies a few rows, not the window.
  const int pw = hi.x() - lo.x() + 3;  // padded row length
  const int ph = hi.y() - lo.y() + 3;  // padded rows
  const std::size_t n = static_cast<std::size_t>(pw) * ph;
  if (!options.same_grid || padded_lo_ != lo || padded_hi_ != hi) {
    if (free_.size() < n) free_.resize(n);
    row_copied_.assign(ph, 0);
    padded_lo_ = lo;
    padded_hi_ = hi;
  }
  auto copy_rows_around = [&](int row) {
    for (int r = row - 1; r <= row + 1; ++r) {
      if (row_copied_[r]) continue;
      CopyPaddedRow(grid, lo, hi, r, free_.data());
      row_copied_[r] = 1;
    }
  };
  // A new generation marks every cell untouched; the array is cleared only when it is too
  // small or the stamps would overflow. Its layout changes with the window, which the stamps
  // do not mind: every entry of an earlier search is older than this generation.
  if (nodes_.size() < n || generation_ >= (std::numeric_limits<std::uint32_t>::max() >> 1)) {
    const std::size_t size = std::max(n, nodes_.size());
    nodes_ = decltype(nodes_)();
    nodes_.resize(size);  // zero (stamp 0 = untouched), mapped lazily
    generation_ = 0;
  }
  ++generation_;
  const std::uint32_t reached = 2 * generation_;
  const std::uint32_t closed = reached + 1;
  const double weight = options.heuristic_weight;
  const LowerBound& lower_bound = options.lower_bound;
  // The open list pops by (f, insertion order), as a heap with an insertion counter would.
  open_.clear();
  const int start_index = (s.y() - lo.y() + 1) * pw + s.x() - lo.x() + 1;
  const int goal_index = (g.y() - lo.y() + 1) * pw + g.x() - lo.x() + 1;
  nodes_[start_index] = Node{0.0, -1, reached};
  auto heuristic = [&](int dx, int dy) {
    const double octile = Octile(dx, dy);
    return weight * (lower_bound ? std::max(octile, lower_bound(g.x() + dx, g.y() + dy)) : octile);
  };
  open_.push(heuristic(s.x() - g.x(), s.y() - g.y()), start_index);
  bool found = false;
  while (!open_.empty()) {
    double f;
    const int index = open_.pop(&f);
    if (nodes_[index].stamp == closed) continue;
    nodes_[index].stamp = closed;
    if (index == goal_index) {
      found = true;
      break;
    }
    if (budget.Exhausted(result.expansions)) {
      result.status = GridPathStatus::kTimeout;
      result.message =
          "budget exhausted after " + std::to_string(result.expansions) + " expansions";
      result.time_s = watch.Seconds();
      return result;
    }
    ++result.expansions;
    const double base = nodes_[index].cost;
    // Offset of this cell from the goal (grid cells); a move adds (kDx, kDy).
    const int rx = index % pw - 1 + lo.x() - g.x();
    const int ry = index / pw - 1 + lo.y() - g.y();
    copy_rows_around(index / pw);
    ForEachMove(free_.data(), pw, index, [&](int ni, int k) {
      Node& node = nodes_[ni];
      if (node.stamp == closed) return;
      const double c = base + (k >= 4 ? kSqrt2 : 1.0);
      if (node.stamp != reached || c < node.cost) {
        node = Node{c, index, reached};
        open_.push(c + heuristic(rx + kDx[k], ry + kDy[k]), ni);
      }
    });
  }
  result.time_s = watch.Seconds();
  if (!found) {
    result.status = GridPathStatus::kNoPath;
    result.message = "goal not reachable from start through free cells";
    return result;
  }
  for (int i = goal_index; i != -1; i = nodes_[i].parent) {
    result.cells.emplace_back(i % pw - 1 + lo.x(), i / pw - 1 + lo.y());
  }
  std::reverse(result.cells.begin(), result.cells.end());
  result.points.push_back(start);
  for (std::size_t i = 1; i + 1 < result.cells.size(); ++i) {
    result.points.push_back(grid.CellToWorld(result.cells[i].x(), result.cells[i].y()));
  }
  result.points.push_back(goal);
  for (std::size_t i = 1; i < result.points.size(); ++i) {
    result.length += (result.points[i] - result.points[i - 1]).norm();
  }
  result.status = GridPathStatus::kFound;
  result.message = "path of " + std::to_string(result.cells.size()) + " cells";
  return result;
}

GridDistanceField::GridDistanceField(const OccupancyGrid& grid, const Vec2& goal,
                                     double goal_radius)
    : grid_(grid), dist_(grid.cells().size(), std::numeric_limits<float>::infinity()) {
  if (grid.empty() || !goal.allFinite() || !(goal_radius >= 0.0)) return;
  const double res = grid.resolution();
  // Distances in cells while searching, metres when stored. Pops come in the order of the
  // distance (steps are >= 1 cell, so every push is above the pop that makes it), and the
  // distances do not depend on the order among equal ones.
  std::vector<std::uint8_t> free;
  PadFreeCells(grid, &free);
  const int width = grid.width();
  const int pw = width + 2;
  std::vector<double> cost(free.size(), std::numeric_limits<double>::infinity());
  GridOpenList open;
  const Vec2i c = grid.WorldToCell(goal);
  const int reach = static_cast<int>(std::ceil(goal_radius / res)) + 1;
  for (int y = c.y() - reach; y <= c.y() + reach; ++y) {
    for (int x = c.x() - reach; x <= c.x() + reach; ++x) {
      if (grid.IsBlocked(x, y)) continue;
      const double d = (grid.CellToWorld(x, y) - goal).norm();
      if (d > goal_radius && !(x == c.x() && y == c.y())) continue;
      const int i = (y + 1) * pw + x + 1;
      cost[i] = d / res;
      open.push(cost[i], i);
      has_seed_ = true;
    }
  }
  while (!open.empty()) {
    double f;
    const int index = open.pop(&f);
    if (f > cost[index]) continue;  // stale entry
    dist_[static_cast<std::size_t>(index / pw - 1) * width + index % pw - 1] =
        static_cast<float>(f * res);
    ForEachMove(free.data(), pw, index, [&](int ni, int k) {
      const double nc = f + (k >= 4 ? kSqrt2 : 1.0);
      if (nc < cost[ni]) {
        cost[ni] = nc;
        open.push(nc, ni);
      }
    });
  }
}

double GridDistanceField::At(const Vec2& p, double search_radius) const {
  double best = std::numeric_limits<double>::infinity();
  if (dist_.empty() || !p.allFinite()) return best;
  const double res = grid_.resolution();
  const Vec2i c = grid_.WorldToCell(p);
  const int reach = static_cast<int>(std::ceil(std::max(0.0, search_radius) / res));
  for (int y = c.y() - reach; y <= c.y() + reach; ++y) {
    for (int x = c.x() - reach; x <= c.x() + reach; ++x) {
      if (grid_.IsBlocked(x, y)) continue;
      const double off = (grid_.CellToWorld(x, y) - p).norm();
      if (off > search_radius && !(x == c.x() && y == c.y())) continue;
      best = std::min(best, static_cast<double>(dist_[grid_.Index(x, y)]) + off);
    }
  }
  return best;
}

}  // namespace stwp
