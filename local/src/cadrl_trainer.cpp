#include "stwp/local/cadrl_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <utility>

#include "stwp/core/random.hpp"
#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

/// A state as the robot saw it.
struct Snapshot {
  CadrlSelf self;
  std::vector<Obstacle> others;
};

Snapshot Capture(const LocalObservation& obs, std::uint32_t feature_set) {
  return {CadrlSelfFromObservation(obs, feature_set), obs.obstacles};
}

/// A joint state of either feature set (no heap allocation).
using Features = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kCadrlMaxFeatures, 1>;

/// Fixed-capacity memory of (joint state, value target), oldest overwritten first.
class ReplayMemory {
 public:
  explicit ReplayMemory(int capacity) : capacity_(static_cast<std::size_t>(capacity)) {}
  void Push(const Features& x, double y) {
    if (x_.size() < capacity_) {
      x_.push_back(x);
      y_.push_back(y);
    } else {
      x_[next_] = x;
      y_[next_] = y;
      next_ = (next_ + 1) % capacity_;
    }
  }
  std::size_t size() const { return x_.size(); }
  void Sample(int n, std::mt19937_64* rng, Eigen::MatrixXd* x, Eigen::RowVectorXd* y) const {
    x->resize(x_.front().size(), n);
    y->resize(n);
    for (int i = 0; i < n; ++i) {
      const std::size_t k = UniformIndex(*rng, x_.size());
      x->col(i) = x_[k];
      (*y)(i) = y_[k];
    }
  }

 private:
  std::size_t capacity_;
  std::size_t next_ = 0;
  std::vector<Features> x_;
  std::vector<double> y_;
};

Features PairFeatures(const CadrlSelf& self, const Obstacle& other, std::uint32_t feature_set) {
  Features f(CadrlFeatureCount(feature_set));
  CadrlJointState(self, other, f.data(), feature_set);
  return f;
}

/// The joint state that sets min_i V under `policy` (dummy without neighbours).
Features WorstPair(const CadrlPolicy& policy, const Snapshot& s) {
  int argmin = -1;
  policy.StateValue(s.self, s.others, &argmin);
  return PairFeatures(
      s.self, argmin < 0 ? CadrlDummyAgent(s.self) : s.others[static_cast<std::size_t>(argmin)],
      policy.feature_set());
}

double TrainBatches(ValueNetwork* net, AdamOptimizer* adam, const ReplayMemory& memory, int batches,
                    int batch_size, std::mt19937_64* rng) {
  if (memory.size() == 0 || batches <= 0) return 0.0;
  Eigen::MatrixXd x;
  Eigen::RowVectorXd y;
  NetworkGradient g;
  double loss = 0.0;
  for (int b = 0; b < batches; ++b) {
    memory.Sample(batch_size, rng, &x, &y);
    loss += net->Loss(x, y, &g);
    adam->Step(g, net);
  }
  return loss / batches;
}

}  // namespace

RandomCrossingOptions CadrlTrainerOptions::DefaultIlScenes() {
  RandomCrossingOptions o;
  o.min_agents = 1;
  o.max_agents = 1;
  return o;
}

RandomCrossingOptions CadrlTrainerOptions::DefaultRlScenes() {
  RandomCrossingOptions o;
  o.min_agents = 2;
  o.max_agents = 6;
  o.min_agent_speed = 0.5;
  o.max_agent_speed = 1.2;
  return o;
}

OrcaPlannerOptions CadrlTrainerOptions::DefaultTeacher() {
  OrcaPlannerOptions o;
  // The agents never react to the robot, so the teacher takes all of the avoidance.
  o.obstacles_reactive = false;
  o.radius_margin = 0.15;
  return o;
}

CrossingWorldOptions CadrlTrainerOptions::DefaultWorld() { return CrossingWorldOptions(); }

