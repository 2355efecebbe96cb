// State-time A* over the timed Delaunay triangle graph (docs/frontend.md#state-time-a).
#include "stwp/frontend/state_time_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <sstream>
#include <unordered_set>

#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Node {
  Vec2 p = Vec2::Zero();
  double yaw = 0.0;
  Vec2 heading = Vec2(1.0, 0.0);  ///< (cos yaw, sin yaw)
  double t = 0.0;
  int slice = 0;
  double g = 0.0;
  double h = 0.0;
  int parent = -1;
  // The action that led here from the parent.
  double omega = 0.0;
  double turn = 0.0;
  double v = 0.0;
  double drive = 0.0;
  bool shortened = false;
  // Search bookkeeping.
  int hint = -1;            ///< graph vertex near p, a locate hint
  double ttc_still = kInf;  ///< time to collision standing still from t
};

/// A child whose drive has not been checked yet.
struct Candidate {
  Vec2 q = Vec2::Zero();      ///< planned end point
  Vec2 dir = Vec2(1.0, 0.0);  ///< unit drive direction (heading after the turn)
  double yaw = 0.0;           ///< heading after the turn
  double omega = 0.0, turn = 0.0, v = 0.0, drive = 0.0;
  double f = 0.0;  ///< optimistic: g + h without the time-to-avoid term
  int parent = -1;
};

/// The unchecked children of one expansion, sorted by f; the open list holds only a cursor
/// to the cheapest one not taken yet (partial expansion), which keeps the heap small.
struct Batch {
  int next = 0, end = 0;
};

/// An obstacle as the collision checks see it.
struct MovingDisc {
  Vec2 p, v;
  double clearance;  ///< required centre distance (SAFE_DIST, or less in escape mode)
};

struct OpenEntry {
  double f;
  std::int64_t order;
  int index;  ///< into nodes_ or batches_
  bool batch;
  bool operator>(const OpenEntry& o) const { return f != o.f ? f > o.f : order > o.order; }
};

/// Time of the first contact of a disc pair at p_rel moving at v_rel with `dist`, from now.
double FirstContact(const Vec2& r, const Vec2& w, double dist) {
  const double c = r.squaredNorm() - dist * dist;
  if (c < 0.0) return 0.0;
  const double b = r.dot(w);
  if (b >= 0.0) return kInf;  // not approaching
  const double a = w.squaredNorm();
  const double disc = b * b - a * c;
  if (disc <= 0.0) return kInf;       // passes by farther than dist
  return c / (-b + std::sqrt(disc));  // the smaller root, cancellation-free
}

/// atan2 for y >= 0 to ~1e-5 rad: only the heuristic uses it.
double FastAtan2NonNegative(double y, double x) {
  if (y == 0.0 && x >= 0.0) return 0.0;
  const double ax = std::abs(x);
  const bool swap = y > ax;
  const double z = swap ? ax / y : y / ax;
  const double z2 = z * z;
  double a =
      z * (0.99997726 +
           z2 * (-0.33262347 +
                 z2 * (0.19354346 + z2 * (-0.11643287 + z2 * (0.05265332 + z2 * -0.01172120)))));
  if (swap) a = 1.5707963267948966 - a;
  return x < 0.0 ? 3.141592653589793 - a : a;
}

std::uint64_t CellKey(const Vec2& p, double t, double xy_res, double t_res) {
  const auto ix = static_cast<std::int64_t>(std::floor(p.x() / xy_res));
  const auto iy = static_cast<std::int64_t>(std::floor(p.y() / xy_res));
  const auto it = static_cast<std::int64_t>(std::floor(t / t_res));
  std::uint64_t k = static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ULL;
  k ^= static_cast<std::uint64_t>(iy) + 0x7F4A7C159E3779B9ULL + (k << 6) + (k >> 2);
  k ^= static_cast<std::uint64_t>(it) * 0xC2B2AE3D27D4EB4FULL + (k << 6) + (k >> 2);
  return k;
}

