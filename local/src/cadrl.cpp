#include "stwp/local/cadrl.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <utility>

#include "stwp/core/grid_path.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/validation.hpp"

#ifndef STWP_SOURCE_DATA_DIR
#define STWP_SOURCE_DATA_DIR "."
#endif
#ifndef STWP_INSTALL_DATA_DIR
#define STWP_INSTALL_DATA_DIR "/usr/local/share/stwp"
#endif

namespace stwp {

namespace {

constexpr double kStraightOmega = 1e-9;
constexpr double kDummyDistance = 6.0;
constexpr double kTwoPi = 6.28318530717958647692;

/// Angle of the goal-aligned frame's x axis (the heading when already on the goal).
double GoalFrameAngle(const CadrlSelf& self) {
  const Vec2 to_goal = self.goal - self.position;
  return to_goal.norm() > 1e-9 ? std::atan2(to_goal.y(), to_goal.x()) : self.yaw;
}

}  // namespace

int CadrlFeatureCount(std::uint32_t feature_set) {
  if (feature_set == kCadrlFeatureSet) return kCadrlFeatures;
  if (feature_set == kCadrlWallFeatureSet) return kCadrlFeatures + kCadrlWallRays;
  return 0;
}

void CadrlSenseWalls(const StaticMap& map, CadrlSelf* self) {
  if (map.raw.empty() || !self->position.allFinite()) return;
  const double phi = GoalFrameAngle(*self);
  for (int k = 0; k < kCadrlWallRays; ++k) {
    const double a = phi + kTwoPi * k / kCadrlWallRays;
    // The distance to the first blocked square (or the map's edge) along the ray: the clear
    // prefix of the disc sweep of radius 0.
    const Vec2 end = self->position + kCadrlWallRange * Vec2(std::cos(a), std::sin(a));
    self->wall_range[static_cast<std::size_t>(k)] =
        kCadrlWallRange * std::max(0.0, map.SweepClearFraction(self->position, end, 0.0));
  }
}

template <typename Scalar>
void CadrlJointState(const CadrlSelf& self, const Obstacle& other, Scalar* out,
                     std::uint32_t feature_set) {
  const Vec2 to_goal = self.goal - self.position;
  const double dg = to_goal.norm();
  // Goal-aligned frame: x toward the goal (the heading when already on the goal).
  const double phi = GoalFrameAngle(self);
  const double c = std::cos(phi), s = std::sin(phi);
  const auto rotate = [c, s](const Vec2& v) {
    return Vec2(c * v.x() + s * v.y(), -s * v.x() + c * v.y());
  };
  const Vec2 v = rotate(self.velocity);
  const Vec2 rel = rotate(other.position - self.position);
  const Vec2 ov = rotate(other.velocity);
  const double heading = self.yaw - phi;
  out[0] = static_cast<Scalar>(std::min(dg, kCadrlMaxGoalDistanceFeature));
  out[1] = static_cast<Scalar>(self.v_pref);
  out[2] = static_cast<Scalar>(v.x());
  out[3] = static_cast<Scalar>(v.y());
  out[4] = static_cast<Scalar>(self.radius);
  out[5] = static_cast<Scalar>(std::cos(heading));
  out[6] = static_cast<Scalar>(std::sin(heading));
  out[7] = static_cast<Scalar>(rel.x());
  out[8] = static_cast<Scalar>(rel.y());
  out[9] = static_cast<Scalar>(ov.x());
  out[10] = static_cast<Scalar>(ov.y());
  out[11] = static_cast<Scalar>(other.radius);
  out[12] = static_cast<Scalar>(self.radius + other.radius);
  out[13] = static_cast<Scalar>(rel.norm());
  if (feature_set == kCadrlWallFeatureSet) {
    for (int k = 0; k < kCadrlWallRays; ++k)
      out[kCadrlFeatures + k] = static_cast<Scalar>(self.wall_range[static_cast<std::size_t>(k)]);
  }
}

template void CadrlJointState<float>(const CadrlSelf&, const Obstacle&, float*, std::uint32_t);
template void CadrlJointState<double>(const CadrlSelf&, const Obstacle&, double*, std::uint32_t);

Obstacle CadrlDummyAgent(const CadrlSelf& self) {
  const Vec2 to_goal = self.goal - self.position;
  const double dg = to_goal.norm();
  const Vec2 dir = dg > 1e-9 ? Vec2(to_goal / dg) : Vec2(std::cos(self.yaw), std::sin(self.yaw));
  Obstacle o;
  o.position = self.position - kDummyDistance * dir;
  o.velocity = Vec2::Zero();
  o.radius = 0.3;
  return o;
}

UnicycleState PropagateUnicycle(const UnicycleState& start, const CadrlAction& action,
                                const RobotParams& params, double duration, double step,
                                std::vector<Vec2>* samples) {
  UnicycleState s = start;
  const int steps = std::max(1, static_cast<int>(std::lround(duration / step)));
  const double v_target = std::clamp(action.v, -params.v_max, params.v_max);
  const double w_target = std::clamp(action.omega, -params.omega_max, params.omega_max);
  const double dv = params.a_max * step, dw = params.alpha_max * step;
  if (samples) samples->clear();
  // sin and cos of the last angle they were taken of: an arc step starts where the previous
  // one ended, so unless the heading wrapped they are this step's sin(th0) and cos(th0).
  double trig_angle = std::numeric_limits<double>::quiet_NaN(), trig_sin = 0.0, trig_cos = 1.0;
  for (int k = 0; k < steps; ++k) {
    const double v = s.v + std::clamp(v_target - s.v, -dv, dv);
    const double w = s.omega + std::clamp(w_target - s.omega, -dw, dw);
    const double th0 = s.yaw, th1 = th0 + w * step;
    if (std::abs(w) > kStraightOmega) {
      const double sin0 = th0 == trig_angle ? trig_sin : std::sin(th0);
      const double cos0 = th0 == trig_angle ? trig_cos : std::cos(th0);
      trig_angle = th1;
      trig_sin = std::sin(th1);
      trig_cos = std::cos(th1);
      s.position.x() += v / w * (trig_sin - sin0);
      s.position.y() -= v / w * (trig_cos - cos0);
    } else {
      const double thm = th0 + 0.5 * w * step;
      s.position += v * step * Vec2(std::cos(thm), std::sin(thm));
    }
    s.yaw = WrapAngle(th1);
    s.v = v;
    s.omega = w;
    if (samples) samples->push_back(s.position);
  }
  return s;
}

bool CadrlRewardOptions::IsValid(std::string* error) const {
  if (!(gamma > 0.0 && gamma <= 1.0))
    return Fail(error, "CadrlRewardOptions::gamma", gamma, "in (0, 1]");
  if (!std::isfinite(goal_reward))
    return Fail(error, "CadrlRewardOptions::goal_reward", goal_reward, "finite");
  if (!std::isfinite(collision_reward)) {
    return Fail(error, "CadrlRewardOptions::collision_reward", collision_reward, "finite");
  }
  if (!(std::isfinite(discomfort_distance) && discomfort_distance >= 0.0)) {
    return Fail(error, "CadrlRewardOptions::discomfort_distance", discomfort_distance, ">= 0");
  }
  if (!std::isfinite(discomfort_offset) || !std::isfinite(discomfort_slope)) {
    return Fail(error, "CadrlRewardOptions::discomfort_offset", discomfort_offset, "finite");
  }
  if (!(std::isfinite(collision_margin) && collision_margin >= 0.0)) {
    return Fail(error, "CadrlRewardOptions::collision_margin", collision_margin, ">= 0");
  }
  return true;
}

double CadrlReward(double gap, bool reached_goal, const CadrlRewardOptions& o) {
  if (gap < 0.0) return o.collision_reward;
  if (reached_goal) return o.goal_reward;
  if (gap < o.discomfort_distance) return o.discomfort_offset + o.discomfort_slope * gap;
  return 0.0;
}

double CadrlDiscount(double seconds, double v_pref, const CadrlRewardOptions& o) {
  return std::pow(o.gamma, seconds * v_pref);
}

double CadrlFreeSpaceValue(const CadrlSelf& self, double goal_tolerance,
                           const CadrlRewardOptions& reward) {
  const Vec2 to_goal = self.goal - self.position;
  const double dg = to_goal.norm();
  const double d = dg - goal_tolerance;
  if (d <= 0.0) return reward.goal_reward;
  const double heading = std::atan2(to_goal.y(), to_goal.x());
  const double error = std::abs(WrapAngle(self.yaw - heading));
  const double v_along = std::max(0.0, self.velocity.dot(to_goal / dg));
  const double t = error / self.omega_max + d / self.v_pref +
                   (self.v_pref - std::min(v_along, self.v_pref)) / (2.0 * self.a_max);
  return reward.goal_reward * CadrlDiscount(t, self.v_pref, reward);
}

bool CadrlOptions::IsValid(std::string* error) const {
  if (!IsPositive(lookahead_time)) {
    return Fail(error, "CadrlOptions::lookahead_time", lookahead_time, "finite and > 0");
  }
  if (!IsPositive(propagation_step) || propagation_step > lookahead_time) {
    return Fail(error, "CadrlOptions::propagation_step", propagation_step,
                "in (0, lookahead_time]");
  }
  if (speed_fractions.empty()) return Fail(error, "CadrlOptions::speed_fractions.size", 0, ">= 1");
  for (double f : speed_fractions) {
    if (!(f >= 0.0 && f <= 1.0))
      return Fail(error, "CadrlOptions::speed_fractions[]", f, "in [0, 1]");
  }
  if (omega_fractions.empty()) return Fail(error, "CadrlOptions::omega_fractions.size", 0, ">= 1");
  for (double f : omega_fractions) {
    if (!(std::isfinite(f) && std::abs(f) <= 1.0)) {
      return Fail(error, "CadrlOptions::omega_fractions[]", f, "in [-1, 1]");
    }
  }
  if (!NestedValid(reward, "CadrlOptions", "reward", error)) return false;
  if (!IsPositive(goal_tolerance)) {
    return Fail(error, "CadrlOptions::goal_tolerance", goal_tolerance, "finite and > 0");
  }
  if (!(std::isfinite(lookahead_safety_margin) && lookahead_safety_margin >= 0.0)) {
    return Fail(error, "CadrlOptions::lookahead_safety_margin", lookahead_safety_margin, ">= 0");
  }
  if (max_neighbors < 1) return Fail(error, "CadrlOptions::max_neighbors", max_neighbors, ">= 1");
  if (!std::isfinite(wall_clearance)) {
    return Fail(error, "CadrlOptions::wall_clearance", wall_clearance, "finite");
  }
  if (!(std::isfinite(decision_period) && decision_period >= 0.0)) {
    return Fail(error, "CadrlOptions::decision_period", decision_period, "finite and >= 0");
  }
  if (!(std::isfinite(pass_through_distance) && pass_through_distance >= 0.0)) {
    return Fail(error, "CadrlOptions::pass_through_distance", pass_through_distance,
                "finite and >= 0");
  }
  if (!(std::isfinite(stall_time) && stall_time >= 0.0)) {
    return Fail(error, "CadrlOptions::stall_time", stall_time, "finite and >= 0");
  }
  if (!IsPositive(stall_distance)) {
    return Fail(error, "CadrlOptions::stall_distance", stall_distance, "finite and > 0");
  }
  if (!(std::isfinite(recovery_margin) && recovery_margin >= 0.0)) {
    return Fail(error, "CadrlOptions::recovery_margin", recovery_margin, "finite and >= 0");
  }
  if (!IsPositive(recovery_time)) {
    return Fail(error, "CadrlOptions::recovery_time", recovery_time, "finite and > 0");
  }
  return true;
}

CadrlPolicy::CadrlPolicy(std::shared_ptr<const ValueNetwork> network, CadrlOptions options)
    : network_(std::move(network)), options_(std::move(options)) {
  ValidateOrThrow(options_, "<options>", "CadrlOptions");
  if (!network_ || network_->empty()) {
    throw InputError("<network>", "network", "", "CADRL needs a value network");
  }
  feature_set_ = network_->feature_set();
  const int inputs = CadrlFeatureCount(feature_set_);
  if (inputs == 0 || network_->input_size() != inputs) {
    throw InputError("<network>", "sizes[0]", std::to_string(network_->input_size()),
                     "CADRL needs a network of feature set " + std::to_string(kCadrlFeatureSet) +
                         " (" + std::to_string(kCadrlFeatures) + " joint-state features) or " +
                         std::to_string(kCadrlWallFeatureSet) + " (" +
                         std::to_string(CadrlFeatureCount(kCadrlWallFeatureSet)) +
                         ", with the wall scan); this one has feature set " +
                         std::to_string(feature_set_));
  }
}

std::vector<CadrlAction> CadrlPolicy::Actions(const UnicycleState& state,
                                              const RobotParams& params) const {
  (void)state;  // the targets are absolute; the simulator ramps toward them
  std::vector<CadrlAction> actions;
  actions.reserve(options_.speed_fractions.size() * options_.omega_fractions.size());
  for (double fv : options_.speed_fractions) {
    for (double fw : options_.omega_fractions) {
      actions.push_back({fv * params.v_max, fw * params.omega_max});
    }
  }
  return actions;
}

std::vector<int> CadrlPolicy::SelectNeighbors(const CadrlSelf& self,
                                              const std::vector<Obstacle>& others) const {
  std::vector<std::pair<double, int>> order;
  order.reserve(others.size());
  for (std::size_t i = 0; i < others.size(); ++i) {
    const double gap = (others[i].position - self.position).norm() - others[i].radius;
    order.emplace_back(gap, static_cast<int>(i));
  }
  std::sort(order.begin(), order.end());
  if (static_cast<int>(order.size()) > options_.max_neighbors) {
    order.resize(static_cast<std::size_t>(options_.max_neighbors));
  }
  std::vector<int> out;
  out.reserve(order.size());
  for (const auto& [gap, i] : order) {
    (void)gap;
    out.push_back(i);
  }
  return out;
}

double CadrlPolicy::StateValue(const CadrlSelf& self, const std::vector<Obstacle>& others,
                               int* argmin) const {
  const std::vector<int> idx = SelectNeighbors(self, others);
  const int cols = std::max<int>(1, static_cast<int>(idx.size()));
  Eigen::MatrixXd x(CadrlFeatureCount(feature_set_), cols);
  if (idx.empty()) {
    CadrlJointState(self, CadrlDummyAgent(self), x.col(0).data(), feature_set_);
  } else {
    for (int j = 0; j < cols; ++j)
      CadrlJointState(self, others[idx[j]], x.col(j).data(), feature_set_);
  }
  const Eigen::RowVectorXd v = network_->Evaluate(x);
  Eigen::Index best = 0;
  const double value = v.minCoeff(&best);
  if (argmin) *argmin = idx.empty() ? -1 : idx[static_cast<std::size_t>(best)];
  return CadrlFreeSpaceValue(self, options_.goal_tolerance, options_.reward) + value;
}

CadrlSelf CadrlSelfFromObservation(const LocalObservation& obs, std::uint32_t feature_set) {
  CadrlSelf self;
  self.position = obs.robot.position;
  self.velocity = obs.robot.velocity;
  self.yaw = obs.robot.yaw;
  self.radius = obs.params.radius;
  self.v_pref = obs.params.v_max;
  self.goal = obs.subgoal;
  self.omega_max = obs.params.omega_max;
  self.a_max = obs.params.a_max;
  if (feature_set == kCadrlWallFeatureSet && obs.map != nullptr) CadrlSenseWalls(*obs.map, &self);
  return self;
}

UnicycleState UnicycleFromObservation(const LocalObservation& obs) {
  UnicycleState s;
  s.position = obs.robot.position;
  s.yaw = obs.robot.yaw;
  s.v = obs.robot.velocity.dot(Vec2(std::cos(obs.robot.yaw), std::sin(obs.robot.yaw)));
  s.omega = obs.robot.omega;
  return s;
}

namespace {

// The smallest raw-ESDF clearance (minus the radius) over the look-ahead samples and the
// braking distance along the final heading at the final speed; stops at the first value
// below `stop` and returns it.
double WallClearance(const StaticMap& map, const std::vector<Vec2>& samples,
                     const UnicycleState& end, const RobotParams& params, double stop) {
  double clearance = std::numeric_limits<double>::infinity();
  for (const Vec2& p : samples) {
    clearance = std::min(clearance, map.esdf.Distance(p) - params.radius);
    if (clearance < stop) return clearance;
  }
  const double brake = end.v > 0.0 ? end.v * end.v / (2.0 * params.a_max) : 0.0;
  const Vec2 heading(std::cos(end.yaw), std::sin(end.yaw));
  const int brake_samples = static_cast<int>(std::ceil(brake / 0.1));
  for (int k = 1; k <= brake_samples; ++k) {
    const Vec2 p = end.position + (brake * k / brake_samples) * heading;
    clearance = std::min(clearance, map.esdf.Distance(p) - params.radius);
    if (clearance < stop) return clearance;
  }
  return clearance;
}

}  // namespace

CadrlDecision CadrlPolicy::Decide(const LocalObservation& obs, double epsilon, std::mt19937_64* rng,
                                  bool never_stop) const {
  const RobotParams& params = obs.params;
  CadrlSelf self = CadrlSelfFromObservation(obs);
  if (!obs.subgoal_is_goal && !obs.subgoal_hold && options_.pass_through_distance > 0.0) {
    // Drive through an intermediate subgoal: decide for a goal at least
    // pass_through_distance away in its direction (the heading when on top of it).
    const Vec2 to_goal = self.goal - self.position;
    const double dg = to_goal.norm();
    if (dg < options_.pass_through_distance) {
      const Vec2 dir =
          dg > 1e-9 ? Vec2(to_goal / dg) : Vec2(std::cos(self.yaw), std::sin(self.yaw));
      self.goal = self.position + options_.pass_through_distance * dir;
    }
  }
  const std::vector<Obstacle>& all_others = obs.obstacles;
  const std::vector<int> idx = SelectNeighbors(self, all_others);
  const UnicycleState start = UnicycleFromObservation(obs);
  const std::vector<CadrlAction> actions = Actions(start, params);
  const int num_actions = static_cast<int>(actions.size());
  const int per_action = std::max<int>(1, static_cast<int>(idx.size()));
  const double T = options_.lookahead_time;
  const double step = options_.propagation_step;
  const double discount = CadrlDiscount(T, self.v_pref, options_.reward);
  const double margin = options_.reward.collision_margin + options_.lookahead_safety_margin;
  const bool check_walls = obs.map != nullptr && !obs.map->esdf.empty();

  std::vector<UnicycleState> ends(static_cast<std::size_t>(num_actions));
  std::vector<double> prior(static_cast<std::size_t>(num_actions), 0.0);
  std::vector<double> reward(static_cast<std::size_t>(num_actions), 0.0);
  std::vector<char> terminal(static_cast<std::size_t>(num_actions), 0);
  // Among equal values, the action keeping the larger gap wins (e.g. when every action
  // collides within the look-ahead, the one colliding latest, then the shallowest).
  std::vector<double> tie_break(static_cast<std::size_t>(num_actions), 0.0);
  std::vector<char> admissible(static_cast<std::size_t>(num_actions), 1);
  std::vector<double> wall_margin(static_cast<std::size_t>(num_actions),
                                  std::numeric_limits<double>::infinity());
  const bool sense_walls = feature_set_ == kCadrlWallFeatureSet && check_walls;
  Eigen::MatrixXf features(CadrlFeatureCount(feature_set_), num_actions * per_action);
  std::vector<Vec2> samples;
  int rejected = 0;
  for (int a = 0; a < num_actions; ++a) {
    const UnicycleState end = PropagateUnicycle(start, actions[a], params, T, step, &samples);
    ends[a] = end;
    if (check_walls) {
      // Stops at the first sample closer than wall_clearance: the action is rejected then,
      // and its exact clearance matters only when every action is (computed below).
      wall_margin[a] = WallClearance(*obs.map, samples, end, params, options_.wall_clearance);
      if (wall_margin[a] < options_.wall_clearance) {
        admissible[a] = 0;
        ++rejected;
      }
    }
    // Smallest gap to any neighbour at each propagation step; the first collision and the
    // first arrival end the look-ahead, rewarded when they happen: gamma^(t v_pref) R.
    int k_collision = -1, k_goal = -1;
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const double t = step * static_cast<double>(k + 1);
      double gap_k = std::numeric_limits<double>::infinity();
      for (int j : idx) {
        const Obstacle& o = all_others[static_cast<std::size_t>(j)];
        gap_k = std::min(gap_k,
                         (samples[k] - o.PositionAt(t)).norm() - o.radius - params.radius - margin);
      }
      gap = std::min(gap, gap_k);
      if (gap_k < 0.0) {
        k_collision = static_cast<int>(k);
        break;
      }
      if ((samples[k] - self.goal).norm() < options_.goal_tolerance) {
        k_goal = static_cast<int>(k);
        break;
      }
    }
    tie_break[a] = gap;
    if (k_collision >= 0 || k_goal >= 0) {
      const int k = k_collision >= 0 ? k_collision : k_goal;
      const double t = step * static_cast<double>(k + 1);
      reward[a] = CadrlDiscount(t, self.v_pref, options_.reward) *
                  CadrlReward(k_collision >= 0 ? -1.0 : gap, k_goal >= 0, options_.reward);
      terminal[a] = 1;
    } else {
      reward[a] = CadrlReward(gap, false, options_.reward);
    }
    CadrlSelf next = self;
    next.position = end.position;
    next.yaw = end.yaw;
    next.velocity = end.v * Vec2(std::cos(end.yaw), std::sin(end.yaw));
    if (sense_walls) CadrlSenseWalls(*obs.map, &next);
    prior[a] = CadrlFreeSpaceValue(next, options_.goal_tolerance, options_.reward);
    if (idx.empty()) {
      CadrlJointState(next, CadrlDummyAgent(next), features.col(a * per_action).data(),
                      feature_set_);
    } else {
      for (int j = 0; j < per_action; ++j) {
        Obstacle o = all_others[static_cast<std::size_t>(idx[j])];
        o.position = o.PositionAt(T);
        CadrlJointState(next, o, features.col(a * per_action + j).data(), feature_set_);
      }
    }
  }
  const Eigen::RowVectorXf values = network_->EvaluateFast(features);

