#include "stwp/global/hybrid_astar.hpp"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

#include "stwp/core/grid_path.hpp"
#include "stwp/core/validation.hpp"

namespace stwp {
namespace {

bool HeapGreater(double fa, int na, double fb, int nb) {
  // Min-heap on f; ties broken by node index for determinism.
  return fa > fb || (fa == fb && na > nb);
}

std::string Describe(const Vec2& p) {
  std::ostringstream out;
  out << "(" << FormatNumber(p.x()) << ", " << FormatNumber(p.y()) << ")";
  return out.str();
}

}  // namespace

bool HybridAStarOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "HybridAStarOptions::");
  if (accel_levels < 3 || accel_levels % 2 == 0) {
    return fail("accel_levels", accel_levels, "odd and >= 3");
  }
  if (!IsPositive(tau)) return fail("tau", tau, "> 0");
  if (!IsPositive(rho)) return fail("rho", rho, "> 0");
  if (!(std::isfinite(epsilon) && epsilon >= 1.0)) return fail("epsilon", epsilon, ">= 1");
  if (!(IsPositive(heuristic_speed_fraction) && heuristic_speed_fraction <= 1.0)) {
    return fail("heuristic_speed_fraction", heuristic_speed_fraction, "in (0, 1]");
  }
  if (!IsNonNegative(obstacle_heuristic_resolution)) {
    return fail("obstacle_heuristic_resolution", obstacle_heuristic_resolution, ">= 0");
  }
  if (max_coarse_cells <= 0) {
    return fail("max_coarse_cells", static_cast<double>(max_coarse_cells), "> 0");
  }
  if (!IsNonNegative(resolution)) return fail("resolution", resolution, ">= 0");
  if (max_hash_cells <= 0) {
    return fail("max_hash_cells", static_cast<double>(max_hash_cells), "> 0");
  }
  if (velocity_bins < 0) return fail("velocity_bins", velocity_bins, ">= 0");
  if (!IsPositive(clearance)) return fail("clearance", clearance, "> 0");
  if (min_samples < 1) return fail("min_samples", min_samples, ">= 1");
  if (!(IsPositive(max_sample_spacing_cells) && max_sample_spacing_cells <= 1.0)) {
    return fail("max_sample_spacing_cells", max_sample_spacing_cells, "in (0, 1]");
  }
  if (!(std::isfinite(shot_distance) && shot_distance >= 0.0)) {
    return fail("shot_distance", shot_distance, ">= 0");
  }
  if (shot_time_scales.empty()) return fail("shot_time_scales.size()", 0, ">= 1");
  for (double s : shot_time_scales) {
    if (!IsPositive(s)) return fail("shot_time_scales[]", s, "> 0");
  }
  if (!IsPositive(min_shot_duration)) return fail("min_shot_duration", min_shot_duration, "> 0");
  if (!IsPositive(nudge_max_distance)) {
    return fail("nudge_max_distance", nudge_max_distance, "> 0");
  }
  if (max_nodes < 0) return fail("max_nodes", static_cast<double>(max_nodes), ">= 0");
  if (!(std::isfinite(fallback_heuristic_weight) && fallback_heuristic_weight >= 1.0)) {
    return fail("fallback_heuristic_weight", fallback_heuristic_weight, ">= 1");
  }
  if (!IsPositive(fallback_area)) return fail("fallback_area", fallback_area, "> 0");
  if (!IsPositive(fallback_expansions_per_step)) {
    return fail("fallback_expansions_per_step", fallback_expansions_per_step, "> 0");
  }
  if (fallback_expansions < 0) {
    return fail("fallback_expansions", static_cast<double>(fallback_expansions), ">= 0");
  }
  return true;
}