// The search. Collision checks are lazy: an expansion turns every sample into candidate
// children after checking only the turn (against the parent's standing-still TTC); a
// candidate's drive is checked against the obstacles and the walls, and shortened if needed,
// when it first comes off the open list. With the greedy heuristic most candidates never
// do, which is where the time would go otherwise. The order in which nodes are expanded is
// the same as with eager checks up to the time-to-avoid term, which only a checked node has.
class Search {
 public:
  Search(const StateTimeAStarOptions& options, const RobotParams& robot,
         const TimedDelaunayGraph& graph, const std::vector<Obstacle>& obstacles,
         const StaticMap* map)
      : opt_(options), robot_(robot), graph_(graph), map_(map), target_(graph.target()) {
    discs_.reserve(obstacles.size());
    for (const Obstacle& o : obstacles) {
      discs_.push_back({o.position, o.velocity, robot.radius + o.radius + options.safety_margin});
    }
    edge_min_length_ = robot.radius + options.edge_obstacle_radius + options.safety_margin;
    if (map_ != nullptr && !map_->esdf.empty()) {
      wall_required_ = robot.radius + options.wall_clearance;
    } else {
      map_ = nullptr;
    }
  }

  FrontendResult Run(const RobotState& robot, const Budget& budget);

 private:
  // Minimum time to collision over all obstacles for a robot at p from time t moving at u.
  double MinContact(const Vec2& p, double t, const Vec2& u) const {
    double best = kInf;
    for (const MovingDisc& d : discs_) {
      const Vec2 r = p - (d.p + d.v * t);
      best = std::min(best, FirstContact(r, u - d.v, d.clearance));
      if (best <= 0.0) break;
    }
    return best;
  }
  // The distance along p0 -> p0 + dir * length up to which the robot disc grown by the wall
  // clearance stays clear of the walls (StaticMap::SweepClearFraction, exact); +inf when it
  // does over the whole segment, 0 when it is not clear at p0.
  double WallHit(const Vec2& p0, const Vec2& dir, double length) const {
    if (map_ == nullptr) return kInf;
    const double f = map_->SweepClearFraction(p0, p0 + dir * length, wall_required_);
    return f >= 1.0 ? kInf : std::max(0.0, f) * length;
  }
  // h = distance / v_h + |heading error| / omega_max + time-to-avoid term
  // (docs/frontend.md#state-time-a).
  double Heuristic(const Vec2& p, const Vec2& heading, double ttc_still) const {
    const Vec2 d = target_ - p;
    const double dist = d.norm();
    double h = dist / opt_.heuristic_speed;
    if (dist > opt_.goal_tolerance) {
      h += FastAtan2NonNegative(std::abs(Cross(heading, d)), heading.dot(d)) / robot_.omega_max;
    }
    if (ttc_still < opt_.t_safe) h += opt_.avoid_weight * (opt_.t_safe - ttc_still);
    return h;
  }
  std::uint64_t Key(const Vec2& p, double t) const {
    return CellKey(p, t, opt_.xy_resolution, opt_.time_resolution);
  }
  void Push(double f, int index, bool batch) { open_.push({f, order_++, index, batch}); }
  void Expand(int index, bool first);
  // Adds candidate children driving from node `from` to q, one per speed.
  void AddMoves(const Node& from, int from_index, const Vec2& q);
  void AddWait(const Node& from, int from_index, double duration);
  // Checks a candidate's drive; shortens or rejects it; a valid one becomes a node.
  void Validate(const Candidate& c);
  void AddNode(Node n);
  void CollectSamples(const Node& n, bool first);

  const StateTimeAStarOptions& opt_;
  const RobotParams& robot_;
  const TimedDelaunayGraph& graph_;
  const StaticMap* map_;
  Vec2 target_;
  std::vector<MovingDisc> discs_;
  double edge_min_length_ = 0.0;
  double wall_required_ = 0.0;