bool CadrlTrainerOptions::IsValid(std::string* error) const {
  if (hidden.empty()) return Fail(error, "CadrlTrainerOptions::hidden.size", 0, ">= 1");
  for (int h : hidden) {
    if (h < 1 || h > 4096) return Fail(error, "CadrlTrainerOptions::hidden[]", h, "in [1, 4096]");
  }
  if (!NestedValid(policy, "CadrlTrainerOptions", "policy", error)) return false;
  if (episodes_il < 0) return Fail(error, "CadrlTrainerOptions::episodes_il", episodes_il, ">= 0");
  if (episodes_rl < 0) return Fail(error, "CadrlTrainerOptions::episodes_rl", episodes_rl, ">= 0");
  if (episodes_il == 0 && episodes_rl == 0) {
    return Fail(error, "CadrlTrainerOptions::episodes_il + episodes_rl", 0, ">= 1");
  }
  if (!NestedValid(il_scenes, "CadrlTrainerOptions", "il_scenes", error) ||
      !NestedValid(rl_scenes, "CadrlTrainerOptions", "rl_scenes", error) ||
      !NestedValid(teacher, "CadrlTrainerOptions", "teacher", error)) {
    return false;
  }
  if (il_epochs < 0) return Fail(error, "CadrlTrainerOptions::il_epochs", il_epochs, ">= 0");
  if (!(il_learning_rate > 0.0 && std::isfinite(il_learning_rate))) {
    return Fail(error, "CadrlTrainerOptions::il_learning_rate", il_learning_rate, "> 0");
  }
  if (batch_size < 1) return Fail(error, "CadrlTrainerOptions::batch_size", batch_size, ">= 1");
  if (!(epsilon_start >= 0.0 && epsilon_start <= 1.0)) {
    return Fail(error, "CadrlTrainerOptions::epsilon_start", epsilon_start, "in [0, 1]");
  }
  if (!(epsilon_end >= 0.0 && epsilon_end <= 1.0)) {
    return Fail(error, "CadrlTrainerOptions::epsilon_end", epsilon_end, "in [0, 1]");
  }
  if (epsilon_decay_episodes < 1) {
    return Fail(error, "CadrlTrainerOptions::epsilon_decay_episodes", epsilon_decay_episodes,
                ">= 1");
  }
  if (replay_capacity < batch_size) {
    return Fail(error, "CadrlTrainerOptions::replay_capacity", replay_capacity, ">= batch_size");
  }
  if (batches_per_episode < 0) {
    return Fail(error, "CadrlTrainerOptions::batches_per_episode", batches_per_episode, ">= 0");
  }
  if (!(rl_learning_rate > 0.0 && std::isfinite(rl_learning_rate))) {
    return Fail(error, "CadrlTrainerOptions::rl_learning_rate", rl_learning_rate, "> 0");
  }
  if (target_update_episodes < 1) {
    return Fail(error, "CadrlTrainerOptions::target_update_episodes", target_update_episodes,
                ">= 1");
  }
  if (validation_every < 0) {
    return Fail(error, "CadrlTrainerOptions::validation_every", validation_every, ">= 0");
  }
  if (validation_episodes < 1) {
    return Fail(error, "CadrlTrainerOptions::validation_episodes", validation_episodes, ">= 1");
  }
  if (!NestedValid(validation_scene, "CadrlTrainerOptions", "validation_scene", error)) {
    return false;
  }
  if (!(free_space_fraction >= 0.0 && free_space_fraction <= 1.0)) {
    return Fail(error, "CadrlTrainerOptions::free_space_fraction", free_space_fraction,
                "in [0, 1]");
  }
  if (!(decision_period > 0.0 && decision_period <= 10.0)) {
    return Fail(error, "CadrlTrainerOptions::decision_period", decision_period, "in (0, 10]");
  }
  if (!(teacher_noise >= 0.0 && teacher_noise <= 1.0)) {
    return Fail(error, "CadrlTrainerOptions::teacher_noise", teacher_noise, "in [0, 1]");
  }
  if (CadrlFeatureCount(feature_set) == 0) {
    return Fail(error, "CadrlTrainerOptions::feature_set", feature_set,
                "2 (pairs only) or 3 (with the wall scan)");
  }
  if (!(corridor_fraction >= 0.0 && corridor_fraction <= 1.0)) {
    return Fail(error, "CadrlTrainerOptions::corridor_fraction", corridor_fraction, "in [0, 1]");
  }
  if (!NestedValid(corridor_scenes, "CadrlTrainerOptions", "corridor_scenes", error)) {
    return false;
  }
  if (!(training_sensing_range > 0.0)) {
    return Fail(error, "CadrlTrainerOptions::training_sensing_range", training_sensing_range,
                "> 0");
  }
  return true;
}

