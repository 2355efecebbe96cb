#include "stwp/local/crossing.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>

#include "stwp/core/budget.hpp"
#include "stwp/core/random.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/sim/scenario.hpp"

namespace stwp {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSpawnTries = 1000;

/// The point `s` metres along the cycle a -> b -> a of a scripted agent (a for a zero leg).
Vec2 YoyoPoint(const Vec2& a, const Vec2& b, double s) {
  const Vec2 ab = b - a;
  const double leg = ab.norm();
  if (leg <= 0.0) return a;
  const double u = std::fmod(s, 2.0 * leg);
  return u <= leg ? Vec2(a + ab * (u / leg)) : Vec2(b - ab * ((u - leg) / leg));
}

// Places agents on a circle (CrowdNav's rejection sampling): a start is redrawn while it lies
// within the radii + gap of any placed start or goal (the robot's included).
void PlaceAgents(const Vec2& robot_start, const Vec2& robot_goal, double robot_radius,
                 double circle_radius, const std::vector<double>& speeds,
                 const std::vector<double>& radii, double noise, double gap, std::mt19937_64* rng,
                 std::vector<CrowdAgent>* out) {
  struct Placed {
    Vec2 start, goal;
    double radius;
  };
  std::vector<Placed> placed = {{robot_start, robot_goal, robot_radius}};
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const double speed = speeds[i], agent_radius = radii[i];
    Vec2 start = Vec2::Zero();
    for (int attempt = 0; attempt < kSpawnTries; ++attempt) {
      const double a = UniformReal(*rng, 0.0, 2.0 * kPi);
      start = circle_radius * Vec2(std::cos(a), std::sin(a)) +
              Vec2(UniformReal(*rng, -noise, noise), UniformReal(*rng, -noise, noise));
      bool clear = true;
      for (const Placed& p : placed) {
        const double min_dist = agent_radius + p.radius + gap;
        clear =
            clear && (start - p.start).norm() >= min_dist && (start - p.goal).norm() >= min_dist;
      }
      if (clear) break;
    }
    CrowdAgent agent;
    agent.disc.position = start;
    agent.goal = -start;
    agent.disc.radius = agent_radius;
    agent.preferred_speed = speed;
    agent.max_speed = speed;
    out->push_back(agent);
    placed.push_back({start, -start, agent_radius});
  }
}

}  // namespace

bool CircleCrossingOptions::IsValid(std::string* error) const {
  if (num_agents < 0) return Fail(error, "CircleCrossingOptions::num_agents", num_agents, ">= 0");
  if (!IsPositive(circle_radius)) {
    return Fail(error, "CircleCrossingOptions::circle_radius", circle_radius, "finite and > 0");
  }
  if (!IsPositive(agent_radius)) {
    return Fail(error, "CircleCrossingOptions::agent_radius", agent_radius, "finite and > 0");
  }
  if (!IsPositive(agent_speed)) {
    return Fail(error, "CircleCrossingOptions::agent_speed", agent_speed, "finite and > 0");
  }
  if (!(std::isfinite(position_noise) && position_noise >= 0.0)) {
    return Fail(error, "CircleCrossingOptions::position_noise", position_noise, ">= 0");
  }
  if (!(std::isfinite(spawn_gap) && spawn_gap >= 0.0)) {
    return Fail(error, "CircleCrossingOptions::spawn_gap", spawn_gap, ">= 0");
  }
  if (!robot_start.allFinite() || !robot_goal.allFinite()) {
    return Fail(error, "CircleCrossingOptions::robot_start", robot_start.x(), "finite");
  }
  if (!IsPositive(time_limit)) {
    return Fail(error, "CircleCrossingOptions::time_limit", time_limit, "finite and > 0");
  }
  if (!IsPositive(goal_tolerance)) {
    return Fail(error, "CircleCrossingOptions::goal_tolerance", goal_tolerance, "finite and > 0");
  }
  return true;
}