  std::vector<Node> nodes_;
  std::vector<Candidate> candidates_;
  std::vector<Batch> batches_;
  std::priority_queue<OpenEntry, std::vector<OpenEntry>, std::greater<OpenEntry>> open_;
  std::unordered_set<std::uint64_t> seen_;  ///< cells of nodes
  std::int64_t order_ = 0;
  int best_ = 0;
  double best_dist_ = kInf;
  bool pool_full_ = false;
  std::vector<GraphEdge> edges_;
  std::vector<Vec2> samples_;
  FrontendResult res_;
};

void Search::AddNode(Node n) {
  n.slice = graph_.SliceAt(n.t);
  n.heading = Vec2(std::cos(n.yaw), std::sin(n.yaw));
  n.ttc_still = MinContact(n.p, n.t, Vec2::Zero());
  n.h = Heuristic(n.p, n.heading, n.ttc_still);
  const int index = static_cast<int>(nodes_.size());
  const double dist = (n.p - target_).norm();
  if (dist < best_dist_ - 1e-12) {
    best_dist_ = dist;
    best_ = index;
  }
  nodes_.push_back(n);
  Push(n.g + n.h, index, false);
}

void Search::Validate(const Candidate& c) {
  const Node& n = nodes_[static_cast<std::size_t>(c.parent)];
  const double ts = n.t + c.turn;
  Node child;
  child.parent = c.parent;
  child.yaw = c.yaw;
  child.omega = c.omega;
  child.turn = c.turn;
  child.v = c.v;
  child.drive = c.drive;
  child.hint = n.hint;
  child.p = c.q;
  child.t = ts + c.drive;
  if (seen_.count(Key(child.p, child.t)) != 0) {
    ++res_.duplicates;
    return;
  }
  if (c.v > 0.0) {
    const double length = c.v * c.drive;
    const double wall_time = WallHit(n.p, c.dir, length) / c.v;
    const double contact = std::min(MinContact(n.p, ts, c.dir * c.v), wall_time);
    if (contact <= c.drive) {
      // Collision during the drive: shorten it to end t_safe before the contact if that
      // still leaves a useful move (the safe-sample re-computation, docs/frontend.md#state-time-a).
      if (contact < opt_.t_safe || c.v * (contact - opt_.t_safe) < opt_.min_shortened_length) {
        if (wall_time <= contact) {
          ++res_.rejected_wall;
        } else {
          ++res_.rejected_drive;
        }
        return;
      }
      child.drive = contact - opt_.t_safe;
      child.p = n.p + c.dir * (c.v * child.drive);
      child.t = ts + child.drive;
      child.shortened = true;
      ++res_.shortened;
      if (seen_.count(Key(child.p, child.t)) != 0) {
        ++res_.duplicates;
        return;
      }
    }
  }
  child.g = n.g + child.turn + child.drive;  // g is the elapsed time
  seen_.insert(Key(child.p, child.t));
  AddNode(child);
}

void Search::AddMoves(const Node& n, int from_index, const Vec2& q) {
  const Vec2 delta = q - n.p;
  const double length = delta.norm();
  if (length < opt_.xy_resolution) return;
  ++res_.samples;
  const double dyaw = std::atan2(Cross(n.heading, delta), n.heading.dot(delta));
  const double turn = std::abs(dyaw) / robot_.omega_max;
  // Turning in place: reject when an obstacle reaches the standing robot first.
  if (turn > n.ttc_still) {
    ++res_.rejected_turn;
    return;
  }
  Candidate c;
  c.q = q;
  c.dir = delta / length;
  c.yaw = WrapAngle(n.yaw + dyaw);
  c.omega = turn > 0.0 ? (dyaw > 0.0 ? robot_.omega_max : -robot_.omega_max) : 0.0;
  c.turn = turn;
  c.parent = from_index;
  const double h = Heuristic(q, c.dir, kInf);
  for (double v : opt_.drive_speeds) {
    c.v = v;
    c.drive = length / v;
    if (n.t + turn + c.drive > opt_.max_node_time) continue;
    c.f = n.g + turn + c.drive + h;
    candidates_.push_back(c);
  }
}