  CadrlDecision d;
  d.num_actions = num_actions;
  d.num_wall_rejected = rejected;
  d.num_neighbors_used = static_cast<int>(idx.size());
  std::vector<double> q(static_cast<std::size_t>(num_actions));
  for (int a = 0; a < num_actions; ++a) {
    const double v = prior[a] + values.segment(a * per_action, per_action).minCoeff();
    q[a] = terminal[a] ? reward[a] : reward[a] + discount * v;
  }
  int chosen = -1;
  if (rejected == num_actions) {
    // Every action comes too close to a wall: take the one that keeps the most clearance.
    d.wall_escape = true;
    for (int a = 0; a < num_actions; ++a) {
      const UnicycleState end = PropagateUnicycle(start, actions[a], params, T, step, &samples);
      wall_margin[a] = WallClearance(*obs.map, samples, end, params,
                                     -std::numeric_limits<double>::infinity());
    }
    chosen = static_cast<int>(std::max_element(wall_margin.begin(), wall_margin.end()) -
                              wall_margin.begin());
  } else {
    if (rng != nullptr && epsilon > 0.0 && UniformReal(*rng, 0.0, 1.0) < epsilon) {
      std::vector<int> candidates;
      for (int a = 0; a < num_actions; ++a) {
        if (admissible[a]) candidates.push_back(a);
      }
      chosen = candidates[UniformIndex(*rng, candidates.size())];
      d.explored = true;
    } else {
      for (int a = 0; a < num_actions; ++a) {
        if (!admissible[a]) continue;
        if (chosen < 0 || q[a] > q[chosen] ||
            (q[a] == q[chosen] && tie_break[a] > tie_break[chosen])) {
          chosen = a;
        }
      }
    }
  }
  d.action = actions[static_cast<std::size_t>(chosen)];
  d.q_value = q[static_cast<std::size_t>(chosen)];
  d.predicted = ends[static_cast<std::size_t>(chosen)];
  if (never_stop && !d.wall_escape && d.action.v == 0.0 && d.action.omega == 0.0) {
    // Stall recovery: instead of standing still, turn in place towards the subgoal, or away
    // from the nearest wall when already facing the subgoal (within 0.2 rad). Turning in
    // place never brings a disc closer to a wall.
    const Vec2 heading(std::cos(self.yaw), std::sin(self.yaw));
    const auto cross = [&heading](const Vec2& u) {
      return heading.x() * u.y() - heading.y() * u.x();
    };
    const Vec2 to_goal = self.goal - self.position;
    double side = cross(to_goal);
    if (std::abs(std::atan2(side, heading.dot(to_goal))) < 0.2) {
      Vec2 away = Vec2::Zero();
      if (check_walls) obs.map->esdf.DistanceWithGradient(self.position, &away);
      if (std::abs(cross(away)) > 1e-9) side = cross(away);
    }
    d.action = {0.0, side >= 0.0 ? params.omega_max : -params.omega_max};
    d.predicted = PropagateUnicycle(start, d.action, params, T, step, nullptr);
    d.q_value = std::numeric_limits<double>::quiet_NaN();
    d.recovery = true;
  }
  return d;
}