HybridAStar::HybridAStar(std::shared_ptr<const StaticMap> map, const HybridAStarOptions& options,
                         const RobotParams& robot)
    : map_(std::move(map)), options_(options), robot_(robot) {
  if (map_ == nullptr || map_->esdf.empty() || map_->raw.empty()) {
    throw InputError("<input>", "HybridAStar::map", "empty",
                     "needs a StaticMap with a raw grid and its ESDF");
  }
  ValidateOrThrow(options_, "<input>", "HybridAStarOptions", "invalid");
  ValidateOrThrow(robot_, "<input>", "HybridAStar robot", "invalid");
  const int levels = options_.accel_levels;
  const int half = levels / 2;
  for (int ix = -half; ix <= half; ++ix) {
    for (int iy = -half; iy <= half; ++iy) {
      const Vec2 u(robot_.a_max * ix / half, robot_.a_max * iy / half);
      inputs_.push_back(u);
      input_costs_.push_back((u.squaredNorm() + options_.rho) * options_.tau);
    }
  }
  const Esdf& esdf = map_->esdf;
  // Samples at most 2 clearance apart: each one keeps robot_radius + clearance from the
  // squares, so the disc of radius clearance around it keeps robot_radius, and these discs
  // cover the curve between samples.
  sample_spacing_ =
      std::min(options_.max_sample_spacing_cells * esdf.resolution(), 2.0 * options_.clearance);
  threshold_ = map_->robot_radius + options_.clearance;
  map_min_ = map_->raw.min_corner();
  map_max_ = map_->raw.max_corner();
  ResolveDerivedOptions();
  disc_ = DiscTest(map_.get(), threshold_);
  hash_origin_ = map_->raw.min_corner();
  const Vec2 extent = map_->raw.max_corner() - hash_origin_;
  hash_width_ = std::max(1, static_cast<int>(std::ceil(extent.x() / options_.resolution)));
  hash_height_ = std::max(1, static_cast<int>(std::ceil(extent.y() / options_.resolution)));
  num_velocity_keys_ =
      options_.velocity_bins > 0 ? options_.velocity_bins * options_.velocity_bins : 1;
  const std::size_t keys =
      static_cast<std::size_t>(hash_width_) * hash_height_ * num_velocity_keys_;
  // Zeroed pages from calloc: only the keys a search touches are ever written, so the
  // construction does not pay for the whole table (tens of MB on a 512 m x 512 m map).
  keys_.reset(static_cast<KeyState*>(std::calloc(keys, sizeof(KeyState))));
  num_keys_ = keys;
  if (keys_ == nullptr) {
    throw InputError("<input>", "HybridAStar::keys", std::to_string(keys), "cannot allocate");
  }
  {
    // Cells whose closed square may hold a free point: the connectivity labels and the
    // candidates of the fallback's cell graph.
    const OccupancyGrid& grid = map_->raw;
    const std::size_t n = static_cast<std::size_t>(grid.width()) * grid.height();
    const Cell* cells = grid.cells().data();
    const double* f = map_->esdf.data().data();
    // At a free centre the raw ESDF is >= the exact square distance, which grows by at most
    // half a cell diagonal inside the cell; a blocked square holds no free point.
    const double reach = grid.resolution() * 0.70710678118654752;
    std::vector<std::uint8_t> may_hold(n);
    for (std::size_t i = 0; i < n; ++i) {
      may_hold[i] = cells[i] == Cell::kFree && f[i] + reach >= threshold_;
    }
    if (options_.connectivity_check) LabelComponents(may_hold);
    free_centres_ = OccupancyGrid(grid.width(), grid.height(), grid.resolution(), grid.origin(),
                                  Cell::kOccupied);
    const std::vector<std::uint8_t> clear = disc_.CentresClear(may_hold);
    for (int iy = 0; iy < grid.height(); ++iy) {
      const std::uint8_t* row = clear.data() + static_cast<std::size_t>(iy) * grid.width();
      for (int ix = 0; ix < grid.width(); ++ix) {
        if (row[ix]) free_centres_.set(ix, iy, Cell::kFree);
      }
    }
  }
  if (options_.obstacle_heuristic) BuildCoarseGrid();
}

void HybridAStar::ResolveDerivedOptions() {
  const double cell = map_->raw.resolution();
  const Vec2 extent = map_max_ - map_min_;
  const double area = extent.x() * extent.y();
  const double radius = map_->robot_radius;
  // Coarse heuristic grid: a whole number of map cells per side.
  if (options_.obstacle_heuristic_resolution > 0.0) {
    coarse_factor_ =
        std::max(1, static_cast<int>(std::lround(options_.obstacle_heuristic_resolution / cell)));
  } else {
    const double bound = std::sqrt(area / static_cast<double>(options_.max_coarse_cells));
    coarse_factor_ = std::max({1, static_cast<int>(std::lround(2.0 * radius / 3.0 / cell)),
                               static_cast<int>(std::ceil(bound / cell - 1e-9))});
  }
  options_.obstacle_heuristic_resolution = coarse_factor_ * cell;
  // Hash grid.
  if (options_.resolution <= 0.0) {
    const double base = radius > 0.0 ? radius / 3.0 : 2.0 * cell;
    options_.resolution =
        std::max(base, std::sqrt(area / static_cast<double>(options_.max_hash_cells)));
  }
  const double hash_cells = std::ceil(extent.x() / options_.resolution) *
                            std::ceil(extent.y() / options_.resolution) *
                            (options_.velocity_bins > 0 ? options_.velocity_bins * options_.velocity_bins : 1);
  if (options_.max_nodes <= 0) {
    options_.max_nodes = static_cast<std::int64_t>(std::clamp(2.0 * hash_cells, 2.0e5, 4.0e6));
  }
}

void HybridAStar::BuildCoarseGrid() {
  const OccupancyGrid& raw = map_->raw;
  const int w = raw.width(), h = raw.height(), m = coarse_factor_;
  coarse_width_ = (w + m - 1) / m;
  coarse_height_ = (h + m - 1) / m;
  coarse_free_.assign(static_cast<std::size_t>(coarse_width_) * coarse_height_, 0);
  coarse_distance_.assign(coarse_free_.size(), std::numeric_limits<float>::infinity());
  // A coarse cell is free when it holds a map cell whose centre is free by the search's rule.
  // (Every free point lies in a cell that may hold one, but marking those makes narrow
  // gaps the robot cannot pass look open and the heuristic much weaker; a free point in a
  // coarse cell without a free centre gets an infinite bound, and the grid fallback keeps
  // the search complete.)
  const Cell* centres = free_centres_.cells().data();
  for (int iy = 0; iy < h; ++iy) {
    std::uint8_t* coarse_row = coarse_free_.data() + static_cast<std::size_t>(iy / m) * coarse_width_;
    const Cell* row = centres + static_cast<std::size_t>(iy) * w;
    for (int ix = 0; ix < w; ++ix) {
      if (row[ix] == Cell::kFree) coarse_row[ix / m] = 1;
    }
  }
}

