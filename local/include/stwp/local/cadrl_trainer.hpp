#pragma once
// Training of the CADRL value network (docs/local.md#training-stwp-train-cadrl): imitation of ORCA
// demonstrations, then value-based reinforcement learning with epsilon-greedy exploration,
// experience replay and a target network, on random crossing scenes of the core Simulator
// (CrossingWorld).
//
// Value targets. A recorded transition (s_t, r_t, s_t+1) of duration dt = decision_period has
//   IL: y_t = sum_k gamma^((t_k - t) v_pref) r_k over the demonstration (its return);
//   RL: y_t = r_t + gamma^(dt v_pref) min_i V_target(s_t+1, i)  (0 after a terminal step).
// The network is trained on y_t - CadrlFreeSpaceValue(s_t) (V = free-space value + network).
// IL: every observed neighbour (or the dummy) gives a sample with the state's target.
// RL: one sample per state, with the neighbour that sets min_i V under the current network
// (or the dummy agent when none is observed).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/crossing.hpp"
#include "stwp/local/orca.hpp"
#include "stwp/local/value_network.hpp"

namespace stwp {

struct CadrlTrainerOptions {
  std::uint64_t seed = 1;                     ///< every random choice derives from it
  std::vector<int> hidden = {150, 100, 100};  ///< hidden layer sizes (the CADRL paper: 150-100-100)
  CadrlOptions policy;                        ///< look-ahead, actions, rewards
  /// The teacher and the learner act (and transitions are recorded) every this many
  /// seconds; a multiple of the physics step. Shorter than the look-ahead.
  double decision_period = 0.25;

  // --- Imitation learning (IL) on ORCA demonstrations.
  int episodes_il = 3000;  ///< demonstration episodes
  RandomCrossingOptions il_scenes = DefaultIlScenes();
  OrcaPlannerOptions teacher = DefaultTeacher();
  /// Non-empty: the demonstrations come from this trained CADRL weight file (either feature
  /// set; its own look-ahead policy with `policy`'s options) instead of ORCA, e.g. the
  /// open-space model teaching the value of corridor states to a wall-aware network.
  std::string teacher_weights;
  /// Per decision, the teacher's command is replaced by a random action of the policy's set
  /// with this probability: demonstrations then visit states off the teacher's own path
  /// (their returns are those of the perturbed teacher).
  double teacher_noise = 0.2;
  int il_epochs = 30;              ///< passes over the demonstration samples
  double il_learning_rate = 1e-3;  ///< Adam step size
  int batch_size = 100;

  // --- Reinforcement learning (RL).
  int episodes_rl = 6000;
  RandomCrossingOptions rl_scenes = DefaultRlScenes();  ///< 2-6 agents at 0.5-1.2 m/s
  double epsilon_start = 0.5;                           ///< exploration at the first RL episode
  double epsilon_end = 0.1;  ///< ... reached after epsilon_decay_episodes
  int epsilon_decay_episodes = 4000;
  int replay_capacity = 100000;     ///< transitions kept (oldest dropped)
  int batches_per_episode = 20;     ///< minibatch updates after each RL episode
  double rl_learning_rate = 1e-4;   ///< Adam step size
  int target_update_episodes = 50;  ///< target network copy period
  bool keep_il_samples = true;      ///< seed the replay memory with the IL samples

  // --- Validation (model selection) on the CrowdNav circle crossing, its own seeds.
  int validation_every = 500;     ///< RL episodes between validations (0 = never)
  int validation_episodes = 200;  ///< the network with the best success - collision is kept
  CircleCrossingOptions validation_scene;  ///< 5 agents, radius 4 (the test's protocol)

