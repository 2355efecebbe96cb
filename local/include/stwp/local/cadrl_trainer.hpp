#pragma once
// Training of the CADRL value network (SPEC §6): imitation of ORCA demonstrations, then
// value-based reinforcement learning with epsilon-greedy exploration, experience replay and
// a target network, on random crossing scenes of the core Simulator (CrossingWorld).
//
// Value targets. A recorded transition (s_t, r_t, s_t+1) of duration T = lookahead_time has
//   IL: y_t = sum_k gamma^((t_k - t) v_pref) r_k over the demonstration (its return);
//   RL: y_t = r_t + gamma^(T v_pref) min_i V_target(s_t+1, i)  (0 after a terminal step).
// Each state gives one joint-state sample: with the robot's worst neighbour under the
// current network (the one that sets min_i V), or the dummy agent when none is observed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stwp/core/budget.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/crossing.hpp"
#include "stwp/local/orca.hpp"
#include "stwp/local/value_network.hpp"

namespace stwp {

struct CadrlTrainerOptions {
  std::uint64_t seed = 1;                  ///< every random choice derives from it
  std::vector<int> hidden = {150, 100, 100};  ///< hidden layer sizes (SPEC: 150-100-100)
  CadrlOptions policy;                     ///< look-ahead, actions, rewards

  // --- Imitation learning (IL) on ORCA demonstrations.
  int episodes_il = 3000;                  ///< demonstration episodes
  RandomCrossingOptions il_scenes = DefaultIlScenes();
  OrcaPlannerOptions teacher = DefaultTeacher();
  int il_epochs = 30;                      ///< passes over the demonstration samples
  double il_learning_rate = 1e-3;          ///< Adam step size
  int batch_size = 100;

  // --- Reinforcement learning (RL).
  int episodes_rl = 1500;
  RandomCrossingOptions rl_scenes;         ///< 1-5 agents
  double epsilon_start = 0.5;              ///< exploration at the first RL episode
  double epsilon_end = 0.1;                ///< ... reached after epsilon_decay_episodes
  int epsilon_decay_episodes = 1000;
  int replay_capacity = 100000;            ///< transitions kept (oldest dropped)
  int batches_per_episode = 20;            ///< minibatch updates after each RL episode
  double rl_learning_rate = 1e-4;          ///< Adam step size
  int target_update_episodes = 50;         ///< target network copy period
  bool keep_il_samples = true;             ///< seed the replay memory with the IL samples

  // --- Validation (model selection) on the CrowdNav circle crossing, its own seeds.
  int validation_every = 250;              ///< RL episodes between validations (0 = never)
  int validation_episodes = 100;
  CircleCrossingOptions validation_scene;  ///< 5 agents, radius 4 (the test's protocol)

  CrossingWorldOptions world = DefaultWorld();

  static RandomCrossingOptions DefaultIlScenes();
  static OrcaPlannerOptions DefaultTeacher();
  static CrossingWorldOptions DefaultWorld();
  bool IsValid(std::string* error) const;
};

/// One line of the learning curve.
struct CadrlCurvePoint {
  std::string phase;       ///< "il-data", "il", "rl", "validation"
  int step = 0;            ///< IL epoch or RL episode (cumulative)
  double loss = 0.0;       ///< mean minibatch MSE over the step (IL, RL)
  double success_rate = 0.0, collision_rate = 0.0, timeout_rate = 0.0;
  double mean_time_to_goal = 0.0;
  double epsilon = 0.0;
  double wall_seconds = 0.0;  ///< since training started
};

enum class CadrlTrainingStatus {
  kCompleted,    ///< every episode and epoch ran
  kBudgetEnded,  ///< the budget's clock ended RL early (results depend on the machine)
};
const char* ToString(CadrlTrainingStatus status);

struct CadrlTrainingResult {
  CadrlTrainingStatus status = CadrlTrainingStatus::kCompleted;
  std::string message;
  ValueNetwork network;          ///< the selected network (best validation, else the last)
  ValueNetwork final_network;    ///< after the last RL episode
  int selected_at_episode = 0;   ///< RL episode of the selected network (0 = after IL)
  double selected_validation_success = 0.0;
  std::vector<CadrlCurvePoint> curve;
  int il_samples = 0, il_demonstrations_kept = 0, rl_episodes_run = 0;
  double il_teacher_success = 0.0;  ///< fraction of demonstrations that reached the goal
  double il_seconds = 0.0, rl_seconds = 0.0, validation_seconds = 0.0, total_seconds = 0.0;
};

/// Trains from scratch. `progress` (may be empty) receives every curve point as it is made.
/// Throws InputError when the options are invalid.
CadrlTrainingResult TrainCadrl(const CadrlTrainerOptions& options, const Budget& budget,
                               const std::function<void(const CadrlCurvePoint&)>& progress = {});

}  // namespace stwp