void HybridAStar::ComputeGoalDistances() {
  const double res = options_.obstacle_heuristic_resolution;
  const int gx =
      std::clamp(static_cast<int>((goal_.x() - map_min_.x()) / res), 0, coarse_width_ - 1);
  const int gy =
      std::clamp(static_cast<int>((goal_.y() - map_min_.y()) / res), 0, coarse_height_ - 1);
  const int start = gy * coarse_width_ + gx;
  if (start == coarse_goal_cell_) return;  // same goal cell as the last plan: still valid
  coarse_goal_cell_ = start;
  std::fill(coarse_distance_.begin(), coarse_distance_.end(),
            std::numeric_limits<float>::infinity());
  coarse_settled_.assign(coarse_distance_.size(), 0);
  coarse_heap_.clear();
  coarse_distance_[start] = 0.0f;
  coarse_heap_.push_back({0.0f, start});
}

void HybridAStar::SettleCoarse(int cell) const {
  // Dijkstra from the goal's coarse cell, paused between look-ups and resumed only as far as
  // a look-up needs: the operations, and so the values, are those of one uninterrupted run,
  // but a search that stays near the straight route settles only part of the map.
  auto greater = [](const CoarseItem& a, const CoarseItem& b) { return a.first > b.first; };
  const float straight = static_cast<float>(options_.obstacle_heuristic_resolution),
              diagonal = static_cast<float>(options_.obstacle_heuristic_resolution * std::sqrt(2.0));
  while (!coarse_settled_[cell] && !coarse_heap_.empty()) {
    std::pop_heap(coarse_heap_.begin(), coarse_heap_.end(), greater);
    const auto [d, c] = coarse_heap_.back();
    coarse_heap_.pop_back();
    if (d > coarse_distance_[c]) continue;
    coarse_settled_[c] = 1;
    const int x = c % coarse_width_, y = c / coarse_width_;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= coarse_width_ || ny >= coarse_height_) continue;
        const int n = ny * coarse_width_ + nx;
        if (!coarse_free_[n]) continue;
        const float nd = d + ((dx != 0 && dy != 0) ? diagonal : straight);
        if (nd < coarse_distance_[n]) {
          coarse_distance_[n] = nd;
          coarse_heap_.push_back({nd, n});
          std::push_heap(coarse_heap_.begin(), coarse_heap_.end(), greater);
        }
      }
    }
  }
}

double HybridAStar::GoalDistanceBound(const Vec2& p) const {
  const double d = CoarseGoalDistance(p);
  constexpr double kOctileExcess = 1.0823922002923940;  // 1 / cos(22.5 deg)
  return std::max(0.0, d / kOctileExcess - std::sqrt(2.0) * options_.obstacle_heuristic_resolution);
}

double HybridAStar::CoarseGoalDistance(const Vec2& p) const {
  const double res = options_.obstacle_heuristic_resolution;
  const int cx = static_cast<int>((p.x() - map_min_.x()) / res);
  const int cy = static_cast<int>((p.y() - map_min_.y()) / res);
  if (cx < 0 || cy < 0 || cx >= coarse_width_ || cy >= coarse_height_) {
    return std::numeric_limits<double>::infinity();
  }
  const int cell = cy * coarse_width_ + cx;
  // A blocked coarse cell other than the goal's is never reached (infinite distance).
  if (!coarse_free_[cell] && cell != coarse_goal_cell_) return std::numeric_limits<double>::infinity();
  SettleCoarse(cell);
  return coarse_distance_[cell];
}

bool HybridAStar::IsFree(const Vec2& p) const { return disc_.Clear(p); }

bool HybridAStar::IsSegmentFree(const TrajectorySegment& segment, double speed_bound) const {
  // Samples at s_k = k T / n, k = 1..n, at most sample_spacing_ (<= 2 clearance) apart along
  // the curve (the arc between two samples is at most speed_bound T / n). A sample passes
  // when the disc of radius robot_radius + clearance around it is clear of the squares (DiscTest:
  // the core disc-sweep rule at a point, StaticMap::SweepClear(p, p, r), exactly); then
  // the discs of radius `clearance` around consecutive samples cover the arc between them, so
  // the robot disc is clear everywhere on the curve. The exact square distance is
  // 1-Lipschitz: a sample whose distance is at least d certifies every point within
  // d - threshold of it, which are skipped, not looked up, with the same answer.
  const double length_bound = speed_bound * segment.duration;
  const int n =
      std::max(options_.min_samples, static_cast<int>(std::ceil(length_bound / sample_spacing_)));
  const double step = length_bound / n;  // arc-length bound between consecutive samples
  int k = options_.distance_certificate ? 0 : 1;  // k = 0: the start, for its certificate
  while (k <= n) {
    const Vec2 p = segment.Position(segment.duration * k / n);
    // The per-cell bound usually decides; below it, the exact test (O(1) on coarse maps).
    double lower = 0.0;
    if (!disc_.Clear(p, &lower)) return false;
    if (!options_.distance_certificate || step <= 0.0) {
      ++k;
      continue;
    }
    const double reach = std::max(0.0, lower - threshold_);  // certified arc length from p
    if (reach >= (n - k) * step) return true;
    k += 1 + static_cast<int>(reach / step);
  }
  return true;
}