CrossingScene MakeCircleCrossing(const CircleCrossingOptions& options, std::mt19937_64* rng) {
  ValidateOrThrow(options, "<options>", "CircleCrossingOptions");
  CrossingScene scene;
  scene.start = options.robot_start;
  scene.goal = options.robot_goal;
  const Vec2 d = scene.goal - scene.start;
  scene.start_yaw = std::atan2(d.y(), d.x());
  scene.agents_avoid_each_other = options.agents_avoid_each_other;
  scene.time_limit = options.time_limit;
  scene.goal_tolerance = options.goal_tolerance;
  const std::vector<double> speeds(static_cast<std::size_t>(options.num_agents),
                                   options.agent_speed);
  const std::vector<double> radii(speeds.size(), options.agent_radius);
  PlaceAgents(scene.start, scene.goal, RobotParams().radius, options.circle_radius, speeds, radii,
              options.position_noise, options.spawn_gap, rng, &scene.agents);
  return scene;
}

bool RandomCrossingOptions::IsValid(std::string* error) const {
  if (min_agents < 0) return Fail(error, "RandomCrossingOptions::min_agents", min_agents, ">= 0");
  if (max_agents < min_agents) {
    return Fail(error, "RandomCrossingOptions::max_agents", max_agents, ">= min_agents");
  }
  if (!(IsPositive(min_radius) && max_radius >= min_radius && std::isfinite(max_radius))) {
    return Fail(error, "RandomCrossingOptions::max_radius", max_radius, ">= min_radius > 0");
  }
  if (!(IsPositive(min_agent_speed) && max_agent_speed >= min_agent_speed &&
        std::isfinite(max_agent_speed))) {
    return Fail(error, "RandomCrossingOptions::max_agent_speed", max_agent_speed,
                ">= min_agent_speed > 0");
  }
  if (!(IsPositive(min_agent_radius) && max_agent_radius >= min_agent_radius &&
        std::isfinite(max_agent_radius))) {
    return Fail(error, "RandomCrossingOptions::max_agent_radius", max_agent_radius,
                ">= min_agent_radius > 0");
  }
  if (!(std::isfinite(position_noise) && position_noise >= 0.0)) {
    return Fail(error, "RandomCrossingOptions::position_noise", position_noise, ">= 0");
  }
  if (!(std::isfinite(max_heading_offset) && max_heading_offset >= 0.0)) {
    return Fail(error, "RandomCrossingOptions::max_heading_offset", max_heading_offset, ">= 0");
  }
  if (!IsPositive(time_limit)) {
    return Fail(error, "RandomCrossingOptions::time_limit", time_limit, "finite and > 0");
  }
  if (!IsPositive(goal_tolerance)) {
    return Fail(error, "RandomCrossingOptions::goal_tolerance", goal_tolerance, "finite and > 0");
  }
  return true;
}

CrossingScene MakeRandomCrossing(const RandomCrossingOptions& options, std::mt19937_64* rng) {
  ValidateOrThrow(options, "<options>", "RandomCrossingOptions");
  CrossingScene scene;
  const double radius = UniformReal(*rng, options.min_radius, options.max_radius);
  const double a = UniformReal(*rng, 0.0, 2.0 * kPi);
  scene.start = radius * Vec2(std::cos(a), std::sin(a));
  scene.goal = -scene.start;
  scene.start_yaw = WrapAngle(
      a + kPi + UniformReal(*rng, -options.max_heading_offset, options.max_heading_offset));
  scene.agents_avoid_each_other = true;
  scene.time_limit = options.time_limit;
  scene.goal_tolerance = options.goal_tolerance;
  const int n = options.min_agents +
                static_cast<int>(UniformIndex(
                    *rng, static_cast<std::uint64_t>(options.max_agents - options.min_agents + 1)));
  std::vector<double> speeds, radii;
  for (int i = 0; i < n; ++i) {
    speeds.push_back(UniformReal(*rng, options.min_agent_speed, options.max_agent_speed));
    radii.push_back(UniformReal(*rng, options.min_agent_radius, options.max_agent_radius));
  }
  PlaceAgents(scene.start, scene.goal, RobotParams().radius, radius, speeds, radii,
              options.position_noise, 0.2, rng, &scene.agents);
  return scene;
}