namespace {

// The robot's disc of `radius` sees `target`: the disc sweep (docs/core-maps.md#disc-sweep)
// with the radius capped at the clearance of both ends (a robot close to a wall still sees
// along it; a point of the recovery's path may be close to one), less half a cell: that path
// runs through cell centres of the inflated grid, whose centre-distance rule lets a disc there
// come up to half a cell nearer a blocked square than the radius.
bool RobotSees(const StaticMap& map, const Vec2& robot, const Vec2& target, double radius) {
  const double ends = std::min(map.SightClearance(robot, radius), map.SightClearance(target, radius));
  return map.SweepClear(robot, target, std::max(0.0, ends - 0.5 * map.raw.resolution()));
}

}  // namespace

std::vector<std::string> CadrlModelSearchPaths() {
  namespace fs = std::filesystem;
  const fs::path model = fs::path("local") / "models" / "cadrl.bin";
  const char* env = std::getenv("STWP_DATA_DIR");
  if (env != nullptr && *env != '\0') return {(fs::path(env) / model).string()};
  std::vector<std::string> paths;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error && exe.has_parent_path()) {
    paths.push_back((exe.parent_path().parent_path() / "share" / "stwp" / model).string());
  }
  // The checkout before the configured prefix: a build tree must never pick up the weights of
  // an older stwp installed there.
  paths.push_back((fs::path(STWP_SOURCE_DATA_DIR) / model).string());
  paths.push_back((fs::path(STWP_INSTALL_DATA_DIR) / model).string());
  return paths;
}