void Search::AddWait(const Node& n, int from_index, double duration) {
  ++res_.samples;
  if (duration > n.ttc_still) {
    ++res_.rejected_turn;
    return;
  }
  if (n.t + duration > opt_.max_node_time) return;
  Candidate c;
  c.q = n.p;
  c.dir = n.heading;
  c.yaw = n.yaw;
  c.v = 0.0;
  c.drive = duration;
  c.parent = from_index;
  c.f = n.g + duration + n.h;
  candidates_.push_back(c);
}

void Search::CollectSamples(const Node& n, bool first) {
  samples_.clear();
  const int k = first ? opt_.first_edge_samples : opt_.edge_samples;
  const Vec2 to_target = target_ - n.p;
  for (const GraphEdge& e : edges_) {
    const Vec2 ab = e.pb - e.pa;
    const double len = ab.norm();
    if (len < edge_min_length_) continue;
    // Crossing of the segment node -> target with the edge.
    const double denom = Cross(to_target, ab);
    if (std::abs(denom) > 1e-12) {
      const Vec2 ap = e.pa - n.p;
      const double s = Cross(ap, ab) / denom;         // along node -> target
      const double u = Cross(ap, to_target) / denom;  // along the edge
      if (s > 0.0 && s <= 1.0 && u > 0.0 && u < 1.0) samples_.push_back(e.pa + ab * u);
    }
    for (int j = 1; j <= k; ++j) samples_.push_back(e.pa + ab * (static_cast<double>(j) / (k + 1)));
  }
}

void Search::Expand(int index, bool first) {
  edges_.clear();
  GraphLocation loc;
  {
    Node& node = nodes_[static_cast<std::size_t>(index)];
    loc = graph_.Locate(node.slice, node.p, node.hint, &edges_);
    node.hint = loc.hint;
  }
  const Node& n = nodes_[static_cast<std::size_t>(index)];  // nodes_ does not grow here
  const int begin = static_cast<int>(candidates_.size());
  // The reference design: the target alone when it is a corner of the node's triangle or nearer
  // than the safe distance, the edge samples otherwise. We try the target from every node
  // (always_try_target), and sample the edges as well, because the direct move may turn out
  // to collide only when it is checked.
  const bool target_near = loc.target_is_corner || (target_ - n.p).norm() < edge_min_length_;
  if (opt_.always_try_target || target_near) AddMoves(n, index, target_);
  CollectSamples(n, first);
  for (const Vec2& q : samples_) AddMoves(n, index, q);
  for (double w : opt_.wait_durations) AddWait(n, index, w);
  int end = static_cast<int>(candidates_.size());
  if (end > opt_.max_nodes) {  // bounded pool: keep what fits
    end = std::max(begin, opt_.max_nodes);
    candidates_.resize(static_cast<std::size_t>(end));
    pool_full_ = true;
  }
  if (end == begin) return;
  std::stable_sort(candidates_.begin() + begin, candidates_.begin() + end,
                   [](const Candidate& a, const Candidate& b) { return a.f < b.f; });
  batches_.push_back({begin, end});
  Push(candidates_[static_cast<std::size_t>(begin)].f, static_cast<int>(batches_.size()) - 1, true);
}