int HybridAStar::PositionCell(const Vec2& p) const {
  const double fx = (p.x() - hash_origin_.x()) / options_.resolution;
  const double fy = (p.y() - hash_origin_.y()) / options_.resolution;
  if (!(fx >= 0.0 && fy >= 0.0)) return -1;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  if (ix >= hash_width_ || iy >= hash_height_) return -1;
  return iy * hash_width_ + ix;
}

int HybridAStar::Key(int cell, const Vec2& v) const {
  if (options_.velocity_bins <= 0) return cell;
  const int b = options_.velocity_bins;
  auto bin = [&](double x) {
    const int i = static_cast<int>(std::floor((x + robot_.v_max) / (2.0 * robot_.v_max) * b));
    return std::clamp(i, 0, b - 1);
  };
  return cell * num_velocity_keys_ + bin(v.y()) * b + bin(v.x());
}

double HybridAStar::Heuristic(const Vec2& p, const Vec2& v, double* duration) const {
  const Vec2 dp = goal_ - p;
  const double t_min =
      dp.lpNorm<Eigen::Infinity>() / (options_.heuristic_speed_fraction * robot_.v_max);
  const BoundaryValueCost c = MinimumBoundaryValueCost(dp, v, Vec2::Zero(), options_.rho, t_min);
  if (duration != nullptr) *duration = c.duration;
  double cost = c.cost;
  if (options_.obstacle_heuristic) {
    // Both are lower bounds of the cost-to-go, so is their maximum.
    cost = std::max(cost, options_.rho * GoalDistanceBound(p) / robot_.v_max);
  }
  return options_.epsilon * cost;
}

bool HybridAStar::TryShot(const Node& node, TrajectorySegment* shot, double* shot_cost) const {
  double t_opt = 0.0;
  Heuristic(node.p, node.v, &t_opt);
  for (double scale : options_.shot_time_scales) {
    const double T = std::max(options_.min_shot_duration, scale * t_opt);
    const TrajectorySegment s = BoundaryValueCubic(node.p, node.v, goal_, Vec2::Zero(), T);
    // The input is linear in time: its per-axis extremes are at the ends.
    const Vec2 a0 = s.Acceleration(0.0), a1 = s.Acceleration(T);
    const double limit = robot_.a_max * (1.0 + 1e-9);
    if (a0.cwiseAbs().maxCoeff() > limit || a1.cwiseAbs().maxCoeff() > limit) continue;
    // Speed is the norm of a quadratic: sample it densely enough (and bound the length).
    const int n = std::max(options_.min_samples, 16);
    double speed_bound = 0.0;
    bool too_fast = false;
    for (int k = 0; k <= n; ++k) {
      const double speed = s.Velocity(T * k / n).norm();
      speed_bound = std::max(speed_bound, speed);
      if (speed > robot_.v_max * (1.0 + 1e-9)) too_fast = true;
    }
    if (too_fast) continue;
    // Between velocity samples the speed can exceed the sampled maximum by at most
    // |a|max * dt / 2; use that as the length bound for the collision sampling.
    const double a_bound = std::max(a0.norm(), a1.norm());
    speed_bound += 0.5 * a_bound * T / n;
    if (!IsSegmentFree(s, speed_bound)) continue;
    // Cost: integral of |u|^2 (u linear: exact Simpson) plus rho T.
    const Vec2 am = s.Acceleration(0.5 * T);
    const double effort = T / 6.0 * (a0.squaredNorm() + 4.0 * am.squaredNorm() + a1.squaredNorm());
    *shot = s;
    *shot_cost = effort + options_.rho * T;
    return true;
  }
  return false;
}

bool HybridAStar::Nudge(const Vec2& p, Vec2* free_point) const {
  // Nearest map cell centre that is free by the search's rule, searched over the disc of
  // radius nudge_max_distance.
  const Esdf& esdf = map_->esdf;
  const double res = esdf.resolution();
  const int r = static_cast<int>(std::ceil(options_.nudge_max_distance / res));
  const int cx = static_cast<int>(std::floor((p.x() - esdf.origin().x()) / res));
  const int cy = static_cast<int>(std::floor((p.y() - esdf.origin().y()) / res));
  double best = std::numeric_limits<double>::infinity();
  for (int iy = cy - r; iy <= cy + r; ++iy) {
    for (int ix = cx - r; ix <= cx + r; ++ix) {
      if (ix < 0 || iy < 0 || ix >= esdf.width() || iy >= esdf.height()) continue;
      const Vec2 c = esdf.origin() + res * Vec2(ix + 0.5, iy + 0.5);
      const double d = (c - p).norm();
      if (d > options_.nudge_max_distance || d >= best) continue;
      if (!IsFree(c)) continue;
      best = d;
      *free_point = c;
    }
  }
  return std::isfinite(best);
}