  /// Fraction of IL and RL episodes with no agent at all: they teach the free-space value
  /// that the dummy agent stands for.
  double free_space_fraction = 0.2;
  /// The network's inputs: kCadrlFeatureSet (2, the committed model) = pairs only;
  /// kCadrlWallFeatureSet (3) = the pair features plus the robot's wall scan.
  std::uint32_t feature_set = kCadrlFeatureSet;
  /// Fraction of IL and RL episodes in corridor scenes (walls, crossing and triggered
  /// obstacles) instead of open-space crossings; with it > 0 validation (model selection)
  /// weighs the corridor scenes equally with the circle crossing. 0 = open space only (the
  /// committed model; docs/local.md has what corridor training gave so far).
  double corridor_fraction = 0.0;
  CorridorCrossingOptions corridor_scenes;
  /// Sensing range of the robot while training [m]. Larger than the deployed 3.5 m so that
  /// a pair's value target is the value of exactly that pair (an agent the robot cannot see
  /// yet would otherwise change the outcome of a state it is not part of). Deployed, agents
  /// out of range are replaced by the dummy, whose value is the free-space one.
  double training_sensing_range = 100.0;
  /// Sensing range during RL only [m]; <= 0 = training_sensing_range. Set to the deployed
  /// range, RL learns how much later agents are seen.
  double rl_sensing_range = 3.5;

  CrossingWorldOptions world = DefaultWorld();

  static RandomCrossingOptions DefaultIlScenes();
  static RandomCrossingOptions DefaultRlScenes();
  static OrcaPlannerOptions DefaultTeacher();
  static CrossingWorldOptions DefaultWorld();
  bool IsValid(std::string* error) const;
};

/// One line of the learning curve.
struct CadrlCurvePoint {
  std::string phase;  ///< "il-data", "il", "rl", "validation"
  int step = 0;       ///< IL epoch or RL episode (cumulative)
  double loss = 0.0;  ///< mean minibatch MSE over the step (IL, RL)
  double success_rate = 0.0, collision_rate = 0.0, timeout_rate = 0.0;
  double mean_time_to_goal = 0.0;
  double epsilon = 0.0;
  double wall_time_s = 0.0;  ///< since training started
};

enum class CadrlTrainingStatus {
  kCompleted,    ///< every episode and epoch ran
  kBudgetEnded,  ///< the budget's clock ended RL early (results depend on the machine)
};
/// The names of CadrlTrainingStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<CadrlTrainingStatus> kCadrlTrainingStatusNames[] = {
    {CadrlTrainingStatus::kCompleted, "completed"},
    {CadrlTrainingStatus::kBudgetEnded, "budget_ended"},
};
inline const char* ToString(CadrlTrainingStatus value) {
  return NameOf(kCadrlTrainingStatusNames, value);
}

struct CadrlTrainingResult {
  CadrlTrainingStatus status = CadrlTrainingStatus::kCompleted;
  std::string message;
  ValueNetwork network;         ///< the selected network (best validation success minus
                                ///< collision rate, else the last)
  ValueNetwork final_network;   ///< after the last RL episode
  int selected_at_episode = 0;  ///< RL episode of the selected network (0 = after IL)
  double selected_validation_success = 0.0;
  std::vector<CadrlCurvePoint> curve;
  int il_samples = 0, il_demonstrations_kept = 0, rl_episodes_run = 0;
  double il_teacher_success = 0.0;  ///< fraction of demonstrations that reached the goal
  double il_time_s = 0.0, rl_time_s = 0.0, validation_time_s = 0.0, total_time_s = 0.0;

  /// Every episode and epoch ran (kCompleted). A kBudgetEnded result still holds a usable
  /// network, trained on fewer episodes (`message` says how many).
  bool ok() const { return status == CadrlTrainingStatus::kCompleted; }
};

/// Trains from scratch. `progress` (may be empty) receives every curve point as it is made.
/// Throws InputError when the options are invalid.
CadrlTrainingResult TrainCadrl(const CadrlTrainerOptions& options, const Budget& budget,
                               const std::function<void(const CadrlCurvePoint&)>& progress = {});

}  // namespace stwp