bool CorridorCrossingOptions::IsValid(std::string* error) const {
  if (!(min_width >= 1.0 && max_width >= min_width && std::isfinite(max_width))) {
    return Fail(error, "CorridorCrossingOptions::min_width", min_width,
                ">= 1 and <= max_width (finite)");
  }
  if (!(min_length >= 4.0 && max_length >= min_length && max_length <= 200.0)) {
    return Fail(error, "CorridorCrossingOptions::min_length", min_length,
                ">= 4 and <= max_length <= 200");
  }
  if (min_crossers < 0 || max_crossers < min_crossers || max_crossers > 50) {
    return Fail(error, "CorridorCrossingOptions::max_crossers", max_crossers,
                ">= min_crossers >= 0, <= 50");
  }
  if (!(IsPositive(min_speed) && max_speed >= min_speed && std::isfinite(max_speed))) {
    return Fail(error, "CorridorCrossingOptions::max_speed", max_speed, ">= min_speed > 0");
  }
  if (!(IsPositive(min_agent_radius) && max_agent_radius >= min_agent_radius &&
        2.0 * max_agent_radius < min_width)) {
    return Fail(error, "CorridorCrossingOptions::max_agent_radius", max_agent_radius,
                ">= min_agent_radius > 0 and a diameter below min_width");
  }
  if (!(trigger_fraction >= 0.0 && trigger_fraction <= 1.0)) {
    return Fail(error, "CorridorCrossingOptions::trigger_fraction", trigger_fraction, "in [0, 1]");
  }
  if (!IsPositive(trigger_range)) {
    return Fail(error, "CorridorCrossingOptions::trigger_range", trigger_range, "finite and > 0");
  }
  if (!(std::isfinite(max_leg_skew) && max_leg_skew >= 0.0)) {
    return Fail(error, "CorridorCrossingOptions::max_leg_skew", max_leg_skew, ">= 0");
  }
  if (!(along_fraction >= 0.0 && along_fraction <= 1.0)) {
    return Fail(error, "CorridorCrossingOptions::along_fraction", along_fraction, "in [0, 1]");
  }
  if (max_doors < 0 || max_doors > 20) {
    return Fail(error, "CorridorCrossingOptions::max_doors", max_doors, "in [0, 20]");
  }
  if (!(std::isfinite(max_heading_offset) && max_heading_offset >= 0.0)) {
    return Fail(error, "CorridorCrossingOptions::max_heading_offset", max_heading_offset, ">= 0");
  }
  if (!(resolution >= 0.01 && resolution <= 0.2)) {
    return Fail(error, "CorridorCrossingOptions::resolution", resolution, "in [0.01, 0.2]");
  }
  if (!IsPositive(time_limit)) {
    return Fail(error, "CorridorCrossingOptions::time_limit", time_limit, "finite and > 0");
  }
  if (!IsPositive(goal_tolerance)) {
    return Fail(error, "CorridorCrossingOptions::goal_tolerance", goal_tolerance,
                "finite and > 0");
  }
  return true;
}