void HybridAStar::LabelComponents(const std::vector<std::uint8_t>& candidate) {
  // Labels per run of consecutive candidate cells in a row (far fewer runs than cells on
  // fine maps): union-find over the runs, a run joined to the runs of the row below that it
  // touches 8-connectedly (their x ranges overlap once widened by one cell).
  const OccupancyGrid& raw = map_->raw;
  const int w = raw.width(), h = raw.height();
  run_row_start_.assign(static_cast<std::size_t>(h) + 1, 0);
  run_begin_.clear();
  run_end_.clear();
  std::vector<int> parent;
  auto find = [&parent](int r) {
    while (parent[r] != r) {
      parent[r] = parent[parent[r]];
      r = parent[r];
    }
    return r;
  };
  for (int iy = 0; iy < h; ++iy) {
    run_row_start_[iy] = static_cast<int>(run_begin_.size());
    const std::uint8_t* row = candidate.data() + static_cast<std::size_t>(iy) * w;
    for (int ix = 0; ix < w;) {
      if (!row[ix]) {
        ++ix;
        continue;
      }
      const int begin = ix;
      while (ix < w && row[ix]) ++ix;
      run_begin_.push_back(begin);
      run_end_.push_back(ix);
      parent.push_back(static_cast<int>(parent.size()));
    }
    if (iy == 0) continue;
    // Two pointers over this row's and the previous row's runs (both sorted by x).
    int p = run_row_start_[iy - 1];
    const int p_end = run_row_start_[iy];
    for (int r = run_row_start_[iy]; r < static_cast<int>(run_begin_.size()); ++r) {
      while (p < p_end && run_end_[p] < run_begin_[r]) ++p;  // ends left of r's widened range
      for (int q = p; q < p_end && run_begin_[q] <= run_end_[r]; ++q) {
        const int a = find(r), b = find(q);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  run_row_start_[h] = static_cast<int>(run_begin_.size());
  run_label_.resize(parent.size());
  for (std::size_t r = 0; r < parent.size(); ++r) run_label_[r] = find(static_cast<int>(r));
}

int HybridAStar::ComponentOf(int ix, int iy) const {
  const auto first = run_begin_.begin() + run_row_start_[iy];
  const auto last = run_begin_.begin() + run_row_start_[iy + 1];
  const auto it = std::upper_bound(first, last, ix);  // first run starting right of ix
  if (it == first) return -1;
  const std::size_t r = static_cast<std::size_t>(it - run_begin_.begin()) - 1;
  return ix < run_end_[r] ? run_label_[r] : -1;
}

bool HybridAStar::Connected(const Vec2& a, const Vec2& b) const {
  if (run_row_start_.empty()) return true;
  // A free point lies in a map cell that may hold one, and a continuous free path moves
  // between 8-adjacent such cells, so free points in different components are disconnected.
  const OccupancyGrid& raw = map_->raw;
  const Vec2i ca = raw.WorldToCell(a), cb = raw.WorldToCell(b);
  if (!raw.InBounds(ca.x(), ca.y()) || !raw.InBounds(cb.x(), cb.y())) return false;
  const int la = ComponentOf(ca.x(), ca.y());
  const int lb = ComponentOf(cb.x(), cb.y());
  return la >= 0 && la == lb;
}

PolynomialTrajectory HybridAStar::Reconstruct(int node) const {
  std::vector<int> chain;
  for (int n = node; n >= 0; n = nodes_[n].parent) chain.push_back(n);
  std::reverse(chain.begin(), chain.end());
  PolynomialTrajectory trajectory;
  for (std::size_t i = 1; i < chain.size(); ++i) {
    const Node& parent = nodes_[chain[i - 1]];
    const Node& child = nodes_[chain[i]];
    trajectory.Append(TrajectorySegment::ConstantInput(parent.p, parent.v, child.u, options_.tau));
  }
  return trajectory;
}

HybridAStarResult HybridAStar::Plan(const Vec2& start, const Vec2& start_velocity, const Vec2& goal,
                                    const Budget& budget) {
  Stopwatch watch;
  HybridAStarResult result;
  result.start_requested = result.start_used = start;
  result.goal_requested = result.goal_used = goal;
  auto finish = [&](HybridAStarStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    result.time_s = watch.Seconds();
    return result;
  };

  // --- Validate and, by policy, repair the end points.
  if (!AllFinite(start) || !AllFinite(start_velocity)) {
    return finish(HybridAStarStatus::kInvalidStart, "start or start velocity is not finite");
  }
  if (!AllFinite(goal)) return finish(HybridAStarStatus::kInvalidGoal, "goal is not finite");
  if (start_velocity.norm() > robot_.v_max * (1.0 + 1e-9)) {
    return finish(HybridAStarStatus::kInvalidStart,
                  "start speed " + FormatNumber(start_velocity.norm()) + " exceeds v_max " +
                      FormatNumber(robot_.v_max));
  }
  if (!InMap(start)) {
    return finish(HybridAStarStatus::kInvalidStart,
                  "start " + Describe(start) + " is outside the map");
  }
  if (!InMap(goal)) {
    return finish(HybridAStarStatus::kInvalidGoal,
                  "goal " + Describe(goal) + " is outside the map");
  }
  std::string notes;
  if (!IsFree(start)) {
    Vec2 moved;
    if (options_.start_policy == EndpointPolicy::kReject) {
      return finish(HybridAStarStatus::kInvalidStart,
                    "start " + Describe(start) + " is in collision (policy reject)");
    }
    if (!Nudge(start, &moved)) {
      return finish(HybridAStarStatus::kInvalidStart,
                    "start " + Describe(start) + " is in collision and no free point lies within " +
                        FormatNumber(options_.nudge_max_distance) + " m");
    }
    result.start_used = moved;
    result.start_adjusted = true;
    notes += "; start moved " + FormatNumber((moved - start).norm()) + " m to " + Describe(moved);
  }
  if (!IsFree(goal)) {
    Vec2 moved;
    if (options_.goal_policy == EndpointPolicy::kReject) {
      return finish(HybridAStarStatus::kInvalidGoal,
                    "goal " + Describe(goal) + " is in collision (policy reject)");
    }
    if (!Nudge(goal, &moved)) {
      return finish(HybridAStarStatus::kInvalidGoal,
                    "goal " + Describe(goal) + " is in collision and no free point lies within " +
                        FormatNumber(options_.nudge_max_distance) + " m");
    }
    result.goal_used = moved;
    result.goal_adjusted = true;
    notes += "; goal moved " + FormatNumber((moved - goal).norm()) + " m to " + Describe(moved);
  }
  if (options_.connectivity_check && !Connected(result.start_used, result.goal_used)) {
    return finish(HybridAStarStatus::kNoPath,
                  "start and goal lie in different free components of the map" + notes);
  }

  // --- Search.
  goal_ = result.goal_used;
  if (options_.obstacle_heuristic) ComputeGoalDistances();
  if (++generation_ == 0) {  // wrapped: clear the stamps once
    for (std::size_t k = 0; k < num_keys_; ++k) keys_[k].stamp = 0;
    generation_ = 1;
  }
  nodes_.clear();
  heap_.clear();
  auto heap_push = [&](double f, int n) {
    heap_.push_back({f, n});
    std::push_heap(heap_.begin(), heap_.end(), [](const HeapEntry& a, const HeapEntry& b) {
      return HeapGreater(a.f, a.node, b.f, b.node);
    });
  };
  auto heap_pop = [&]() {
    std::pop_heap(heap_.begin(), heap_.end(), [](const HeapEntry& a, const HeapEntry& b) {
      return HeapGreater(a.f, a.node, b.f, b.node);
    });
    const HeapEntry e = heap_.back();
    heap_.pop_back();
    return e;
  };

  {
    Node root;
    root.p = result.start_used;
    root.v = start_velocity;
    root.u = Vec2::Zero();
    root.g = 0.0;
    root.f = Heuristic(root.p, root.v, nullptr);
    const int cell = PositionCell(root.p);
    root.key = Key(cell, root.v);
    nodes_.push_back(root);
    keys_[root.key] = {generation_, 0, 0};
    heap_push(root.f, 0);
  }
  int best_node = 0;
  double best_distance = (nodes_[0].p - goal_).norm();
  bool pool_full = false, capped = false;
  std::int64_t fallback_limit = options_.fallback_expansions;
  if (fallback_limit <= 0) {
    double route = best_distance;
    if (options_.obstacle_heuristic) {
      const double d = GoalDistanceBound(nodes_[0].p);
      if (std::isfinite(d)) route = std::max(route, d);
    }
    const double steps = route / (robot_.v_max * options_.tau);
    const double floor = options_.fallback_area / (options_.resolution * options_.resolution);
    fallback_limit = static_cast<std::int64_t>(
        std::max(std::round(floor), std::floor(options_.fallback_expansions_per_step * steps)));
  }

  while (!heap_.empty()) {
    if (budget.Exhausted(result.expansions)) {
      result.trajectory = Reconstruct(best_node);
      result.cost = nodes_[best_node].g;
      result.nodes_generated = static_cast<std::int64_t>(nodes_.size());
      return finish(HybridAStarStatus::kTimeout,
                    "budget exhausted after " + std::to_string(result.expansions) +
                        " expansions; trajectory ends " + FormatNumber(best_distance) +
                        " m from the goal" + notes);
    }
    if (options_.grid_fallback && result.expansions >= fallback_limit) {
      capped = true;
      break;
    }
    const HeapEntry entry = heap_pop();
    const Node node = nodes_[entry.node];
    KeyState& state = keys_[node.key];
    if (state.node != entry.node || state.closed) continue;  // stale
    state.closed = 1;
    ++result.expansions;
    if (options_.record_expansions) {
      const Vec2 parent = node.parent >= 0 ? nodes_[node.parent].p : node.p;
      result.expansions_log.push_back({node.p, parent});
    }
    const double distance = (node.p - goal_).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best_node = entry.node;
    }
    if (distance <= options_.shot_distance) {
      TrajectorySegment shot;
      double shot_cost = 0.0;
      if (TryShot(node, &shot, &shot_cost)) {
        result.trajectory = Reconstruct(entry.node);
        result.trajectory.Append(shot);
        result.cost = node.g + shot_cost;
        result.nodes_generated = static_cast<std::int64_t>(nodes_.size());
        return finish(
            HybridAStarStatus::kExact,
            "reached the goal after " + std::to_string(result.expansions) + " expansions" + notes);
      }
    }
    const int parent_cell = node.key / num_velocity_keys_;
    const double speed0 = node.v.norm();
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      const Vec2& u = inputs_[i];
      const double tau = options_.tau;
      const Vec2 v1 = node.v + u * tau;
      const double speed1 = v1.norm();
      if (speed1 > robot_.v_max * (1.0 + 1e-9)) continue;
      const Vec2 p1 = node.p + node.v * tau + 0.5 * tau * tau * u;
      const int cell = PositionCell(p1);
      if (cell < 0 || cell == parent_cell) continue;
      const int key = Key(cell, v1);
      KeyState& child_state = keys_[key];
      const bool seen = child_state.stamp == generation_;
      if (seen && child_state.closed) continue;
      const double g = node.g + input_costs_[i];
      // (A child cut off from the goal on the coarse grid gets an infinite heuristic below and
      // is never expanded before a finite one.)
      if (seen && child_state.node >= 0 && nodes_[child_state.node].g <= g) continue;
      // Speed along a constant-input primitive is the norm of a linear function of time:
      // its maximum is at an end.
      const TrajectorySegment segment = TrajectorySegment::ConstantInput(node.p, node.v, u, tau);
      if (!IsSegmentFree(segment, std::max(speed0, speed1))) continue;
      if (static_cast<std::int64_t>(nodes_.size()) >= options_.max_nodes) {
        pool_full = true;
        break;
      }
      Node child;
      child.p = p1;
      child.v = v1;
      child.u = u;
      child.g = g;
      child.f = g + Heuristic(p1, v1, nullptr);
      child.parent = entry.node;
      child.key = key;
      const int index = static_cast<int>(nodes_.size());
      nodes_.push_back(child);
      if (!seen) {
        child_state.stamp = generation_;
        child_state.closed = 0;
      }
      child_state.node = index;
      heap_push(child.f, index);
    }
    if (pool_full) break;
  }

  result.nodes_generated = static_cast<std::int64_t>(nodes_.size());
  const std::string why = capped      ? "fallback expansion limit " + std::to_string(fallback_limit)
                          : pool_full ? std::string("node pool full")
                                      : std::string("search space exhausted");
  if (options_.grid_fallback) {
    PolynomialTrajectory fallback;
    double fallback_cost = 0.0;
    std::int64_t cell_expansions = 0;
    if (GridFallback(result.start_used, start_velocity, goal_, &fallback, &fallback_cost,
                     &cell_expansions)) {
      result.trajectory = std::move(fallback);
      result.cost = fallback_cost;
      result.grid_fallback = true;
      return finish(HybridAStarStatus::kExact,
                    "reached the goal by the grid fallback (" + why + " after " +
                        std::to_string(result.expansions) + " expansions; grid path after " +
                        std::to_string(cell_expansions) + " cell expansions)" + notes);
    }
  }
  if (best_node == 0) {
    return finish(HybridAStarStatus::kNoPath, why + " without leaving the start" + notes);
  }
  result.trajectory = Reconstruct(best_node);
  result.cost = nodes_[best_node].g;
  return finish(HybridAStarStatus::kApproximate,
                why + " after " + std::to_string(result.expansions) +
                    " expansions; trajectory ends " + FormatNumber(best_distance) +
                    " m from the goal" + notes);
}

bool HybridAStar::GridFallback(const Vec2& start_point, const Vec2& start_velocity,
                               const Vec2& goal, PolynomialTrajectory* trajectory,
                               double* cost, std::int64_t* cell_expansions) const {
  if (free_centres_.empty()) return false;
  *trajectory = PolynomialTrajectory();
  *cost = 0.0;
  Vec2 start = start_point;
  const double v_inf = start_velocity.lpNorm<Eigen::Infinity>();
  if (v_inf > 0.0) {
    // Brake first: u = -v0 a_max / |v0|_inf until rest, a straight line of |v0| T / 2.
    const Vec2 u = -start_velocity * (robot_.a_max / v_inf);
    const double T = v_inf / robot_.a_max;
    const TrajectorySegment brake = TrajectorySegment::ConstantInput(start, start_velocity, u, T);
    if (!IsSegmentFree(brake, start_velocity.norm())) return false;
    trajectory->Append(brake);
    *cost += (u.squaredNorm() + options_.rho) * T;
    start = brake.Position(T);
  }
  const double res = free_centres_.resolution();
  auto rest_to_rest = [&](const Vec2& a, const Vec2& b) {
    // p(s) = a + (b - a)(3s^2 - 2s^3): peak speed 1.5 L / T, peak input 6 L / T^2 (per axis
    // at most the norm).
    const double length = (b - a).norm();
    const double T = std::max({1.5 * length / robot_.v_max,
                               std::sqrt(6.0 * length / robot_.a_max), options_.min_shot_duration});
    return BoundaryValueCubic(a, Vec2::Zero(), b, Vec2::Zero(), T);
  };
  auto straight_free = [&](const Vec2& a, const Vec2& b) {
    if ((b - a).norm() == 0.0) return true;
    const TrajectorySegment s = rest_to_rest(a, b);
    return IsSegmentFree(s, 1.5 * (b - a).norm() / s.duration);
  };
  // A free cell centre joined to p by a free straight segment, nearest first, among the
  // corners of p's bilinear cell (one of them is free by the search's rule) and p's cell.
  auto anchor = [&](const Vec2& p, Vec2* centre) {
    const int bx = static_cast<int>(std::floor((p.x() - free_centres_.origin().x()) / res - 0.5));
    const int by = static_cast<int>(std::floor((p.y() - free_centres_.origin().y()) / res - 0.5));
    std::vector<std::pair<double, Vec2>> candidates;
    for (int dy = -1; dy <= 2; ++dy) {
      for (int dx = -1; dx <= 2; ++dx) {
        const int x = bx + dx, y = by + dy;
        if (free_centres_.IsBlocked(x, y)) continue;
        const Vec2 c = free_centres_.CellToWorld(x, y);
        candidates.push_back({(c - p).norm(), c});
      }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [d, c] : candidates) {
      if (straight_free(p, c)) {
        *centre = c;
        return true;
      }
    }
    return false;
  };
  Vec2 a, b;
  if (!anchor(start, &a) || !anchor(goal, &b)) return false;
  // A* over the free centres, ranked also by the goal's coarse distance field: the coarse
  // cells' octile distance less two coarse diagonals and |b - goal|, which (up to the coarse
  // cells' rounding) bounds the octile length of a path over the centres from below. On large
  // maps with long detours it expands a band along the route instead of everything closer.
  GridSearchOptions search;
  search.heuristic_weight = options_.fallback_heuristic_weight;
  search.same_grid = grid_search_used_;
  if (options_.obstacle_heuristic) {
    const double slack =
        (b - goal).norm() + 2.0 * std::sqrt(2.0) * options_.obstacle_heuristic_resolution;
    search.lower_bound = [this, slack, res](int ix, int iy) {
      const double d = CoarseGoalDistance(free_centres_.CellToWorld(ix, iy));
      return std::isfinite(d) ? std::max(0.0, (d - slack) / res) : 0.0;
    };
  }
  const GridPathResult cells = grid_search_.Find(free_centres_, a, b, Budget(), search);
  grid_search_used_ = true;
  *cell_expansions = cells.expansions;
  if (!cells.ok()) return false;
  std::vector<Vec2> route = {start};
  for (const Vec2i& c : cells.cells) route.push_back(free_centres_.CellToWorld(c.x(), c.y()));
  route.push_back(goal);
  // String pulling: from each anchor, the furthest route point found by galloping (1, 2, 4,
  // ... points ahead) and bisection whose straight rest-to-rest move is free.
  std::vector<Vec2> corners = {route.front()};
  std::size_t i = 0;
  const std::size_t last = route.size() - 1;
  while (i < last) {
    std::size_t good = i, bad = last + 1;
    for (std::size_t step = 1; i + step <= last; step *= 2) {
      if (!straight_free(route[i], route[i + step])) {
        bad = i + step;
        break;
      }
      good = i + step;
    }
    if (bad == last + 1 && good < last) {
      if (straight_free(route[i], route[last])) {
        good = last;
      } else {
        bad = last;
      }
    }
    while (bad - good > 1) {
      const std::size_t mid = good + (bad - good) / 2;
      if (straight_free(route[i], route[mid])) {
        good = mid;
      } else {
        bad = mid;
      }
    }
    if (good == i) return false;  // not expected: neighbouring centres on the cell graph
    corners.push_back(route[good]);
    i = good;
  }
  for (std::size_t k = 1; k < corners.size(); ++k) {
    if ((corners[k] - corners[k - 1]).norm() == 0.0) continue;
    const TrajectorySegment s = rest_to_rest(corners[k - 1], corners[k]);
    const Vec2 a0 = s.Acceleration(0.0), a1 = s.Acceleration(s.duration);
    const Vec2 am = s.Acceleration(0.5 * s.duration);
    *cost += s.duration / 6.0 * (a0.squaredNorm() + 4.0 * am.squaredNorm() + a1.squaredNorm()) +
             options_.rho * s.duration;
    trajectory->Append(s);
  }
  return true;
}

}  // namespace stwp
