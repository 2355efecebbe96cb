#include "stwp/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "stwp/core/budget.hpp"
#include "stwp/core/grid_path.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/validation.hpp"

namespace stwp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// docs/simulator.md#metrics-episoderesult-episoderesulttojson: success needs fewer than this many
// collision events.
constexpr int kCollisionsForFailure = 2;
// Below this angular rate the unicycle arc is integrated as a straight segment.
constexpr double kStraightOmega = 1e-9;

/// Number of physics steps in `period`, or 0 when it is not a whole multiple of dt.
int StepsPerPeriod(double period, double dt) {
  const double n = std::round(period / dt);
  if (n < 1.0 || std::abs(n * dt - period) > 1e-9 * std::max(1.0, period)) return 0;
  return static_cast<int>(n);
}

double Clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

/// Scales `v` down to norm `limit` when longer.
Vec2 ClampNorm(const Vec2& v, double limit) {
  const double n = v.norm();
  return n > limit ? Vec2(v * (limit / n)) : v;
}

}  // namespace

bool EpisodeResult::ok() const {
  switch (status) {
    case EpisodeStatus::kSuccess:
    case EpisodeStatus::kTooManyCollisions:
    case EpisodeStatus::kTimeout:
    case EpisodeStatus::kStoppedOnCollision:
    case EpisodeStatus::kBlocked:
      return true;
    case EpisodeStatus::kRunning:
    case EpisodeStatus::kInvalidScenario:
    case EpisodeStatus::kInvalidStart:
    case EpisodeStatus::kInvalidGoal:
    case EpisodeStatus::kUnreachable:
    case EpisodeStatus::kInvalidCommand:
    case EpisodeStatus::kPlannerError:
      return false;
  }
  return false;
}