CrossingScene MakeCorridorCrossing(const CorridorCrossingOptions& options, double robot_radius,
                                   std::mt19937_64* rng) {
  ValidateOrThrow(options, "<options>", "CorridorCrossingOptions");
  const double w = UniformReal(*rng, options.min_width, options.max_width);
  const double length = UniformReal(*rng, options.min_length, options.max_length);
  const double res = options.resolution;
  // The corridor is [0, length] x [-w/2, w/2]; recesses reach up to 3 m beyond its walls;
  // a 0.5 m wall ring closes everything.
  const double depth_max = 3.0, ring = 0.5;
  const Vec2 origin(-ring, -0.5 * w - depth_max - ring);
  const int nx = static_cast<int>(std::ceil((length + 2.0 * ring) / res));
  const int ny = static_cast<int>(std::ceil((w + 2.0 * depth_max + 2.0 * ring) / res));
  OccupancyGrid grid(nx, ny, res, origin, Cell::kOccupied);
  const auto carve = [&grid](const Vec2& lo, const Vec2& hi) {
    grid.FillPolygon({lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())}, Cell::kFree);
  };
  carve(Vec2(0.0, -0.5 * w), Vec2(length, 0.5 * w));
  const int doors = static_cast<int>(UniformIndex(*rng, static_cast<std::uint64_t>(options.max_doors + 1)));
  for (int i = 0; i < doors; ++i) {
    const double dw = UniformReal(*rng, 0.9, 1.5), depth = UniformReal(*rng, 1.0, depth_max);
    const double x0 = UniformReal(*rng, 1.0, std::max(1.0, length - 1.0 - dw));
    const bool up = UniformReal(*rng, 0.0, 1.0) < 0.5;
    if (up) {
      carve(Vec2(x0, 0.5 * w - res), Vec2(x0 + dw, 0.5 * w + depth));
    } else {
      carve(Vec2(x0, -0.5 * w - depth), Vec2(x0 + dw, -0.5 * w + res));
    }
  }
  CrossingScene scene;
  scene.map = StaticMap::Build(std::move(grid), robot_radius);
  const double margin = robot_radius + 0.15;
  const double half = 0.5 * w - margin;
  scene.start = Vec2(UniformReal(*rng, margin, margin + 0.7), UniformReal(*rng, -half, half));
  scene.goal = Vec2(length - margin, UniformReal(*rng, -half, half));
  const Vec2 d = scene.goal - scene.start;
  scene.start_yaw = WrapAngle(std::atan2(d.y(), d.x()) + UniformReal(*rng, -options.max_heading_offset,
                                                                     options.max_heading_offset));
  scene.time_limit = options.time_limit;
  scene.goal_tolerance = options.goal_tolerance;
  scene.agents_avoid_each_other = false;
  const auto add = [&](const Vec2& a, const Vec2& b, double radius, double speed, double trigger,
                       double phase) {
    // The agent's position at the start must leave the robot room.
    const double u = std::fmod(phase, 2.0 * (b - a).norm());
    const Vec2 at = trigger > 0.0 ? a : YoyoPoint(a, b, u);
    if ((at - scene.start).norm() < robot_radius + radius + 1.0) return;
    CrowdAgent agent;
    agent.disc.position = at;
    agent.goal = b;
    agent.disc.radius = radius;
    agent.preferred_speed = speed;
    agent.max_speed = speed;
    scene.agents.push_back(agent);
    scene.scripts.push_back({a, b, trigger, trigger > 0.0 ? 0.0 : u});
  };
  const int crossers =
      options.min_crossers +
      static_cast<int>(UniformIndex(
          *rng, static_cast<std::uint64_t>(options.max_crossers - options.min_crossers + 1)));
  for (int i = 0; i < crossers; ++i) {
    const double radius = UniformReal(*rng, options.min_agent_radius, options.max_agent_radius);
    const double speed = UniformReal(*rng, options.min_speed, options.max_speed);
    // Leg middles spread over the corridor, away from the robot's start.
    const double xc = UniformReal(*rng, 2.0, length - 1.0);
    const double skew = UniformReal(*rng, -options.max_leg_skew, options.max_leg_skew);
    const double yw = 0.5 * w - radius - 0.02;
    Vec2 a(xc - 0.5 * skew, -yw), b(xc + 0.5 * skew, yw);
    if (UniformReal(*rng, 0.0, 1.0) < 0.5) std::swap(a, b);
    const bool triggered = UniformReal(*rng, 0.0, 1.0) < options.trigger_fraction;
    const double phase = UniformReal(*rng, 0.0, 2.0 * (b - a).norm());
    add(a, b, radius, speed, triggered ? options.trigger_range : 0.0, phase);
  }
  if (UniformReal(*rng, 0.0, 1.0) < options.along_fraction) {
    const double radius = UniformReal(*rng, options.min_agent_radius, options.max_agent_radius);
    const double speed = UniformReal(*rng, options.min_speed, std::min(options.max_speed, 0.8));
    const double yw = 0.5 * w - radius - 0.02;
    const double y = UniformReal(*rng, -yw, yw);
    const Vec2 a(length - 1.0, y), b(std::min(2.5, length - 2.0), y);
    add(a, b, radius, speed, 0.0, UniformReal(*rng, 0.0, 2.0 * (a - b).norm()));
  }
  return scene;
}

SimOptions CrossingWorldOptions::DefaultSim() {
  SimOptions sim;
  sim.stop_after_collisions = 1;
  return sim;
}

