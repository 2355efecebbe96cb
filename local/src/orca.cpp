#include "stwp/local/orca.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

constexpr double kLpEpsilon = 1e-9;

// Unit direction along the boundary line of a half-plane (the permitted side is on its left).
Vec2 LineDirection(const VelocityHalfPlane& h) { return Vec2(-h.normal.y(), h.normal.x()); }

// One-dimensional program on the boundary line of half-plane `i`, subject to half-planes
// [0, i) and the speed disc. Objective: nearest to `target`, or (maximise_direction) the
// furthest along the unit vector `target`. Returns false when the line misses the region.
bool SolveOnLine(const std::vector<VelocityHalfPlane>& h, std::size_t i, double max_speed,
                 const Vec2& target, bool maximise_direction, Vec2* x) {
  const Vec2& q = h[i].point;
  const Vec2 d = LineDirection(h[i]);
  // |q + t d|^2 <= V^2  <=>  t^2 + 2 (q.d) t + |q|^2 - V^2 <= 0.
  const double b = q.dot(d);
  const double disc = b * b - q.squaredNorm() + max_speed * max_speed;
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  double t_lo = -b - s, t_hi = -b + s;
  for (std::size_t j = 0; j < i; ++j) {
    // n_j . (q + t d - q_j) >= 0  <=>  t (n_j . d) >= n_j . (q_j - q).
    const double denom = h[j].normal.dot(d);
    const double num = h[j].normal.dot(h[j].point - q);
    if (std::abs(denom) <= kLpEpsilon) {
      if (num > kLpEpsilon) return false;  // parallel and on the forbidden side
      continue;
    }
    const double t = num / denom;
    if (denom > 0.0) {
      t_lo = std::max(t_lo, t);
    } else {
      t_hi = std::min(t_hi, t);
    }
    if (t_lo > t_hi) return false;
  }
  double t;
  if (maximise_direction) {
    t = target.dot(d) >= 0.0 ? t_hi : t_lo;
  } else {
    t = std::clamp(d.dot(target - q), t_lo, t_hi);
  }
  *x = q + t * d;
  return true;
}

// Incremental 2-D program over all of `h` (in order). Returns the number of half-planes
// processed successfully (h.size() on success); *x is the optimum over that prefix.
std::size_t IncrementalLp(const std::vector<VelocityHalfPlane>& h, double max_speed,
                          const Vec2& target, bool maximise_direction, Vec2* x) {
  if (maximise_direction) {
    *x = max_speed * target;
  } else if (target.squaredNorm() > max_speed * max_speed) {
    *x = max_speed * target.normalized();
  } else {
    *x = target;
  }
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (h[i].Margin(*x) >= -kLpEpsilon) continue;
    Vec2 candidate;
    if (!SolveOnLine(h, i, max_speed, target, maximise_direction, &candidate)) return i;
    *x = candidate;
  }
  return h.size();
}

// The 3-D program (minimise the largest violation) from half-plane `begin` on, with *x the
// optimum of the 2-D program over [0, begin). Half-planes [0, num_hard) stay hard.
double MinimiseWorstViolation(const std::vector<VelocityHalfPlane>& h, std::size_t num_hard,
                              std::size_t begin, double max_speed, Vec2* x) {
  double worst = 0.0;
  std::vector<VelocityHalfPlane> projected;
  for (std::size_t i = begin; i < h.size(); ++i) {
    if (-h[i].Margin(*x) <= worst + kLpEpsilon) continue;
    // On the optimum the violation of i equals the worst one: delta = -n_i.(x - q_i).
    // Every earlier soft j must not be violated more: (n_j - n_i).x >= n_j.q_j - n_i.q_i.
    projected.assign(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(num_hard));
    for (std::size_t j = num_hard; j < i; ++j) {
      const Vec2 m = h[j].normal - h[i].normal;
      const double c = h[j].normal.dot(h[j].point) - h[i].normal.dot(h[i].point);
      const double norm = m.norm();
      if (norm <= kLpEpsilon) continue;  // same normal: j is implied by i's violation
      VelocityHalfPlane p;
      p.normal = m / norm;
      p.point = m * (c / (norm * norm));
      projected.push_back(p);
    }
    Vec2 candidate;
    // Minimising the violation of i = maximising n_i . x. A failure here is only numerical
    // (the 3-D program is always feasible): keep the previous velocity then.
    if (IncrementalLp(projected, max_speed, h[i].normal, true, &candidate) == projected.size()) {
      *x = candidate;
    }
    worst = std::max(worst, -h[i].Margin(*x));
  }
  return worst;
}

}  // namespace