std::string DefaultCadrlModelPath() {
  const std::vector<std::string> paths = CadrlModelSearchPaths();
  std::string tried;
  for (const std::string& path : paths) {
    std::error_code error;
    if (std::filesystem::is_regular_file(path, error)) return path;
    tried += (tried.empty() ? "" : ", ") + path;
  }
  const char* env = std::getenv("STWP_DATA_DIR");
  throw InputError("local/models/cadrl.bin", "STWP_DATA_DIR",
                   env != nullptr && *env != '\0' ? env : "(unset)",
                   "the default CADRL weights exist under no data directory; tried " + tried);
}

std::shared_ptr<const ValueNetwork> LoadCadrlNetwork(const std::string& path) {
  ValueNetwork net = ValueNetwork::Load(path);
  const int inputs = CadrlFeatureCount(net.feature_set());
  if (inputs == 0) {
    throw InputError(path, "feature_set", std::to_string(net.feature_set()),
                     "a CADRL weight file has feature set " + std::to_string(kCadrlFeatureSet) +
                         " or " + std::to_string(kCadrlWallFeatureSet));
  }
  if (net.input_size() != inputs) {
    throw InputError(path, "sizes[0]", std::to_string(net.input_size()),
                     "feature set " + std::to_string(net.feature_set()) + " has " +
                         std::to_string(inputs) + " inputs");
  }
  return std::make_shared<const ValueNetwork>(std::move(net));
}