CrossingWorld::CrossingWorld(CrossingWorldOptions options)
    : options_(std::move(options)), sim_(options_.sim) {
  const double h = options_.map_half_size;
  const double res = 0.1;
  const int cells = static_cast<int>(std::ceil(2.0 * h / res));
  OccupancyGrid grid(cells, cells, res, Vec2(-h, -h), Cell::kFree);
  map_ = StaticMap::Build(std::move(grid), options_.robot.radius);
}

void CrossingWorld::Reset(const CrossingScene& scene, std::uint64_t seed) {
  scene_ = scene;
  Scenario s;
  s.name = "circle-crossing";
  s.start = scene.start;
  s.start_yaw = scene.start_yaw;
  s.goal = scene.goal;
  s.robot = options_.robot;
  s.time_limit = scene.time_limit;
  s.goal_tolerance = scene.goal_tolerance;
  s.seed = seed;
  sim_.Reset(s, scene.map ? scene.map : map_, seed);
  crowd_ = scene.agents;
  for (const CrowdAgent& a : crowd_) sim_.AddAgent(a.disc.position, a.disc.velocity, a.disc.radius);
  travelled_.clear();
  for (const AgentScript& script : scene.scripts)
    travelled_.push_back(script.trigger_range > 0.0 ? -1.0 : script.phase);
}

void CrossingWorld::StepCrowd() {
  for (std::size_t i = 0; i < crowd_.size(); ++i) crowd_[i].disc = sim_.agent(static_cast<int>(i));
  const double dt = options_.sim.physics_dt;
  std::vector<Vec2> next;
  if (!scene_.scripts.empty()) {
    // Scripted walkers: the velocity that lands each on its a-b-a cycle point after dt.
    const Vec2 robot = sim_.robot().position;
    for (std::size_t i = 0; i < crowd_.size(); ++i) {
      const AgentScript& script = scene_.scripts[i];
      double& s = travelled_[i];
      if (s < 0.0) {
        if ((robot - 0.5 * (script.a + script.b)).norm() > script.trigger_range) {
          next.push_back(Vec2::Zero());
          continue;
        }
        s = 0.0;
      }
      s += crowd_[i].preferred_speed * dt;
      next.push_back((YoyoPoint(script.a, script.b, s) - crowd_[i].disc.position) / dt);
    }
  } else if (scene_.agents_avoid_each_other) {
    next = OrcaCrowdVelocities(crowd_, {}, nullptr, options_.crowd, dt);
  } else {
    for (const CrowdAgent& a : crowd_) {
      const Vec2 to_goal = a.goal - a.disc.position;
      const double dist = to_goal.norm();
      next.push_back(dist > options_.crowd.goal_tolerance
                         ? Vec2(to_goal / dist * std::min(a.preferred_speed, dist / dt))
                         : Vec2::Zero());
    }
  }
  for (std::size_t i = 0; i < crowd_.size(); ++i) {
    sim_.SetAgentVelocity(static_cast<int>(i), next[i]);
  }
}

double CrossingWorld::CurrentGap() const {
  const double r = sim_.robot_params().radius;
  const double margin = sim_.options().collision_distance - r;
  double gap = std::numeric_limits<double>::infinity();
  for (int i = 0; i < sim_.num_agents(); ++i) {
    const Obstacle& a = sim_.agent(i);
    gap = std::min(gap, (a.position - sim_.robot().position).norm() - a.radius - r - margin);
  }
  return gap;
}

double CrossingWorld::Advance(const VelocityCommand& command, double duration) {
  const int steps = std::max(1, static_cast<int>(std::lround(duration / options_.sim.physics_dt)));
  double gap = std::numeric_limits<double>::infinity();
  for (int k = 0; k < steps && !sim_.done(); ++k) {
    StepCrowd();
    sim_.StepPhysics(command);
    gap = std::min(gap, CurrentGap());
  }
  return gap;
}