FrontendResult Search::Run(const RobotState& robot, const Budget& budget) {
  res_ = FrontendResult();
  res_.target = target_;
  res_.target_clipped = graph_.target_clipped();
  res_.graph_obstacles = graph_.num_obstacles_in_graph();

  // Escape mode: an obstacle already closer than SAFE_DIST at t = 0 must not come closer
  // than its start distance minus escape_allowance; walls likewise when the start violates
  // the wall clearance. Without this every action from such a start would be rejected.
  for (MovingDisc& d : discs_) {
    const double d0 = (robot.position - d.p).norm();
    if (d0 < d.clearance) {
      d.clearance = std::max(0.0, d0 - opt_.escape_allowance);
      res_.start_in_collision = true;
    }
  }
  if (map_ != nullptr) {
    const double c0 = map_->SquareDistance(robot.position, wall_required_);
    if (c0 < wall_required_) {
      wall_required_ = std::max(0.0, c0 - opt_.escape_allowance);
      res_.start_in_collision = true;
    }
  }

  const auto expected = static_cast<std::size_t>(std::min(opt_.max_nodes, 1 << 14));
  candidates_.reserve(expected);
  nodes_.reserve(expected / 8);
  Node root;
  root.p = robot.position;
  root.yaw = WrapAngle(robot.yaw);
  root.hint = TimedDelaunayGraph::kRobotVertex;
  seen_.insert(Key(root.p, 0.0));
  best_dist_ = (root.p - target_).norm();
  AddNode(root);

  int goal = -1;
  bool timeout = false, expansion_limit = false;
  std::int64_t pops = 0;
  while (!open_.empty()) {
    // The clock is read once per expansion and every 64 checks, not on every pop.
    if ((++pops & 63) == 0 && budget.Exhausted(res_.expansions)) {
      timeout = true;
      break;
    }
    const OpenEntry top = open_.top();
    open_.pop();
    if (top.batch) {
      Batch& b = batches_[static_cast<std::size_t>(top.index)];
      const Candidate c = candidates_[static_cast<std::size_t>(b.next++)];
      if (b.next < b.end) Push(candidates_[static_cast<std::size_t>(b.next)].f, top.index, true);
      Validate(c);  // a valid candidate enters the open list with its true cost
      continue;
    }
    if ((nodes_[static_cast<std::size_t>(top.index)].p - target_).norm() <= opt_.goal_tolerance) {
      goal = top.index;
      break;
    }
    if (res_.expansions >= opt_.max_expansions) {
      expansion_limit = true;
      break;
    }
    if (budget.Exhausted(res_.expansions)) {
      timeout = true;
      break;
    }
    Expand(top.index, res_.expansions == 0);
    ++res_.expansions;
    if (pool_full_) break;
  }
  res_.candidates = static_cast<int>(candidates_.size());
  res_.nodes = static_cast<int>(nodes_.size());

  const int last = goal >= 0 ? goal : best_;
  if (goal >= 0) {
    res_.status = FrontendStatus::kReached;
    res_.message = "reached the target";
  } else if (timeout) {
    res_.status = FrontendStatus::kTimeout;
    res_.message = "budget exhausted; path to the node nearest the target";
  } else if (last == 0) {
    res_.status = FrontendStatus::kNoPath;
    res_.message = "no safe action leaves the start";
  } else {
    res_.status = FrontendStatus::kApproximate;
    res_.message = pool_full_ ? "node pool exhausted; path to the node nearest the target"
                   : expansion_limit
                       ? "expansion limit reached; path to the node nearest the target"
                       : "search space exhausted; path to the node nearest the target";
  }
  if (res_.start_in_collision)
    res_.message += " (start closer than the safe distance: escape mode)";

  // Actions from the root to the last node.
  std::vector<int> chain;
  for (int i = last; i > 0; i = nodes_[static_cast<std::size_t>(i)].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  for (int i : chain) {
    const Node& c = nodes_[static_cast<std::size_t>(i)];
    const Node& p = nodes_[static_cast<std::size_t>(c.parent)];
    FrontendAction a;
    a.start = p.p;
    a.start_yaw = p.yaw;
    a.start_time = p.t;
    a.omega = c.omega;
    a.turn_duration = c.turn;
    a.v = c.v;
    a.drive_duration = c.drive;
    a.end = c.p;
    a.end_yaw = c.yaw;
    a.shortened = c.shortened;
    res_.actions.push_back(a);
  }
  // Timed path: every output_dt, plus the end point.
  const Node& end = nodes_[static_cast<std::size_t>(last)];
  const double t_end = end.t;
  std::size_t ai = 0;
  auto position_at = [&](double t) {
    while (ai < res_.actions.size() && res_.actions[ai].end_time() < t) ++ai;
    if (ai >= res_.actions.size()) return end.p;
    const FrontendAction& a = res_.actions[ai];
    const double moving = t - a.start_time - a.turn_duration;
    if (moving <= 0.0 || a.v == 0.0) return a.start;
    const Vec2 dir = (a.end - a.start).normalized();
    return Vec2(a.start + dir * (a.v * std::min(moving, a.drive_duration)));
  };
  const int steps = static_cast<int>(std::floor(t_end / opt_.output_dt + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * opt_.output_dt;
    res_.path.push_back({position_at(t), t});
  }
  if (res_.path.back().t < t_end - 1e-9) res_.path.push_back({end.p, t_end});
  res_.path.back().p = end.p;  // exact end
  res_.path_duration = res_.path.back().t;
  res_.distance_to_target = (end.p - target_).norm();
  return res_;
}

}  // namespace

// ---------------------------------------------------------------------------------------

bool StateTimeAStarOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "StateTimeAStarOptions::");
  if (drive_speeds.empty()) return fail("drive_speeds.size()", 0, ">= 1");
  for (std::size_t i = 0; i < drive_speeds.size(); ++i) {
    if (!IsPositive(drive_speeds[i])) {
      return fail("drive_speeds[" + std::to_string(i) + "]", drive_speeds[i], "> 0");
    }
  }
  for (std::size_t i = 0; i < wait_durations.size(); ++i) {
    if (!IsPositive(wait_durations[i])) {
      return fail("wait_durations[" + std::to_string(i) + "]", wait_durations[i], "> 0");
    }
  }
  if (!IsNonNegative(safety_margin)) return fail("safety_margin", safety_margin, ">= 0");
  if (!IsNonNegative(edge_obstacle_radius)) {
    return fail("edge_obstacle_radius", edge_obstacle_radius, ">= 0");
  }
  if (edge_samples < 1) return fail("edge_samples", edge_samples, ">= 1");
  if (first_edge_samples < 1) return fail("first_edge_samples", first_edge_samples, ">= 1");
  if (edge_samples > 1000) return fail("edge_samples", edge_samples, "<= 1000");
  if (first_edge_samples > 1000) return fail("first_edge_samples", first_edge_samples, "<= 1000");
  if (!IsPositive(t_safe)) return fail("t_safe", t_safe, "> 0");
  if (!IsPositive(min_shortened_length)) {
    return fail("min_shortened_length", min_shortened_length, "> 0");
  }
  if (!IsPositive(heuristic_speed)) return fail("heuristic_speed", heuristic_speed, "> 0");
  if (!IsNonNegative(avoid_weight)) return fail("avoid_weight", avoid_weight, ">= 0");
  if (!IsPositive(xy_resolution)) return fail("xy_resolution", xy_resolution, "> 0");
  if (!IsPositive(time_resolution)) return fail("time_resolution", time_resolution, "> 0");
  if (!IsPositive(goal_tolerance)) return fail("goal_tolerance", goal_tolerance, "> 0");
  if (!IsPositive(max_node_time)) return fail("max_node_time", max_node_time, "> 0");
  if (max_nodes < 2) return fail("max_nodes", max_nodes, ">= 2");
  if (max_expansions < 1) return fail("max_expansions", max_expansions, ">= 1");
  if (!std::isfinite(wall_clearance)) return fail("wall_clearance", wall_clearance, "finite");
  if (!IsNonNegative(escape_allowance)) return fail("escape_allowance", escape_allowance, ">= 0");
  if (!IsPositive(output_dt)) return fail("output_dt", output_dt, "> 0");
  return true;
}