VelocityLpResult SolveVelocityLp(const std::vector<VelocityHalfPlane>& half_planes, int num_hard,
                                 const Vec2& preferred, double max_speed) {
  VelocityLpResult result;
  const std::size_t hard =
      std::min(static_cast<std::size_t>(std::max(num_hard, 0)), half_planes.size());
  Vec2 x;
  const std::size_t done = IncrementalLp(half_planes, max_speed, preferred, false, &x);
  if (done == half_planes.size()) {
    result.velocity = x;
    return result;
  }
  result.status = VelocityLpStatus::kFallback;
  result.failed_constraint = static_cast<int>(done);
  std::size_t keep_hard = hard;
  if (done < hard) {
    // The hard half-planes alone have no common velocity: soften them as well.
    keep_hard = 0;
    result.hard_softened = true;
  }
  result.max_violation = MinimiseWorstViolation(half_planes, keep_hard, done, max_speed, &x);
  result.velocity = x;
  return result;
}

bool OrcaOptions::IsValid(std::string* error) const {
  if (!(Positive(time_horizon, "OrcaOptions::time_horizon", error) &&
        Positive(time_horizon_static, "OrcaOptions::time_horizon_static", error) &&
        Positive(collision_time_step, "OrcaOptions::collision_time_step", error) &&
        Positive(neighbor_distance, "OrcaOptions::neighbor_distance", error) &&
        Positive(max_neighbors, "OrcaOptions::max_neighbors", error))) {
    return false;
  }
  if (!(responsibility > 0.0 && responsibility <= 1.0)) {
    return Fail(error, "OrcaOptions::responsibility", responsibility, "in (0, 1]");
  }
  return true;
}

VelocityHalfPlane OrcaHalfPlane(const Obstacle& self, const Obstacle& other, double time_horizon,
                                double responsibility, double collision_time_step) {
  const Vec2 p = other.position - self.position;  // relative position
  const Vec2 v = self.velocity - other.velocity;  // relative velocity
  const double r = self.radius + other.radius;    // combined radius
  const double dist_sq = p.squaredNorm();
  Vec2 u, n;  // smallest change of v onto the boundary of VO, outward normal there
  if (dist_sq > r * r) {
    // Truncated cone: apex at 0, legs tangent to disc(p, r), cut off by disc(p/tau, r/tau).
    const double inv_tau = 1.0 / time_horizon;
    const Vec2 w = v - inv_tau * p;  // from the cut-off centre to v
    const double w_dot_p = w.dot(p);
    const double w_norm_sq = w.squaredNorm();
    if (w_dot_p < 0.0 && w_dot_p * w_dot_p > r * r * w_norm_sq) {
      // Nearest boundary point on the cut-off arc (the sector facing the apex).
      const double w_norm = std::sqrt(w_norm_sq);
      n = w / w_norm;
      u = (r * inv_tau - w_norm) * n;
    } else {
      // Nearest boundary point on a leg: left leg when v lies left of p, else the right one.
      const double leg = std::sqrt(dist_sq - r * r);
      Vec2 d;
      if (Cross(p, w) > 0.0) {
        d = Vec2(p.x() * leg - p.y() * r, p.x() * r + p.y() * leg) / dist_sq;
        n = Vec2(-d.y(), d.x());
      } else {
        d = Vec2(p.x() * leg + p.y() * r, -p.x() * r + p.y() * leg) / dist_sq;
        n = Vec2(d.y(), -d.x());
      }
      u = v.dot(d) * d - v;
    }
  } else {
    // Already overlapping: leave disc(p/dt, r/dt) within one collision step.
    const double inv_dt = 1.0 / collision_time_step;
    const Vec2 w = v - inv_dt * p;
    double w_norm = w.norm();
    if (w_norm <= 1e-12) {
      // Degenerate (same position and velocity): push apart along a fixed direction.
      n = p.squaredNorm() > 0.0 ? Vec2(-p.normalized()) : Vec2(1.0, 0.0);
      w_norm = 0.0;
    } else {
      n = w / w_norm;
    }
    u = (r * inv_dt - w_norm) * n;
  }
  VelocityHalfPlane h;
  h.point = self.velocity + responsibility * u;
  h.normal = n;
  return h;
}