CadrlPlanner::CadrlPlanner(const std::string& weights_path, CadrlOptions options)
    : policy_(LoadCadrlNetwork(weights_path), std::move(options)) {}

CadrlPlanner::CadrlPlanner(std::shared_ptr<const ValueNetwork> network, CadrlOptions options)
    : policy_(std::move(network), std::move(options)) {}

void CadrlPlanner::Reset(std::uint64_t seed) {
  (void)seed;  // the greedy policy is deterministic
  have_last_ = false;
  last_time_ = -1e300;
  recovering_ = false;
  recovery_map_ = nullptr;
  carrot_valid_ = false;
}

// The furthest point of the shortest grid path from `robot` to `subgoal` (on the inflated
// map) that the robot's disc sees (RobotSees); the subgoal itself when it is visible or there
// is no such path. The search is limited by expansions only, so the result is deterministic.
Vec2 CadrlPlanner::RecoveryCarrot(const StaticMap& map, const Vec2& robot, const Vec2& subgoal,
                                  double radius, bool subgoal_hidden) {
  // The carrot is a function of these four: while the robot turns in place it is reused.
  if (carrot_valid_ && carrot_map_ == &map && robot == carrot_robot_ &&
      subgoal == carrot_subgoal_ && radius == carrot_radius_) {
    return carrot_;
  }
  carrot_valid_ = robot.allFinite() && subgoal.allFinite();
  carrot_map_ = &map;
  carrot_robot_ = robot;
  carrot_subgoal_ = subgoal;
  carrot_radius_ = radius;
  carrot_ = FindCarrot(map, robot, subgoal, radius, subgoal_hidden);
  return carrot_;
}