bool SimOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "SimOptions::");
  if (!std::isfinite(physics_dt) || physics_dt <= 0.0 || physics_dt > 0.05) {
    return fail("physics_dt", physics_dt, "> 0 and <= 0.05");
  }
  if (!std::isfinite(waypoint_period) || StepsPerPeriod(waypoint_period, physics_dt) == 0) {
    return fail("waypoint_period", waypoint_period,
                "a positive whole multiple of physics_dt = " + FormatNumber(physics_dt));
  }
  if (!std::isfinite(local_period) || StepsPerPeriod(local_period, physics_dt) == 0) {
    return fail("local_period", local_period,
                "a positive whole multiple of physics_dt = " + FormatNumber(physics_dt));
  }
  if (!std::isfinite(collision_distance) || collision_distance <= 0.0) {
    return fail("collision_distance", collision_distance, "finite and > 0");
  }
  if (!std::isfinite(rearm_distance) || rearm_distance < collision_distance) {
    return fail("rearm_distance", rearm_distance,
                ">= collision_distance = " + FormatNumber(collision_distance));
  }
  if (stop_after_collisions < 0) {
    return fail("stop_after_collisions", stop_after_collisions, ">= 0");
  }
  if (trace_every < 1) return fail("trace_every", trace_every, ">= 1");
  if (!IsNonNegative(stuck_after_s)) return fail("stuck_after_s", stuck_after_s, "finite and >= 0");
  if (!IsPositive(progress_epsilon)) {
    return fail("progress_epsilon", progress_epsilon, "finite and > 0");
  }
  if (!IsNonNegative(still_speed)) return fail("still_speed", still_speed, "finite and >= 0");
  if (!IsPositive(frozen_after_s)) return fail("frozen_after_s", frozen_after_s, "finite and > 0");
  if (blocked_after_stuck < 0) return fail("blocked_after_stuck", blocked_after_stuck, ">= 0");
  if (!NestedValid(faults, "SimOptions", "faults", error)) return false;
  const struct {
    const char* name;
    const std::optional<double>& value;
  } overrides[] = {{"time_limit", time_limit},
                   {"goal_tolerance", goal_tolerance},
                   {"sensing_range", sensing_range}};
  for (const auto& o : overrides) {
    if (o.value && (!std::isfinite(*o.value) || *o.value <= 0.0)) {
      return fail(o.name, *o.value, "finite and > 0 when set");
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Simulator
// ---------------------------------------------------------------------------------------------

Simulator::Simulator(const SimOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw InputError("<options>", "SimOptions", "", error);
  local_every_ = StepsPerPeriod(options_.local_period, options_.physics_dt);
  waypoint_every_ = StepsPerPeriod(options_.waypoint_period, options_.physics_dt);
}

RobotParams EffectiveRobot(const Scenario& scenario, const SimOptions& options) {
  RobotParams robot = scenario.robot;
  if (options.sensing_range) robot.sensing_range = *options.sensing_range;
  if (options.holonomic) robot.holonomic = *options.holonomic;
  return robot;
}

void Simulator::Reset(const Scenario& scenario, std::shared_ptr<const StaticMap> map,
                      std::uint64_t seed) {
  const std::string source = scenario.source.empty() ? "<scenario>" : scenario.source;
  if (!map || map->raw.empty() || map->esdf.empty()) {
    throw InputError(source, "map", map ? "empty" : "null",
                     "the simulator needs a built StaticMap");
  }
  params_ = EffectiveRobot(scenario, options_);
  ValidateOrThrow(params_, source, "robot");
  time_limit_ = options_.time_limit ? *options_.time_limit : scenario.time_limit;
  goal_tolerance_ = options_.goal_tolerance ? *options_.goal_tolerance : scenario.goal_tolerance;
  if (!std::isfinite(time_limit_) || time_limit_ <= 0.0) {
    throw InputError(source, "time_limit", FormatNumber(time_limit_), "must be finite and > 0");
  }
  if (!std::isfinite(goal_tolerance_) || goal_tolerance_ <= 0.0) {
    throw InputError(source, "goal_tolerance", FormatNumber(goal_tolerance_),
                     "must be finite and > 0");
  }
  if (!AllFinite(scenario.start) || !std::isfinite(scenario.start_yaw)) {
    throw InputError(source, "start", "", "must be finite");
  }
  ValidateScenario(scenario, map->raw);

  scenario_ = scenario;
  map_ = std::move(map);
  clock_ = std::make_unique<ScenarioClock>(scenario_);
  step_ = 0;
  started_ = false;
  robot_ = RobotState();
  robot_.position = scenario_.start;
  robot_.yaw = WrapAngle(scenario_.start_yaw);
  v_ = 0.0;
  still_s_ = 0.0;
  subgoal_ = scenario_.goal;
  subgoal_is_goal_ = true;
  subgoal_hold_ = false;
  have_subgoal_ = false;
  agents_.clear();

  const int n = clock_->num_obstacles();
  all_obstacles_.assign(static_cast<std::size_t>(n), Obstacle());
  for (int i = 0; i < n; ++i) {
    all_obstacles_[i].id = i;
    all_obstacles_[i].radius = clock_->obstacle(i).radius;
  }
  armed_.assign(static_cast<std::size_t>(n) + 1, 1);
  observation_ = LocalObservation();
  observation_.obstacles.reserve(static_cast<std::size_t>(n));
  query_ = WaypointQuery();
  query_.obstacles.reserve(static_cast<std::size_t>(n));

  // Capacity for the expected number of calls / frames, capped for very long limits.
  const auto expected = [](double count) {
    return static_cast<std::size_t>(std::min(std::ceil(count), 65536.0)) + 2;
  };
  const std::size_t calls = expected(time_limit_ / options_.waypoint_period);
  for (auto* v : {&t_global_, &t_frontend_, &t_backend_, &t_generator_}) {
    v->clear();
    v->reserve(calls);
  }
  t_local_.clear();
  t_local_.reserve(expected(time_limit_ / options_.local_period));
  sim_wall_s_ = 0.0;

  result_ = EpisodeResult();
  result_.scenario = scenario_.name;
  result_.local_planner = "external";
  result_.generator = "none";
  result_.seed = seed;
  result_.faults = options_.faults;
  result_.min_clearance = kInf;
  result_.min_wall_clearance = kInf;
  result_.min_obstacle_clearance = kInf;
  result_.final_distance_to_goal = (scenario_.goal - scenario_.start).norm();
  result_.collision_events.reserve(64);  // events are rare; keeps the step loop allocation-free

  if (options_.record_trace) {
    EpisodeTrace& tr = result_.trace;
    tr.scenario = scenario_.name;
    tr.start = scenario_.start;
    tr.goal = scenario_.goal;
    tr.robot_radius = params_.radius;
    tr.goal_tolerance = goal_tolerance_;
    tr.sensing_range = params_.sensing_range;
    for (int i = 0; i < n; ++i) {
      tr.obstacle_radius.push_back(clock_->obstacle(i).radius);
      tr.obstacle_is_agent.push_back(0);
    }
    for (const Watcher& w : scenario_.watchers) {
      tr.watcher_pos.push_back(w.pos);
      tr.watcher_range.push_back(w.range);
    }
    const std::size_t frames = expected(time_limit_ / (options_.physics_dt * options_.trace_every));
    tr.time.reserve(frames);
    tr.robot_xy.reserve(frames);
    tr.robot_yaw.reserve(frames);
    tr.robot_speed.reserve(frames);
    tr.robot_velocity.reserve(frames);
    tr.robot_omega.reserve(frames);
    tr.subgoal.reserve(frames);
  }

  clock_->Update(0.0, robot_.position);
  UpdateObstacles();
}

namespace {

/// "position (x, y), velocity (vx, vy)", for AddAgent's and SetAgent's InputError.
std::string AgentStateText(const Vec2& position, const Vec2& velocity) {
  return "position (" + FormatNumber(position.x()) + ", " + FormatNumber(position.y()) +
         "), velocity (" + FormatNumber(velocity.x()) + ", " + FormatNumber(velocity.y()) + ")";
}

}  // namespace

int Simulator::AddAgent(const Vec2& position, const Vec2& velocity, double radius) {
  if (!clock_) throw std::logic_error("Simulator::AddAgent before Reset");
  if (started_) throw std::logic_error("Simulator::AddAgent after the first step");
  if (!AllFinite(position) || !AllFinite(velocity) || !std::isfinite(radius) || radius <= 0.0) {
    throw InputError("<agent>", "Simulator::AddAgent",
                     AgentStateText(position, velocity) + ", radius " + FormatNumber(radius),
                     "finite, radius > 0");
  }
  Obstacle a;
  a.id = clock_->num_obstacles() + num_agents();
  a.position = position;
  a.velocity = velocity;
  a.radius = radius;
  agents_.push_back(a);
  all_obstacles_.push_back(a);
  armed_.push_back(1);
  observation_.obstacles.reserve(all_obstacles_.size());
  query_.obstacles.reserve(all_obstacles_.size());
  if (options_.record_trace) {
    result_.trace.obstacle_radius.push_back(radius);
    result_.trace.obstacle_is_agent.push_back(1);
  }
  return num_agents() - 1;
}

void Simulator::SetAgent(int index, const Vec2& position, const Vec2& velocity) {
  if (index < 0 || index >= num_agents()) {
    throw std::out_of_range("Simulator::SetAgent: no agent " + std::to_string(index));
  }
  if (!AllFinite(position) || !AllFinite(velocity)) {
    throw InputError("<agent>", "Simulator::SetAgent", AgentStateText(position, velocity),
                     "finite");
  }
  agents_[index].position = position;
  agents_[index].velocity = velocity;
  Obstacle& o = all_obstacles_[static_cast<std::size_t>(clock_->num_obstacles() + index)];
  o.position = position;
  o.velocity = velocity;
}

void Simulator::SetAgentVelocity(int index, const Vec2& velocity) {
  if (index < 0 || index >= num_agents()) {
    throw std::out_of_range("Simulator::SetAgentVelocity: no agent " + std::to_string(index));
  }
  SetAgent(index, agents_[index].position, velocity);
}

void Simulator::SetSubgoal(const Vec2& subgoal, bool is_goal, bool hold) {
  if (!have_subgoal_ || subgoal != subgoal_) {
    ++result_.subgoal_count;
    if (options_.record_trace) {
      result_.trace.subgoals.push_back(SubgoalChange{time(), subgoal, is_goal});
    }
  }
  have_subgoal_ = true;
  subgoal_ = subgoal;
  subgoal_is_goal_ = is_goal;
  subgoal_hold_ = hold;
}

void Simulator::ApplyWaypointReport(const WaypointReport& report) {
  if (done()) return;
  ++result_.generator_calls;
  if (report.global_replanned) ++result_.global_replans;
  if (report.mid_replanned) ++result_.mid_replans;
  if (!report.ok()) ++result_.generator_failures;
  result_.wall_clock_caps += report.wall_clock_caps;
  t_global_.push_back(report.global_time_s);
  t_frontend_.push_back(report.frontend_time_s);
  t_backend_.push_back(report.backend_time_s);
  t_generator_.push_back(report.planning_time_s);
  if (options_.record_trace) {
    GeneratorCall call;
    call.time = time();
    call.subgoal = report.subgoal;
    call.subgoal_is_goal = report.subgoal_is_goal;
    call.ok = report.ok();
    call.subgoal_changed = report.subgoal_changed;
    call.global_replanned = report.global_replanned;
    call.mid_replanned = report.mid_replanned;
    call.wall_clock_caps = report.wall_clock_caps;
    call.reason = report.reason;
    call.planning_time_s = report.planning_time_s;
    call.global_time_s = report.global_time_s;
    call.frontend_time_s = report.frontend_time_s;
    call.backend_time_s = report.backend_time_s;
    result_.trace.generator_calls.push_back(std::move(call));
  }
  for (const FallbackNote& f : report.fallbacks) {
    ++result_.fallbacks[f.kind];
    if (static_cast<int>(result_.fallback_events.size()) < EpisodeResult::kMaxFallbackEvents) {
      result_.fallback_events.push_back(FallbackEvent{time(), f.kind, f.reason});
    }
  }
  if (!AllFinite(report.subgoal)) {
    Abort(EpisodeStatus::kPlannerError, "waypoint generator returned a non-finite subgoal");
    return;
  }
  SetSubgoal(report.subgoal, report.subgoal_is_goal, report.subgoal_hold);
  if (options_.record_trace && !report.planned_path.empty()) {
    auto& plans = result_.trace.plans;
    if (plans.empty() || plans.back().path != report.planned_path) {
      plans.push_back(PlanSnapshot{time(), report.planned_path});
    }
  }
}

void Simulator::RecordLocalPlanningTime(double seconds, std::string note) {
  ++result_.local_calls;
  t_local_.push_back(seconds);
  if (options_.record_trace)
    result_.trace.local_calls.push_back(LocalCall{time(), seconds, std::move(note)});
}

void Simulator::UpdateObstacles() {
  const double t = time();
  const int n = clock_->num_obstacles();
  for (int i = 0; i < n; ++i) {
    Obstacle& o = all_obstacles_[static_cast<std::size_t>(i)];
    o.position = clock_->Position(i, t);
    o.velocity = clock_->Velocity(i, t);
  }
  for (int k = 0; k < num_agents(); ++k)
    all_obstacles_[static_cast<std::size_t>(n + k)] = agents_[k];
  // Injected teleports: the obstacle really is elsewhere while the fault lasts (it is sensed
  // and collided with there).
  for (const Fault& f : options_.faults.faults) {
    if (f.kind != FaultKind::kObstacleTeleport || !f.ActiveAt(t)) continue;
    if (f.obstacle < static_cast<int>(all_obstacles_.size())) {
      all_obstacles_[static_cast<std::size_t>(f.obstacle)].position += f.offset;
    }
  }
}

double Simulator::WallDistance() const { return map_->esdf.Distance(robot_.position); }

bool Simulator::LineOfSight(const Vec2& from, const Vec2& to) const {
  // The occlusion ray: the disc sweep of radius 0 (it may run along a wall's face or through
  // the corner of two diagonal wall cells, not through a wall cell's inside).
  return map_->SweepClear(from, to, 0.0);
}

void Simulator::Sense(std::vector<Obstacle>* out) const {
  out->clear();
  if (options_.faults.Active(FaultKind::kObservationDropout, time())) return;  // injected
  const double r2 = params_.sensing_range * params_.sensing_range;
  for (const Obstacle& o : all_obstacles_) {
    if ((o.position - robot_.position).squaredNorm() > r2) continue;
    if (options_.occlusion && !LineOfSight(robot_.position, o.position)) continue;
    out->push_back(o);
  }
}

const LocalObservation& Simulator::Observe() {
  observation_.time = time();
  observation_.dt = options_.local_period;
  observation_.robot = robot_;
  observation_.params = params_;
  observation_.subgoal = subgoal_;
  observation_.subgoal_is_goal = subgoal_is_goal_;
  observation_.subgoal_hold = subgoal_hold_;
  observation_.map = map_.get();
  Sense(&observation_.obstacles);
  return observation_;
}

const WaypointQuery& Simulator::ObserveForGenerator() {
  query_.time = time();
  query_.robot = robot_;
  query_.sensing_range = params_.sensing_range;
  Sense(&query_.obstacles);
  return query_;
}

void Simulator::IntegrateRobot(const VelocityCommand& command) {
  const double dt = options_.physics_dt;
  if (params_.holonomic) {
    // Velocity command: saturate the norm at v_max, then the change at a_max * dt; the
    // velocity is constant within the step, so p += v dt is exact. The heading follows
    // the direction of motion.
    const Vec2 target = ClampNorm(command.velocity, params_.v_max);
    const Vec2 vel = robot_.velocity + ClampNorm(target - robot_.velocity, params_.a_max * dt);
    robot_.position += vel * dt;
    robot_.velocity = vel;
    const double speed = vel.norm();
    if (speed > 1e-9) {
      const double yaw = std::atan2(vel.y(), vel.x());
      robot_.omega = WrapAngle(yaw - robot_.yaw) / dt;
      robot_.yaw = yaw;
    } else {
      robot_.omega = 0.0;
    }
    v_ = speed;
    return;
  }
  // Differential drive: (v, omega) saturated at their limits, changes limited by the linear
  // and angular accelerations, then held for the step and integrated exactly along the arc.
  const double v_min = options_.allow_reverse ? -params_.v_max : 0.0;
  const double v_target = Clamp(command.v, v_min, params_.v_max);
  const double w_target = Clamp(command.omega, -params_.omega_max, params_.omega_max);
  const double dv_max = params_.a_max * dt, dw_max = params_.alpha_max * dt;
  const double v = v_ + Clamp(v_target - v_, -dv_max, dv_max);
  const double w = robot_.omega + Clamp(w_target - robot_.omega, -dw_max, dw_max);
  const double th0 = robot_.yaw;
  const double th1 = th0 + w * dt;
  if (std::abs(w) > kStraightOmega) {
    robot_.position.x() += v / w * (std::sin(th1) - std::sin(th0));
    robot_.position.y() -= v / w * (std::cos(th1) - std::cos(th0));
  } else {
    // Second-order expansion of the arc for tiny omega (exact in the limit).
    const double thm = th0 + 0.5 * w * dt;
    robot_.position += v * dt * Vec2(std::cos(thm), std::sin(thm));
  }
  robot_.yaw = WrapAngle(th1);
  robot_.omega = w;
  v_ = v;
  robot_.velocity = v * Vec2(std::cos(robot_.yaw), std::sin(robot_.yaw));
}

void Simulator::CheckCollisions() {
  const double r = params_.radius;
  const double hit = options_.collision_distance, rearm = options_.rearm_distance;
  auto event = [&](std::size_t source, double d, CollisionSource kind, int index) {
    char& armed = armed_[source];
    if (armed && d < hit) {
      armed = 0;
      ++result_.collisions;
      if (kind == CollisionSource::kWall) {
        ++result_.wall_collisions;
      } else {
        ++result_.obstacle_collisions;
      }
      const CollisionEvent e{time(), robot_.position, kind, index, d};
      result_.collision_events.push_back(e);
      if (options_.record_trace) result_.trace.collisions.push_back(e);
    } else if (!armed && d > rearm) {
      armed = 1;
    }
  };
  const double dw = WallDistance();
  result_.min_wall_clearance = std::min(result_.min_wall_clearance, dw - r);
  event(0, dw, CollisionSource::kWall, -1);
  const int n = clock_->num_obstacles();
  double d_obs = kInf;
  for (std::size_t i = 0; i < all_obstacles_.size(); ++i) {
    const Obstacle& o = all_obstacles_[i];
    const double d = (o.position - robot_.position).norm() - o.radius;
    d_obs = std::min(d_obs, d);
    const int idx = static_cast<int>(i);
    if (idx < n) {
      event(i + 1, d, CollisionSource::kObstacle, idx);
    } else {
      event(i + 1, d, CollisionSource::kAgent, idx - n);
    }
  }
  result_.min_obstacle_clearance = std::min(result_.min_obstacle_clearance, d_obs - r);
  result_.min_clearance = std::min(result_.min_wall_clearance, result_.min_obstacle_clearance);
}

void Simulator::RecordFrame() {
  if (!options_.record_trace) return;
  EpisodeTrace& tr = result_.trace;
  if (!tr.time.empty() && tr.time.back() == time()) return;
  tr.time.push_back(time());
  tr.robot_xy.push_back(robot_.position);
  tr.robot_yaw.push_back(robot_.yaw);
  tr.robot_speed.push_back(robot_.velocity.norm());
  tr.robot_velocity.push_back(robot_.velocity);
  tr.robot_omega.push_back(robot_.omega);
  tr.subgoal.push_back(subgoal_);
  for (const Obstacle& o : all_obstacles_) tr.obstacle_xy.push_back(o.position);
}

// Checks goal, collision stop and time limit, in that order (reaching the goal on the last
// step still counts).
void Simulator::StepPhysics(const VelocityCommand& command) {
  if (done() || !clock_) return;
  Stopwatch watch;
  const auto check_end = [this]() {
    const double dg = (robot_.position - scenario_.goal).norm();
    result_.final_distance_to_goal = dg;
    if (dg <= goal_tolerance_) {
      result_.reached_goal = true;
      result_.time_to_goal = time();
      Finish(result_.collisions < kCollisionsForFailure ? EpisodeStatus::kSuccess
                                                        : EpisodeStatus::kTooManyCollisions,
             "");
    } else if (options_.stop_after_collisions > 0 &&
               result_.collisions >= options_.stop_after_collisions) {
      Finish(EpisodeStatus::kStoppedOnCollision,
             std::to_string(result_.collisions) + " collisions");
    } else if (time() >= time_limit_ - 1e-9) {
      Finish(EpisodeStatus::kTimeout, "time limit " + FormatNumber(time_limit_) + " s reached");
    }
  };
  if (!started_) {
    // The state at t = 0 is checked and recorded once, when the episode actually starts
    // (agents may be added between Reset and the first step).
    started_ = true;
    CheckCollisions();
    RecordFrame();
    check_end();
    if (done()) {
      sim_wall_s_ += watch.Seconds();
      return;
    }
  }
  const bool finite = params_.holonomic ? AllFinite(command.velocity)
                                        : std::isfinite(command.v) && std::isfinite(command.omega);
  if (!finite) {
    Abort(EpisodeStatus::kInvalidCommand,
          "non-finite command (v = " + FormatNumber(command.v) + ", omega = " +
              FormatNumber(command.omega) + ", velocity = (" + FormatNumber(command.velocity.x()) +
              ", " + FormatNumber(command.velocity.y()) + "))");
    return;
  }
  const Vec2 before = robot_.position;
  IntegrateRobot(command);
  const double dt = options_.physics_dt;
  for (Obstacle& a : agents_) a.position += a.velocity * dt;
  ++step_;
  ++result_.physics_steps;
  result_.path_length += (robot_.position - before).norm();
  if (robot_.velocity.norm() < options_.still_speed) {
    still_s_ += dt;
    result_.max_still_s = std::max(result_.max_still_s, still_s_);
  } else {
    still_s_ = 0.0;
  }
  clock_->Update(time(), robot_.position);
  UpdateObstacles();
  CheckCollisions();
  if (step_ % options_.trace_every == 0) RecordFrame();
  check_end();
  sim_wall_s_ += watch.Seconds();
}

void Simulator::Step(const VelocityCommand& command) {
  for (int i = 0; i < local_every_ && !done(); ++i) StepPhysics(command);
}

void Simulator::Abort(EpisodeStatus status, const std::string& message) {
  if (done()) return;
  Finish(status, message);
}

void Simulator::Finish(EpisodeStatus status, const std::string& message) {
  result_.status = status;
  result_.message = message;
  result_.success = status == EpisodeStatus::kSuccess;
  result_.success_lt3 = result_.reached_goal && result_.collisions < 3;
  result_.frozen =
      status == EpisodeStatus::kTimeout && result_.max_still_s >= options_.frozen_after_s - 1e-9;
  result_.time = time();
  result_.final_distance_to_goal = (robot_.position - scenario_.goal).norm();
  result_.timings.global = Summarize(t_global_);
  result_.timings.frontend = Summarize(t_frontend_);
  result_.timings.backend = Summarize(t_backend_);
  result_.timings.generator = Summarize(t_generator_);
  result_.timings.local = Summarize(t_local_);
  result_.timings.simulator_wall_time_s = sim_wall_s_;
  RecordFrame();
}

EpisodeResult Simulator::TakeResult() {
  result_.timings.simulator_wall_time_s = sim_wall_s_;
  EpisodeResult out = std::move(result_);
  result_ = EpisodeResult();
  result_.status = out.status;  // stays done() until the next Reset
  return out;
}

// ---------------------------------------------------------------------------------------------
// RunEpisode
// ---------------------------------------------------------------------------------------------

std::shared_ptr<const StaticMap> BuildEpisodeMap(const OccupancyGrid& base,
                                                 const Scenario& scenario) {
  OccupancyGrid raw = base;
  ApplyStaticObstacles(scenario, &raw);
  return StaticMap::Build(std::move(raw), scenario.robot.radius);
}

EpisodeResult RunEpisode(const Scenario& scenario, std::shared_ptr<const StaticMap> map,
                         WaypointGenerator* generator, LocalPlanner* local_planner,
                         const SimOptions& options, std::uint64_t seed) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("<options>", "SimOptions", "", error);
  // A null planner is a programming error of the caller, not an input: std::invalid_argument.
  if (local_planner == nullptr) throw std::invalid_argument("RunEpisode: null local planner");
  Stopwatch episode_watch;
  const std::string generator_name = generator ? generator->name() : "none";
  const std::string local_name = local_planner->name();

  const auto ended_at_start = [&](EpisodeStatus status, const std::string& message) {
    EpisodeResult r;
    r.status = status;
    r.message = message;
    r.scenario = scenario.name;
    r.generator = generator_name;
    r.local_planner = local_name;
    r.seed = seed;
    r.faults = options.faults;
    r.final_distance_to_goal = (scenario.goal - scenario.start).norm();
    return r;
  };
  Simulator sim(options);
  try {
    sim.Reset(scenario, map, seed);
  } catch (const InputError& e) {
    const std::string field = e.field();
    const EpisodeStatus status = field.rfind("robot.start_pos", 0) == 0 ? EpisodeStatus::kInvalidStart
                                 : field.rfind("robot.goal_pos", 0) == 0
                                     ? EpisodeStatus::kInvalidGoal
                                     : EpisodeStatus::kInvalidScenario;
    return ended_at_start(status, e.what());
  }
  // Path distance to the goal: whether the goal can be reached at all, and the progress the
  // no-progress detector watches.
  GridDistanceField to_goal;
  if (options.check_reachable || options.stuck_after_s > 0.0) {
    to_goal = GridDistanceField(sim.map()->inflated, scenario.goal, sim.goal_tolerance());
  }
  const double look = sim.robot_params().radius + sim.map()->raw.resolution();
  if (options.check_reachable && !std::isfinite(to_goal.At(scenario.start, look))) {
    return ended_at_start(
        EpisodeStatus::kUnreachable,
        "no path from the start (" + FormatNumber(scenario.start.x()) + ", " +
            FormatNumber(scenario.start.y()) + ") to within " +
            FormatNumber(sim.goal_tolerance()) + " m of the goal (" +
            FormatNumber(scenario.goal.x()) + ", " + FormatNumber(scenario.goal.y()) +
            ") on the static map inflated by the robot radius " +
            FormatNumber(sim.robot_params().radius) + " m");
  }
  std::vector<StuckEvent> stuck_events;
  double best_distance = std::numeric_limits<double>::infinity();
  double best_time = 0.0;
  int stuck_in_a_row = 0;
  double progress_time = 0.0;  // last time the path distance fell by progress_epsilon
  // True when the obstacles standing still right now close every way from p to the goal.
  const auto blocked_by_still_obstacles = [&](const Vec2& p) {
    OccupancyGrid raw = sim.map()->raw;
    bool any = false;
    for (const Obstacle& o : sim.AllObstacles()) {
      if (o.velocity.squaredNorm() > 0.0) continue;
      raw.FillCircle(o.position, o.radius);
      any = true;
    }
    if (!any) return false;
    const GridDistanceField around(raw.Inflated(sim.robot_params().radius), scenario.goal,
                                   sim.goal_tolerance());
    return !std::isfinite(around.At(p, look));
  };
  const auto watch_progress = [&](const WaypointQuery& query) {
    const double d = to_goal.At(query.robot.position, look);
    if (!std::isfinite(d)) return;
    if (d < best_distance - options.progress_epsilon) {
      best_distance = d;
      best_time = query.time;
      progress_time = query.time;
      stuck_in_a_row = 0;
      return;
    }
    const double since = query.time - best_time;
    if (since < options.stuck_after_s - 1e-9) return;
    StuckEvent event;
    event.time = query.time;
    event.position = query.robot.position;
    event.distance_to_goal = d;
    event.since_progress_s = since;
    event.reaction = generator ? generator->OnNoProgress(query) : "no waypoint generator";
    stuck_events.push_back(event);
    best_time = query.time;  // the next event only after another stuck_after_s
    ++stuck_in_a_row;
    if (options.blocked_after_stuck > 0 && stuck_in_a_row >= options.blocked_after_stuck &&
        blocked_by_still_obstacles(query.robot.position)) {
      sim.Abort(EpisodeStatus::kBlocked,
                "no progress for " + FormatNumber(std::round(query.time - progress_time)) +
                    " s, and the obstacles standing still close every way to the goal");
    }
  };

  const int waypoint_every = StepsPerPeriod(options.waypoint_period, options.physics_dt);
  const int local_every = StepsPerPeriod(options.local_period, options.physics_dt);
  double generator_reset_time_s = 0.0;
  std::vector<Vec2> global_path;
  const auto run = [&]() {
    local_planner->Reset(DeriveSeed(seed, 0, "local_planner"));
    if (generator) {
      generator->SetFaultPlan(options.faults);
      Stopwatch w;
      generator->Reset(sim.map(), scenario.start, scenario.goal);
      generator_reset_time_s = w.Seconds();
      if (options.record_trace) global_path = generator->GlobalPath();
    }
    VelocityCommand command;
    while (!sim.done()) {
      const int k = sim.step_index();
      if (generator && k % waypoint_every == 0) {
        const WaypointQuery& query = sim.ObserveForGenerator();
        if (options.stuck_after_s > 0.0) watch_progress(query);
        if (sim.done()) break;
        sim.ApplyWaypointReport(generator->Update(query));
        if (sim.done()) break;
      }
      if (k % local_every == 0) {
        Stopwatch w;
        command = local_planner->Act(sim.Observe());
        const double seconds = w.Seconds();
        sim.RecordLocalPlanningTime(seconds,
                                    options.record_trace ? local_planner->Explain() : std::string());
      }
      sim.StepPhysics(command);
    }
  };
  if (options.catch_planner_exceptions) {
    try {
      run();
    } catch (const std::exception& e) {
      sim.Abort(EpisodeStatus::kPlannerError, std::string("planner threw: ") + e.what());
    }
  } else {
    run();
  }
  EpisodeResult result = sim.TakeResult();
  result.generator = generator_name;
  result.local_planner = local_name;
  result.timings.generator_reset_time_s = generator_reset_time_s;
  result.timings.episode_wall_time_s = episode_watch.Seconds();
  result.stuck_events = std::move(stuck_events);
  if (options.record_trace) result.trace.global_path = std::move(global_path);
  return result;
}

// ---------------------------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------------------------

namespace {

nlohmann::ordered_json SummaryJson(const Summary& s) {
  nlohmann::ordered_json j;
  j["count"] = s.count;
  j["mean"] = s.mean;
  j["p50"] = s.p50;
  j["p95"] = s.p95;
  j["max"] = s.max;
  return j;
}

/// Finite numbers as numbers; +-inf and NaN as null (JSON has no infinities).
nlohmann::ordered_json Number(double x) {
  if (!std::isfinite(x)) return nullptr;
  return x;
}

}  // namespace

std::string EpisodeResultToJson(const EpisodeResult& r, bool include_timings, int indent) {
  nlohmann::ordered_json j;
  j["format"] = "stwp-episode-1";
  j["scenario"] = r.scenario;
  j["generator"] = r.generator;
  j["local_planner"] = r.local_planner;
  j["seed"] = r.seed;
  j["status"] = ToString(r.status);
  j["message"] = r.message;
  j["success"] = r.success;
  j["success_lt3"] = r.success_lt3;
  j["reached_goal"] = r.reached_goal;
  j["collisions"] = r.collisions;
  j["wall_collisions"] = r.wall_collisions;
  j["obstacle_collisions"] = r.obstacle_collisions;
  j["time"] = r.time;
  j["time_to_goal"] = r.time_to_goal ? Number(*r.time_to_goal) : nullptr;
  j["path_length"] = r.path_length;
  j["min_clearance"] = Number(r.min_clearance);
  j["min_wall_clearance"] = Number(r.min_wall_clearance);
  j["min_obstacle_clearance"] = Number(r.min_obstacle_clearance);
  j["final_distance_to_goal"] = r.final_distance_to_goal;
  j["subgoal_count"] = r.subgoal_count;
  j["global_replans"] = r.global_replans;
  j["mid_replans"] = r.mid_replans;
  j["generator_failures"] = r.generator_failures;
  j["generator_calls"] = r.generator_calls;
  j["local_calls"] = r.local_calls;
  j["physics_steps"] = r.physics_steps;
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const CollisionEvent& e : r.collision_events) {
    nlohmann::ordered_json ev;
    ev["time"] = e.time;
    ev["x"] = e.position.x();
    ev["y"] = e.position.y();
    ev["source"] = ToString(e.source);
    ev["index"] = e.index;
    ev["distance"] = e.distance;
    events.push_back(ev);
  }
  j["collision_events"] = events;
  nlohmann::ordered_json stuck = nlohmann::ordered_json::array();
  for (const StuckEvent& e : r.stuck_events) {
    nlohmann::ordered_json ev;
    ev["time"] = e.time;
    ev["x"] = e.position.x();
    ev["y"] = e.position.y();
    ev["distance_to_goal"] = e.distance_to_goal;
    ev["since_progress_s"] = e.since_progress_s;
    ev["reaction"] = e.reaction;
    stuck.push_back(ev);
  }
  j["stuck_events"] = stuck;
  j["max_still_s"] = r.max_still_s;
  j["frozen"] = r.frozen;
  j["wall_clock_caps"] = r.wall_clock_caps;
  nlohmann::ordered_json fallbacks = nlohmann::ordered_json::object();
  for (const auto& [kind, count] : r.fallbacks) fallbacks[kind] = count;
  j["fallbacks"] = fallbacks;
  nlohmann::ordered_json fallback_events = nlohmann::ordered_json::array();
  for (const FallbackEvent& e : r.fallback_events) {
    fallback_events.push_back({{"time", e.time}, {"kind", e.kind}, {"reason", e.reason}});
  }
  j["fallback_events"] = fallback_events;
  if (!r.faults.empty()) {
    nlohmann::ordered_json faults = nlohmann::ordered_json::array();
    for (const Fault& f : r.faults.faults) faults.push_back(f.Describe());
    j["faults"] = faults;
  }
  if (include_timings) {
    nlohmann::ordered_json t;
    t["global"] = SummaryJson(r.timings.global);
    t["frontend"] = SummaryJson(r.timings.frontend);
    t["backend"] = SummaryJson(r.timings.backend);
    t["generator"] = SummaryJson(r.timings.generator);
    t["local"] = SummaryJson(r.timings.local);
    t["generator_reset_time_s"] = r.timings.generator_reset_time_s;
    t["episode_wall_time_s"] = r.timings.episode_wall_time_s;
    t["simulator_wall_time_s"] = r.timings.simulator_wall_time_s;
    j["timings"] = t;
  }
  return j.dump(indent);
}

}  // namespace stwp