OrcaVelocityResult ComputeOrcaVelocity(const Obstacle& self, const Vec2& preferred,
                                       double max_speed, const std::vector<Obstacle>& neighbors,
                                       const std::vector<Obstacle>& static_obstacles,
                                       const OrcaOptions& options) {
  std::vector<VelocityHalfPlane> planes;
  planes.reserve(static_obstacles.size() + neighbors.size());
  for (const Obstacle& o : static_obstacles) {
    if ((o.position - self.position).norm() - o.radius - self.radius >
        max_speed * options.time_horizon_static) {
      continue;  // unreachable within the horizon: its half-plane cannot bind
    }
    planes.push_back(
        OrcaHalfPlane(self, o, options.time_horizon_static, 1.0, options.collision_time_step));
  }
  const int num_static = static_cast<int>(planes.size());
  // Nearest neighbours first (ties broken by index, so the order is deterministic).
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(neighbors.size());
  const double range_sq = options.neighbor_distance * options.neighbor_distance;
  for (std::size_t i = 0; i < neighbors.size(); ++i) {
    const double d2 = (neighbors[i].position - self.position).squaredNorm();
    if (d2 <= range_sq) order.emplace_back(d2, i);
  }
  std::sort(order.begin(), order.end());
  if (static_cast<int>(order.size()) > options.max_neighbors) {
    order.resize(static_cast<std::size_t>(options.max_neighbors));
  }
  for (const auto& [d2, i] : order) {
    (void)d2;
    const Obstacle& o = neighbors[i];
    planes.push_back(OrcaHalfPlane(self, o, options.time_horizon,
                                   o.reactive ? options.responsibility : 1.0,
                                   options.collision_time_step));
  }
  OrcaVelocityResult result;
  result.num_static_constraints = num_static;
  result.num_agent_constraints = static_cast<int>(planes.size()) - num_static;
  result.lp = SolveVelocityLp(planes, num_static, preferred, max_speed);
  return result;
}

std::vector<Obstacle> WallDiscsNear(const OccupancyGrid& grid, const Vec2& center, double range,
                                    int sectors) {
  std::vector<Obstacle> out;
  if (grid.empty() || sectors <= 0 || !(range > 0.0)) return out;
  constexpr double kTwoPi = 6.28318530717958647692;
  const double res = grid.resolution();
  std::vector<double> best(static_cast<std::size_t>(sectors),
                           std::numeric_limits<double>::infinity());
  std::vector<Vec2> best_point(static_cast<std::size_t>(sectors), Vec2::Zero());
  // Cell (ix, iy) covers origin + res * [ix, ix + 1) x [iy, iy + 1) (occupancy_grid.hpp).
  const Vec2& origin = grid.origin();
  const auto cell_of = [&](double w, double o) {
    return static_cast<int>(std::floor((w - o) / res));
  };
  const int x0 = std::max(cell_of(center.x() - range, origin.x()), 0);
  const int x1 = std::min(cell_of(center.x() + range, origin.x()), grid.width() - 1);
  const int y0 = std::max(cell_of(center.y() - range, origin.y()), 0);
  const int y1 = std::min(cell_of(center.y() + range, origin.y()), grid.height() - 1);
  const double range_sq = range * range;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (grid.at(ix, iy) == Cell::kFree) continue;
      const Vec2 c = origin + res * Vec2(ix + 0.5, iy + 0.5);
      const Vec2 d = c - center;
      const double d2 = d.squaredNorm();
      if (d2 > range_sq) continue;
      double a = std::atan2(d.y(), d.x());
      if (a < 0.0) a += kTwoPi;
      int s = static_cast<int>(a / kTwoPi * sectors);
      s = std::clamp(s, 0, sectors - 1);
      if (d2 < best[static_cast<std::size_t>(s)]) {
        best[static_cast<std::size_t>(s)] = d2;
        best_point[static_cast<std::size_t>(s)] = c;
      }
    }
  }
  for (int s = 0; s < sectors; ++s) {
    if (!std::isfinite(best[static_cast<std::size_t>(s)])) continue;
    Obstacle o;
    o.position = best_point[static_cast<std::size_t>(s)];
    o.radius = 0.5 * std::sqrt(2.0) * res;
    o.reactive = false;
    out.push_back(o);
  }
  return out;
}

Vec2 RotateClockwise(const Vec2& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Vec2(c * v.x() + s * v.y(), -s * v.x() + c * v.y());
}