Vec2 CadrlPlanner::FindCarrot(const StaticMap& map, const Vec2& robot, const Vec2& subgoal,
                              double radius, bool subgoal_hidden) {
  if (!subgoal_hidden && RobotSees(map, robot, subgoal, radius)) return subgoal;
  const Vec2i from = map.inflated.WorldToCell(robot);
  const Vec2i to = map.inflated.WorldToCell(subgoal);
  if (recovery_map_ != &map || from != recovery_from_ || to != recovery_to_ ||
      !robot.allFinite() || !subgoal.allFinite()) {
    recovery_path_ = recovery_search_.Find(
        map.inflated, robot, subgoal, Budget(std::numeric_limits<double>::infinity(), 200000));
    recovery_map_ = &map;
    recovery_from_ = from;
    recovery_to_ = to;
  } else if (recovery_path_.ok()) {
    // Same cells: the same path; only its two end points move with the robot and the subgoal.
    recovery_path_.points.front() = robot;
    recovery_path_.points.back() = subgoal;
  }
  if (!recovery_path_.ok()) return subgoal;
  Vec2 carrot = subgoal;
  bool any = false;
  for (const Vec2& q : recovery_path_.points) {
    if (!RobotSees(map, robot, q, radius)) break;
    carrot = q;
    any = true;
  }
  return any ? carrot : subgoal;
}