CadrlTrainingResult TrainCadrl(const CadrlTrainerOptions& options, const Budget& budget,
                               const std::function<void(const CadrlCurvePoint&)>& progress) {
  ValidateOrThrow(options, "<options>", "CadrlTrainerOptions");
  Stopwatch total;
  CadrlTrainingResult result;
  const auto emit = [&](CadrlCurvePoint p) {
    p.wall_time_s = total.Seconds();
    result.curve.push_back(p);
    if (progress) progress(p);
  };

  const CadrlOptions& po = options.policy;
  const double T = options.decision_period;
  const double discount = CadrlDiscount(T, options.world.robot.v_max, po.reward);
  const std::uint32_t fs = options.feature_set;
  const int num_features = CadrlFeatureCount(fs);
  std::vector<int> shape = {num_features};
  shape.insert(shape.end(), options.hidden.begin(), options.hidden.end());
  shape.push_back(1);
  ValueNetwork net(shape, fs);
  net.InitializeRandom(DeriveSeed(options.seed, 0, "cadrl-init"));
  std::mt19937_64 batch_rng = MakeRng(options.seed, 0, "cadrl-batches");
  ReplayMemory memory(options.replay_capacity);
  CrossingWorldOptions world_options = options.world;
  world_options.robot.sensing_range = options.training_sensing_range;
  CrossingWorld world(world_options);
  // A scene of the given kind, or (free_space_fraction of the time) the same without agents;
  // corridor_fraction of the episodes are corridor scenes instead (drawn from a stream of
  // their own, so that corridor_fraction 0 leaves every other draw as it was).
  const auto make_scene = [&](const RandomCrossingOptions& kind, int episode, const char* phase,
                              std::mt19937_64* rng) {
    std::mt19937_64 pick;
    bool corridor = false;
    if (options.corridor_fraction > 0.0) {
      pick = MakeRng(options.seed, static_cast<std::uint64_t>(episode),
                     std::string(phase) + "-corridor");
      corridor = UniformReal(pick, 0.0, 1.0) < options.corridor_fraction;
    }
    std::mt19937_64* source = corridor ? &pick : rng;
    const bool free = UniformReal(*source, 0.0, 1.0) < options.free_space_fraction;
    CrossingScene scene =
        corridor ? MakeCorridorCrossing(options.corridor_scenes, options.world.robot.radius, source)
                 : MakeRandomCrossing(kind, source);
    if (free) {
      scene.agents.clear();
      scene.scripts.clear();
    }
    return scene;
  };
  // The reward of one transition: a wall collision (possible near walls; the world ends the
  // episode at it) counts as a collision.
  const auto transition_reward = [&](double gap) {
    const EpisodeResult& r = world.result();
    return CadrlReward(r.wall_collisions > 0 ? -1.0 : gap, r.reached_goal, po.reward);
  };

  // ----- Imitation learning: ORCA demonstrations (or those of a trained CADRL network,
  // teacher_weights), value = discounted return.
  Stopwatch il_watch;
  const std::shared_ptr<const ValueNetwork> teacher_network =
      options.teacher_weights.empty() ? nullptr : LoadCadrlNetwork(options.teacher_weights);
  const CadrlPolicy action_set(std::make_shared<const ValueNetwork>(net), po);
  std::vector<Features> il_x;
  std::vector<double> il_y;
  int reached = 0;
  for (int e = 0; e < options.episodes_il; ++e) {
    std::mt19937_64 rng = MakeRng(options.seed, static_cast<std::uint64_t>(e), "il-scene");
    world.Reset(make_scene(options.il_scenes, e, "il-scene", &rng),
                DeriveSeed(options.seed, static_cast<std::uint64_t>(e), "il-episode"));
    OrcaPlanner orca_teacher(options.teacher);
    std::unique_ptr<CadrlPlanner> cadrl_teacher;
    if (teacher_network) cadrl_teacher = std::make_unique<CadrlPlanner>(teacher_network, po);
    LocalPlanner& teacher =
        cadrl_teacher ? static_cast<LocalPlanner&>(*cadrl_teacher) : orca_teacher;
    std::vector<Snapshot> states;
    std::vector<double> rewards;
    while (!world.done()) {
      const LocalObservation& obs = world.Observe();
      states.push_back(Capture(obs, fs));
      VelocityCommand cmd = teacher.Act(obs);
      if (options.teacher_noise > 0.0 && UniformReal(rng, 0.0, 1.0) < options.teacher_noise) {
        const std::vector<CadrlAction> actions =
            action_set.Actions(UnicycleFromObservation(obs), obs.params);
        const CadrlAction& a = actions[UniformIndex(rng, actions.size())];
        cmd = VelocityCommand();
        cmd.v = a.v;
        cmd.omega = a.omega;
      }
      rewards.push_back(transition_reward(world.Advance(cmd, T)));
    }
    const EpisodeResult& r = world.result();
    reached += r.reached_goal ? 1 : 0;
    // A timeout has no defined return without a value estimate: such demonstrations are
    // dropped. Goals and collisions end the return.
    if (!r.reached_goal && r.collisions == 0) continue;
    ++result.il_demonstrations_kept;
    double ret = 0.0;
    std::vector<double> returns(rewards.size());
    for (std::size_t t = rewards.size(); t-- > 0;) {
      ret = rewards[t] + (t + 1 < rewards.size() ? discount * ret : 0.0);
      returns[t] = ret;
    }
    for (std::size_t t = 0; t < states.size(); ++t) {
      const Snapshot& s = states[t];
      // The network learns what the free-space value misses.
      const double y = returns[t] - CadrlFreeSpaceValue(s.self, po.goal_tolerance, po.reward);
      if (s.others.empty()) {
        il_x.push_back(PairFeatures(s.self, CadrlDummyAgent(s.self), fs));
        il_y.push_back(y);
      }
      for (const Obstacle& o : s.others) {
        il_x.push_back(PairFeatures(s.self, o, fs));
        il_y.push_back(y);
      }
    }
  }
  result.il_samples = static_cast<int>(il_x.size());
  result.il_teacher_success =
      options.episodes_il > 0 ? static_cast<double>(reached) / options.episodes_il : 0.0;
  {
    CadrlCurvePoint p;
    p.phase = "il-data";
    p.step = options.episodes_il;
    p.success_rate = result.il_teacher_success;
    emit(p);
  }
  // Input normalisation from the demonstrations; a feature constant in them is switched off
  // (scale 0) so that the untrained weights behind it can never act.
  if (!il_x.empty()) {
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(num_features);
    Eigen::VectorXd sq = Eigen::VectorXd::Zero(num_features);
    for (const Features& x : il_x) mean += x;
    mean /= static_cast<double>(il_x.size());
    for (const Features& x : il_x) sq += (x - mean).cwiseAbs2();
    Eigen::VectorXd scale(num_features);
    for (int i = 0; i < num_features; ++i) {
      const double sd = std::sqrt(sq(i) / static_cast<double>(il_x.size()));
      scale(i) = sd > 1e-6 ? 1.0 / sd : 0.0;
    }
    net.SetInputNormalization(mean, scale);
  }
  AdamOptions il_adam_options;
  il_adam_options.learning_rate = options.il_learning_rate;
  AdamOptimizer il_adam(net, il_adam_options);
  {
    std::vector<std::size_t> order(il_x.size());
    std::iota(order.begin(), order.end(), 0);
    Eigen::MatrixXd x;
    Eigen::RowVectorXd y;
    NetworkGradient g;
    for (int epoch = 0; epoch < options.il_epochs && !il_x.empty(); ++epoch) {
      std::shuffle(order.begin(), order.end(), batch_rng);
      double loss = 0.0;
      int batches = 0;
      for (std::size_t b = 0; b < order.size(); b += options.batch_size) {
        const int n = static_cast<int>(std::min<std::size_t>(options.batch_size, order.size() - b));
        x.resize(num_features, n);
        y.resize(n);
        for (int i = 0; i < n; ++i) {
          x.col(i) = il_x[order[b + i]];
          y(i) = il_y[order[b + i]];
        }
        loss += net.Loss(x, y, &g);
        il_adam.Step(g, &net);
        ++batches;
      }
      CadrlCurvePoint p;
      p.phase = "il";
      p.step = epoch + 1;
      p.loss = batches > 0 ? loss / batches : 0.0;
      emit(p);
    }
  }
  if (options.keep_il_samples) {
    for (std::size_t i = 0; i < il_x.size(); ++i) memory.Push(il_x[i], il_y[i]);
  }
  il_x.clear();
  il_y.clear();
  result.il_time_s = il_watch.Seconds();

  // ----- Validation helper (model selection on the circle crossing, own seeds).
  double best_score = -2.0, best_time = 0.0;
  const auto validate = [&](int rl_episode, double epsilon) {
    if (options.validation_every <= 0) return;
    Stopwatch watch;
    CadrlPlanner planner(std::make_shared<const ValueNetwork>(net), po);
    const CrossingEvalSummary s = EvaluateCircleCrossing(
        &planner, options.validation_scene, CrossingWorldOptions(), options.validation_episodes,
        DeriveSeed(options.seed, 0, "validation"));
    CadrlCurvePoint p;
    p.phase = "validation";
    p.step = rl_episode;
    p.success_rate = s.success_rate;
    p.collision_rate = s.collision_rate;
    p.timeout_rate = s.timeout_rate;
    p.mean_time_to_goal = s.mean_time_to_goal;
    p.epsilon = epsilon;
    emit(p);
    // Collisions count twice: once as a missed success and once more on their own.
    double score = s.success_rate - s.collision_rate;
    if (options.corridor_fraction > 0.0) {
      // Trained for corridors too: selected on both, equally weighted.
      const CrossingEvalSummary c = EvaluateCorridorCrossing(
          &planner, options.corridor_scenes, CrossingWorldOptions(),
          options.validation_episodes, DeriveSeed(options.seed, 0, "validation-corridor"));
      CadrlCurvePoint q = p;
      q.phase = "validation-corridor";
      q.success_rate = c.success_rate;
      q.collision_rate = c.collision_rate;
      q.timeout_rate = c.timeout_rate;
      q.mean_time_to_goal = c.mean_time_to_goal;
      emit(q);
      score = 0.5 * (score + c.success_rate - c.collision_rate);
    }
    result.validation_time_s += watch.Seconds();
    if (score > best_score || (score == best_score && s.mean_time_to_goal < best_time)) {
      best_score = score;
      best_time = s.mean_time_to_goal;
      result.network = net;
      result.selected_at_episode = rl_episode;
      result.selected_validation_success = s.success_rate;
    }
  };
  validate(0, options.epsilon_start);

  // ----- Reinforcement learning.
  Stopwatch rl_watch;
  if (options.rl_sensing_range > 0.0) {
    CrossingWorldOptions rl_world = options.world;
    rl_world.robot.sensing_range = options.rl_sensing_range;
    world = CrossingWorld(rl_world);
  }
  AdamOptions rl_adam_options;
  rl_adam_options.learning_rate = options.rl_learning_rate;
  AdamOptimizer rl_adam(net, rl_adam_options);
  auto target = std::make_shared<const ValueNetwork>(net);
  int window = 0, win_success = 0, win_collision = 0, win_timeout = 0;
  double win_loss = 0.0, win_time = 0.0;
  for (int e = 0; e < options.episodes_rl; ++e) {
    if (budget.Exhausted(e)) {
      result.status = CadrlTrainingStatus::kBudgetEnded;
      result.message = "budget ended reinforcement learning after " + std::to_string(e) + " of " +
                       std::to_string(options.episodes_rl) + " episodes";
      break;
    }
    const double frac = std::min(1.0, static_cast<double>(e) / options.epsilon_decay_episodes);
    const double epsilon =
        options.epsilon_start + (options.epsilon_end - options.epsilon_start) * frac;
    std::mt19937_64 rng = MakeRng(options.seed, static_cast<std::uint64_t>(e), "rl-scene");
    world.Reset(make_scene(options.rl_scenes, e, "rl-scene", &rng),
                DeriveSeed(options.seed, static_cast<std::uint64_t>(e), "rl-episode"));
    const CadrlPolicy policy(std::make_shared<const ValueNetwork>(net), po);
    const CadrlPolicy target_policy(target, po);
    std::vector<Snapshot> states;
    std::vector<double> rewards;
    while (!world.done()) {
      const LocalObservation& obs = world.Observe();
      states.push_back(Capture(obs, fs));
      const CadrlDecision d = policy.Decide(obs, epsilon, &rng);
      VelocityCommand cmd;
      cmd.v = d.action.v;
      cmd.omega = d.action.omega;
      rewards.push_back(transition_reward(world.Advance(cmd, T)));
    }
    const EpisodeResult& r = world.result();
    const bool terminal = r.reached_goal || r.collisions > 0;
    const Snapshot final_state = Capture(world.Observe(), fs);
    for (std::size_t t = 0; t < states.size(); ++t) {
      double y = rewards[t];
      const bool last = t + 1 == states.size();
      if (!(last && terminal)) {
        const Snapshot& next = last ? final_state : states[t + 1];
        y += discount * target_policy.StateValue(next.self, next.others);
      }
      memory.Push(WorstPair(policy, states[t]),
                  y - CadrlFreeSpaceValue(states[t].self, po.goal_tolerance, po.reward));
    }
    const double loss = TrainBatches(&net, &rl_adam, memory, options.batches_per_episode,
                                     options.batch_size, &batch_rng);
    if ((e + 1) % options.target_update_episodes == 0) {
      target = std::make_shared<const ValueNetwork>(net);
    }
    ++result.rl_episodes_run;
    ++window;
    const bool success = r.success && r.collisions == 0;
    win_success += success;
    win_collision += r.collisions > 0;
    win_timeout += !success && r.collisions == 0;
    win_loss += loss;
    if (success && r.time_to_goal) win_time += *r.time_to_goal;
    if (window == 50 || e + 1 == options.episodes_rl) {
      CadrlCurvePoint p;
      p.phase = "rl";
      p.step = e + 1;
      p.loss = win_loss / window;
      p.success_rate = static_cast<double>(win_success) / window;
      p.collision_rate = static_cast<double>(win_collision) / window;
      p.timeout_rate = static_cast<double>(win_timeout) / window;
      p.mean_time_to_goal = win_success > 0 ? win_time / win_success : 0.0;
      p.epsilon = epsilon;
      emit(p);
      window = win_success = win_collision = win_timeout = 0;
      win_loss = win_time = 0.0;
    }
    if (options.validation_every > 0 && (e + 1) % options.validation_every == 0) {
      validate(e + 1, epsilon);
    }
  }
  result.rl_time_s = rl_watch.Seconds();
  result.final_network = net;
  if (result.network.empty()) {
    result.network = net;
    result.selected_at_episode = result.rl_episodes_run;
  }
  result.total_time_s = total.Seconds();
  return result;
}

}  // namespace stwp