namespace {

CrossingEvalSummary EvaluateScenes(
    LocalPlanner* planner, const std::function<CrossingScene(std::mt19937_64*)>& make_scene,
    const char* stream, const CrossingWorldOptions& world_options, int episodes,
    std::uint64_t seed) {
  if (planner == nullptr) throw InputError("<eval>", "planner", "null", "a planner is required");
  if (episodes < 1) {
    throw InputError("<eval>", "episodes", std::to_string(episodes), "must be >= 1");
  }
  Stopwatch total;
  CrossingWorld world(world_options);
  CrossingEvalSummary summary;
  summary.episodes = episodes;
  double act_seconds = 0.0;
  std::int64_t act_calls = 0;
  int successes = 0, collisions = 0, timeouts = 0;
  double sum_time = 0.0, sum_path = 0.0, sum_gap = 0.0;
  const double period = world_options.sim.local_period;
  const double margin = world_options.sim.collision_distance - world_options.robot.radius;
  for (int e = 0; e < episodes; ++e) {
    std::mt19937_64 rng = MakeRng(seed, static_cast<std::uint64_t>(e), stream);
    const CrossingScene scene = make_scene(&rng);
    world.Reset(scene, DeriveSeed(seed, static_cast<std::uint64_t>(e), "episode"));
    planner->Reset(DeriveSeed(seed, static_cast<std::uint64_t>(e), "planner"));
    double min_gap = world.CurrentGap();
    while (!world.done()) {
      Stopwatch watch;
      const VelocityCommand cmd = planner->Act(world.Observe());
      act_seconds += watch.Seconds();
      ++act_calls;
      if (!std::isfinite(cmd.v) || !std::isfinite(cmd.omega) || !cmd.velocity.allFinite()) {
        break;  // counted as neither success nor collision: a timeout-like failure
      }
      min_gap = std::min(min_gap, world.Advance(cmd, period));
    }
    const EpisodeResult& r = world.result();
    CrossingEpisodeOutcome o;
    o.episode = e;
    o.status = r.status;
    o.collision = r.collisions > 0;
    o.success = r.success && !o.collision;
    o.timeout = !o.success && !o.collision;
    o.time = r.time;
    o.time_to_goal = r.time_to_goal ? *r.time_to_goal : 0.0;
    o.path_length = r.path_length;
    o.min_gap = min_gap + margin;
    successes += o.success;
    collisions += o.collision;
    timeouts += o.timeout;
    if (o.success) {
      sum_time += o.time_to_goal;
      sum_path += o.path_length;
    }
    sum_gap += o.min_gap;
    summary.outcomes.push_back(o);
  }
  summary.success_rate = static_cast<double>(successes) / episodes;
  summary.collision_rate = static_cast<double>(collisions) / episodes;
  summary.timeout_rate = static_cast<double>(timeouts) / episodes;
  summary.mean_time_to_goal = successes > 0 ? sum_time / successes : 0.0;
  summary.mean_path_length = successes > 0 ? sum_path / successes : 0.0;
  summary.mean_min_gap = sum_gap / episodes;
  summary.wall_time_s = total.Seconds();
  summary.mean_act_time_s = act_calls > 0 ? act_seconds / static_cast<double>(act_calls) : 0.0;
  return summary;
}

}  // namespace

CrossingEvalSummary EvaluateCircleCrossing(LocalPlanner* planner,
                                           const CircleCrossingOptions& scene_options,
                                           const CrossingWorldOptions& world_options, int episodes,
                                           std::uint64_t seed) {
  ValidateOrThrow(scene_options, "<options>", "CircleCrossingOptions");
  return EvaluateScenes(
      planner, [&](std::mt19937_64* rng) { return MakeCircleCrossing(scene_options, rng); },
      "circle-crossing", world_options, episodes, seed);
}

CrossingEvalSummary EvaluateCorridorCrossing(LocalPlanner* planner,
                                             const CorridorCrossingOptions& scene_options,
                                             const CrossingWorldOptions& world_options,
                                             int episodes, std::uint64_t seed) {
  ValidateOrThrow(scene_options, "<options>", "CorridorCrossingOptions");
  return EvaluateScenes(
      planner,
      [&](std::mt19937_64* rng) {
        return MakeCorridorCrossing(scene_options, world_options.robot.radius, rng);
      },
      "corridor-crossing", world_options, episodes, seed);
}

}  // namespace stwp