VelocityCommand CadrlPlanner::Act(const LocalObservation& obs) {
  const CadrlOptions& options = policy_.options();
  const double period = options.decision_period;
  if (!have_last_ || period <= 0.0 || obs.time - last_time_ >= period - 1e-9 ||
      obs.time < last_time_) {
    const Vec2& p = obs.robot.position;
    if (!have_last_ || obs.time < last_time_) recovering_ = false;
    if (!have_last_ || obs.time < last_time_ ||
        (p - stall_anchor_).norm() > options.stall_distance) {
      stall_anchor_ = p;
      stall_since_ = obs.time;
    }
    const bool check_walls = obs.map != nullptr && !obs.map->esdf.empty();
    const double sight = obs.params.radius + options.recovery_margin;
    // Whether the disc sees the subgoal, asked once per decision (the carrot needs it too).
    const bool was_recovering = recovering_;
    const bool sees_subgoal =
        recovering_ && check_walls && RobotSees(*obs.map, p, obs.subgoal, sight);
    if (recovering_ && (sees_subgoal ||
                        obs.time - recovery_since_ >= options.recovery_time - 1e-9)) {
      recovering_ = false;
      stall_anchor_ = p;
      stall_since_ = obs.time;
    }
    // Stalled: no progress for stall_time while walls veto actions, away from the final goal.
    const bool at_goal = (obs.subgoal_is_goal || obs.subgoal_hold) &&
                         (obs.subgoal - p).norm() < options.goal_tolerance;
    if (!recovering_ && options.stall_time > 0.0 && check_walls && have_last_ && !at_goal &&
        last_.num_wall_rejected > 0 && obs.time - stall_since_ >= options.stall_time - 1e-9) {
      recovering_ = true;
      recovery_since_ = obs.time;
    }
    if (recovering_) {
      LocalObservation steered = obs;
      // A recovery that went on past the check above knows the subgoal is hidden.
      steered.subgoal = RecoveryCarrot(*obs.map, p, obs.subgoal, sight,
                                       was_recovering && !sees_subgoal);
      steered.subgoal_is_goal = obs.subgoal_is_goal && steered.subgoal == obs.subgoal;
      steered.subgoal_hold = obs.subgoal_hold && steered.subgoal == obs.subgoal;
      last_ = policy_.Decide(steered, 0.0, nullptr, true);
    } else {
      last_ = policy_.Decide(obs);
    }
    last_time_ = obs.time;
    have_last_ = true;
  }
  VelocityCommand cmd;
  cmd.v = last_.action.v;
  cmd.omega = last_.action.omega;
  const double yaw = last_.predicted.yaw;
  cmd.velocity = last_.predicted.v * Vec2(std::cos(yaw), std::sin(yaw));
  return cmd;
}

std::string CadrlPlanner::Explain() const {
  if (!have_last_) return {};
  char text[160];
  std::snprintf(text, sizeof text, "v=%.2f w=%.2f q=%.4f walls=%d/%d neighbours=%d%s%s%s",
                last_.action.v, last_.action.omega, last_.q_value, last_.num_wall_rejected,
                last_.num_actions, last_.num_neighbors_used, last_.wall_escape ? " wall_escape" : "",
                last_.recovery ? " recovery" : (recovering_ ? " recovering" : ""),
                last_.explored ? " explored" : "");
  return text;
}

}  // namespace stwp