bool FrontendResult::ok() const {
  return (status == FrontendStatus::kReached || status == FrontendStatus::kApproximate ||
          status == FrontendStatus::kTimeout) &&
         path.size() >= 2;
}

Vec2 FrontendResult::PositionAt(double t) const {
  if (actions.empty()) return path.empty() ? Vec2::Zero() : path.front().p;
  if (t <= actions.front().start_time) return actions.front().start;
  for (const FrontendAction& a : actions) {
    if (t > a.end_time()) continue;
    const double moving = t - a.start_time - a.turn_duration;
    if (moving <= 0.0 || a.v == 0.0) return a.start;
    if (moving >= a.drive_duration) return a.end;
    return a.start + (a.end - a.start).normalized() * (a.v * moving);
  }
  return actions.back().end;
}

std::string FrontendResult::BriefReport() const {
  std::ostringstream os;
  os << ToString(status) << ": " << message << "; expansions " << expansions << ", nodes " << nodes
     << " of " << candidates << " candidates, samples " << samples << " (turn-rejected "
     << rejected_turn << ", drive-rejected " << rejected_drive << ", wall-rejected "
     << rejected_wall << ", shortened " << shortened << ", duplicates " << duplicates << "), "
     << graph_obstacles << " obstacles in graph, path " << path.size() << " points / "
     << path_duration << " s, " << distance_to_target << " m short of target; graph "
     << graph_time_s * 1e3 << " ms, search " << search_time_s * 1e3 << " ms, total "
     << total_time_s * 1e3 << " ms";
  return os.str();
}