std::vector<Vec2> OrcaCrowdVelocities(const std::vector<CrowdAgent>& agents,
                                      const std::vector<Obstacle>& external,
                                      const OccupancyGrid* map, const OrcaCrowdOptions& options,
                                      double dt) {
  const std::size_t n = agents.size();
  std::vector<Vec2> next(n);
  std::vector<Obstacle> others;
  std::vector<Obstacle> walls;
  for (std::size_t i = 0; i < n; ++i) {
    const CrowdAgent& a = agents[i];
    others.clear();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      others.push_back(agents[j].disc);
      others.back().reactive = true;  // crowd members share the avoidance
    }
    for (const Obstacle& e : external) {
      others.push_back(e);
      others.back().reactive = false;  // the crowd takes it all
    }
    Vec2 preferred = Vec2::Zero();
    const Vec2 to_goal = a.goal - a.disc.position;
    const double dist = to_goal.norm();
    if (dist > options.goal_tolerance) {
      preferred = RotateClockwise(to_goal / dist * std::min(a.preferred_speed, dist / dt),
                                  options.symmetry_breaking_angle);
    }
    walls.clear();
    if (map != nullptr) {
      walls = WallDiscsNear(*map, a.disc.position,
                            a.max_speed * options.orca.time_horizon_static + a.disc.radius, 32);
    }
    next[i] = ComputeOrcaVelocity(a.disc, preferred, a.max_speed, others, walls, options.orca)
                  .lp.velocity;
  }
  return next;
}

void StepOrcaCrowd(std::vector<CrowdAgent>* agents, const std::vector<Obstacle>& external,
                   const OccupancyGrid* map, const OrcaCrowdOptions& options, double dt) {
  const std::vector<Vec2> next = OrcaCrowdVelocities(*agents, external, map, options, dt);
  for (std::size_t i = 0; i < agents->size(); ++i) {
    Obstacle& a = (*agents)[i].disc;
    a.velocity = next[i];
    a.position += dt * a.velocity;
  }
}

bool OrcaPlannerOptions::IsValid(std::string* error) const {
  if (!NestedValid(orca, "OrcaPlannerOptions", "orca", error)) return false;
  return Positive(wall_range, "OrcaPlannerOptions::wall_range", error) &&
         Positive(wall_sectors, "OrcaPlannerOptions::wall_sectors", error) &&
         Positive(heading_gain, "OrcaPlannerOptions::heading_gain", error) &&
         Positive(goal_slowdown_distance, "OrcaPlannerOptions::goal_slowdown_distance", error) &&
         NonNegative(radius_margin, "OrcaPlannerOptions::radius_margin", error);
}

OrcaPlanner::OrcaPlanner(OrcaPlannerOptions options) : options_(std::move(options)) {
  ValidateOrThrow(options_, "<options>", "OrcaPlannerOptions");
}

VelocityCommand HolonomicToDifferential(const Vec2& desired, double yaw, double v_max,
                                        double omega_max, double heading_gain) {
  VelocityCommand cmd;
  cmd.velocity = desired;
  const double speed = desired.norm();
  if (speed < 1e-6) return cmd;
  const double error = WrapAngle(std::atan2(desired.y(), desired.x()) - yaw);
  cmd.omega = std::clamp(heading_gain * error, -omega_max, omega_max);
  cmd.v = std::clamp(speed * std::cos(error), 0.0, v_max);
  return cmd;
}

VelocityCommand OrcaPlanner::Act(const LocalObservation& obs) {
  const RobotParams& robot = obs.params;
  const Vec2 to_goal = obs.subgoal - obs.robot.position;
  const double dist = to_goal.norm();
  Vec2 preferred = Vec2::Zero();
  if (dist > 1e-6) {
    double speed = robot.v_max;
    if (obs.subgoal_is_goal || obs.subgoal_hold)
      speed *= std::min(1.0, dist / options_.goal_slowdown_distance);
    preferred = RotateClockwise(to_goal / dist * speed, options_.symmetry_breaking_angle);
  }
  std::vector<Obstacle> neighbors = obs.obstacles;
  for (Obstacle& o : neighbors) o.reactive = options_.obstacles_reactive;
  std::vector<Obstacle> walls;
  if (obs.map != nullptr) {
    walls =
        WallDiscsNear(obs.map->raw, obs.robot.position, options_.wall_range, options_.wall_sectors);
  }
  Obstacle self;
  self.position = obs.robot.position;
  self.velocity = obs.robot.velocity;
  self.radius = robot.radius + options_.radius_margin;
  last_ = ComputeOrcaVelocity(self, preferred, robot.v_max, neighbors, walls, options_.orca);
  const Vec2 desired = last_.lp.velocity;
  if (robot.holonomic) {
    VelocityCommand cmd;
    cmd.velocity = desired;
    cmd.v = desired.norm();
    return cmd;
  }
  return HolonomicToDifferential(desired, obs.robot.yaw, robot.v_max, robot.omega_max,
                                 options_.heading_gain);
}

}  // namespace stwp