double TimeToCollision(const Vec2& p_rel, const Vec2& v_rel, double safe_dist) {
  return FirstContact(p_rel, v_rel, safe_dist);
}

StateTimeAStar::StateTimeAStar(const StateTimeAStarOptions& options, const RobotParams& robot)
    : options_(options), robot_(robot) {}

FrontendResult StateTimeAStar::Search(const TimedDelaunayGraph& graph, const RobotState& robot,
                                      const std::vector<Obstacle>& obstacles, const StaticMap* map,
                                      const Budget& budget) const {
  Stopwatch watch;
  FrontendResult bad;
  std::string error;
  if (!options_.IsValid(&error) || !robot_.IsValid(&error)) {
    bad.status = FrontendStatus::kInvalidInput;
    bad.message = error;
    return bad;
  }
  for (double v : options_.drive_speeds) {
    if (v > robot_.v_max) {
      bad.status = FrontendStatus::kInvalidInput;
      Fail(&bad.message, "StateTimeAStarOptions::drive_speeds entry", v,
           "<= RobotParams::v_max = " + FormatNumber(robot_.v_max));
      return bad;
    }
  }
  if (!graph.built()) {
    bad.status = FrontendStatus::kInvalidInput;
    bad.message = "the graph has not been built";
    return bad;
  }
  if (!robot.position.allFinite() || !std::isfinite(robot.yaw)) {
    bad.status = FrontendStatus::kInvalidStart;
    bad.message = "robot pose is not finite";
    return bad;
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if (!o.position.allFinite() || !o.velocity.allFinite() || !std::isfinite(o.radius) ||
        o.radius < 0.0) {
      bad.status = FrontendStatus::kInvalidInput;
      bad.message = "obstacles[" + std::to_string(i) + "] has a non-finite or negative field";
      return bad;
    }
  }
  if (map != nullptr && !map->esdf.empty() && !map->raw.empty() &&
      !map->raw.InBoundsWorld(robot.position)) {
    bad.status = FrontendStatus::kInvalidStart;
    bad.message = "robot position outside the static map";
    return bad;
  }
  stwp::Search search(options_, robot_, graph, obstacles, map);
  FrontendResult res = search.Run(robot, budget);
  res.search_time_s = watch.Seconds();
  res.total_time_s = res.search_time_s;
  return res;
}

}  // namespace stwp
