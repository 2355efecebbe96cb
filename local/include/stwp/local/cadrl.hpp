#pragma once
// CADRL (Chen, Liu, Everett, How, "Decentralized non-communicating multiagent collision
// avoidance with deep reinforcement learning", ICRA 2017),
// docs/local.md#cadrl-chen-liu-everett-how-2017.
//
// A value network scores the robot-centric, goal-aligned joint state of the robot and ONE
// other agent; with several neighbours the state value is the worst case (minimum) over
// them. The value is V = V_free(robot) + network(joint state), where V_free is a closed-form
// free-space value (CadrlFreeSpaceValue) and the network learns the rest. The policy is a
// one-step look-ahead: for every action of a discrete set, propagate the robot
// (accel-limited unicycle, exactly as the simulator integrates it) and the others (constant
// velocity) for lookahead_time, and pick
//     argmax_a  R(s, a) + gamma^(lookahead_time * v_pref) * V(s'),
// where a collision or an arrival inside the look-ahead ends it with its reward discounted
// by when it happens. The network never sees walls: actions whose look-ahead (plus braking
// distance) comes closer to a wall than wall_clearance are rejected using the observation's
// StaticMap. Design, deviations and measurements: docs/local.md.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "stwp/core/grid_path.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/obstacle.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"
#include "stwp/local/value_network.hpp"

namespace stwp {

/// Identifier of the joint-state layout and value definition below, stored in weight files:
/// 2 = the 14 features of CadrlJointState, V = CadrlFreeSpaceValue + network.
constexpr std::uint32_t kCadrlFeatureSet = 2;
/// The goal-distance feature is clipped here [m]; beyond it the free-space term alone
/// carries the distance (the network never extrapolates in it).
constexpr double kCadrlMaxGoalDistanceFeature = 8.0;
/// Number of joint-state features.
constexpr int kCadrlFeatures = 14;
/// Feature set 3 = the 14 features of set 2 followed by a coarse range scan of the walls
/// around the robot (CadrlSelf::wall_range): a network that sees the walls it is among.
constexpr std::uint32_t kCadrlWallFeatureSet = 3;
/// Rays of the scan, evenly spaced, ray 0 towards the goal, counter-clockwise.
constexpr int kCadrlWallRays = 8;
/// Rays see walls up to this far from the robot's centre [m]; beyond, the range is this.
constexpr double kCadrlWallRange = 3.0;
/// Features of the largest feature set.
constexpr int kCadrlMaxFeatures = kCadrlFeatures + kCadrlWallRays;
/// Input size of a network of `feature_set` (2 or 3); 0 for an unknown set.
int CadrlFeatureCount(std::uint32_t feature_set);

/// The robot part of a joint state (world frame).
struct CadrlSelf {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double yaw = 0.0;
  double radius = 0.3;
  double v_pref = 1.0;
  Vec2 goal = Vec2::Zero();
  double omega_max = 1.0;  ///< for the free-space value [rad/s]
  double a_max = 1.0;      ///< for the free-space value [m/s^2]
  /// Distance from the centre to the nearest wall along each scan ray (CadrlSenseWalls),
  /// capped at kCadrlWallRange; open space = all kCadrlWallRange. Feature set 3 only.
  std::array<double, kCadrlWallRays> wall_range = {kCadrlWallRange, kCadrlWallRange,
                                                   kCadrlWallRange, kCadrlWallRange,
                                                   kCadrlWallRange, kCadrlWallRange,
                                                   kCadrlWallRange, kCadrlWallRange};
};

/// Fills self->wall_range from the raw grid of `map`: along each ray from the centre, in the
/// goal-aligned frame of CadrlJointState (ray k at angle goal direction + 2 pi k /
/// kCadrlWallRays), the exact distance to the first blocked square (the outside of the grid
/// counts as blocked), capped at kCadrlWallRange. An empty map leaves the open-space ranges.
void CadrlSenseWalls(const StaticMap& map, CadrlSelf* self);

/// The joint state in the robot-centric frame whose x axis points from the robot to its goal:
///  0 distance to goal (clipped at kCadrlMaxGoalDistanceFeature), 1 v_pref, 2-3 robot velocity, 4
///  robot radius, 5-6 cos/sin of the robot heading, 7-8 other's position relative to the robot,
///  9-10 other's velocity, 11 other's radius, 12 combined radius, 13 centre distance; with
///  feature set 3 (kCadrlWallFeatureSet) then 14-21 the wall ranges of self.wall_range.
/// `out` receives CadrlFeatureCount(feature_set) values.
template <typename Scalar>
void CadrlJointState(const CadrlSelf& self, const Obstacle& other, Scalar* out,
                     std::uint32_t feature_set = kCadrlFeatureSet);

/// Stand-in neighbour when none is observed: stationary, far behind the robot (6 m opposite
/// its goal direction), so the network scores free-space motion. Training uses it too.
Obstacle CadrlDummyAgent(const CadrlSelf& self);

/// A command target: forward speed and turn rate, held for the look-ahead.
struct CadrlAction {
  double v = 0.0;
  double omega = 0.0;
};

/// Differential-drive state for propagation.
struct UnicycleState {
  Vec2 position = Vec2::Zero();
  double yaw = 0.0;
  double v = 0.0;      ///< signed forward speed
  double omega = 0.0;  ///< turn rate
};

/// Propagates like the simulator: per step the speed and turn rate move toward the targets
/// by at most a_max*step and alpha_max*step, then the arc is integrated exactly. `samples`
/// (may be null) receives the position after every step. duration is rounded to steps.
UnicycleState PropagateUnicycle(const UnicycleState& start, const CadrlAction& action,
                                const RobotParams& params, double duration, double step,
                                std::vector<Vec2>* samples);

/// Reward and value-target constants (docs/local.md#cadrl-chen-liu-everett-how-2017, from the CADRL
/// paper).
struct CadrlRewardOptions {
  double gamma = 0.9;                ///< discount per metre at v_pref: gamma^(t * v_pref)
  double goal_reward = 1.0;          ///< reaching the (sub)goal
  double collision_reward = -0.25;   ///< surface gap below the collision margin
  double discomfort_distance = 0.2;  ///< gaps below this are penalised [m]
  double discomfort_offset = -0.1;   ///< reward -0.1 - gap/2 inside the discomfort band
  double discomfort_slope = -0.5;
  /// Gaps are measured beyond this margin [m]: the simulator counts a collision when the
  /// centre-to-surface distance is < radius + 0.05, so a "collision" here is gap < 0.05.
  double collision_margin = 0.05;
  bool IsValid(std::string* error) const;
};

/// Value of the robot's state with nobody around, gamma^(t_free v_pref), from an estimate of
/// the time a differential drive needs to reach the goal tolerance: turn in place through the
/// heading error at omega_max, drive the remaining distance at v_pref, plus the time lost
/// accelerating from the current speed along the goal direction. The network learns the
/// rest (V = this + network): what the other agent costs, and where this estimate is off.
double CadrlFreeSpaceValue(const CadrlSelf& self, double goal_tolerance,
                           const CadrlRewardOptions& reward);

/// Reward of one transition whose smallest surface gap (minus the margin) was `gap` [m].
double CadrlReward(double gap, bool reached_goal, const CadrlRewardOptions& options);
/// Discount over `seconds` at speed v_pref.
double CadrlDiscount(double seconds, double v_pref, const CadrlRewardOptions& options);

struct CadrlOptions {
  /// One-step look-ahead horizon [s]: each action is held this long. CrowdNav's holonomic
  /// robot uses 0.25 s; a differential drive with omega_max 1 rad/s and a_max 1 m/s^2 reaches
  /// almost the same states from every action in 0.25 s (a few cm apart), too close for the
  /// value network to rank, so we look 1.5 s ahead (docs/local.md).
  double lookahead_time = 1.5;
  /// Propagation step [s]; equal to the simulator's physics step.
  double propagation_step = 0.05;
  /// Speed targets f * v_pref for each f in [0, 1] (the simulator ramps to them at a_max).
  std::vector<double> speed_fractions = {0.0, 0.25, 0.5, 0.75, 1.0};
  /// Turn-rate targets: f * omega_max for each f.
  std::vector<double> omega_fractions = {-1.0, -0.5, -0.2, 0.0, 0.2, 0.5, 1.0};
  CadrlRewardOptions reward;
  /// The look-ahead counts as reaching the subgoal within this distance [m].
  double goal_tolerance = 0.5;
  /// Extra gap [m] that the look-ahead treats as a collision, on top of the reward's margin:
  /// a buffer for the error of the constant-velocity prediction of the others.
  double lookahead_safety_margin = 0.0;
  /// Only the nearest this many neighbours (by surface gap) enter the minimum.
  int max_neighbors = 10;
  /// Reject actions whose look-ahead or braking path has less wall clearance [m].
  double wall_clearance = 0.05;
  /// Act() reuses the previous decision until this much simulated time passed [s]; 0 =
  /// decide at every call.
  double decision_period = 0.0;
  /// A subgoal that is not the final goal (LocalObservation::subgoal_is_goal false) is a
  /// point to drive through, not to stop at: when it is closer than this [m], the decision
  /// is made for a goal this far from the robot in the subgoal's direction. The default
  /// exceeds what one look-ahead can reach at v_max 1 m/s plus the goal tolerance
  /// (1.5 m + 0.5 m), so no look-ahead "arrives" at an intermediate subgoal and the value never
  /// saturates there (otherwise stopping within goal_tolerance of it is as good as anything,
  /// and a generator that waits for the robot to come closer never advances). 0 = off.
  double pass_through_distance = 2.5;
  /// Stall recovery. The value only knows the straight line to the subgoal and walls only
  /// veto actions, so when every action toward the subgoal is vetoed (the line cuts a door
  /// jamb) stopping can be the best admissible action, and with nothing moving that is a
  /// fixed point. Stalled = walls rejected actions at the last decision and the robot has
  /// stayed within stall_distance [m] for stall_time [s], away from the final goal. Then, until
  /// the robot's disc sees the subgoal (the raw ESDF along the segment to it is at least
  /// params.radius + recovery_margin, or the robot's own ESDF distance when smaller) or for at
  /// most recovery_time [s], each decision is made for a "carrot" instead of the subgoal:
  /// the furthest point of the 8-connected shortest path to the subgoal on the inflated map
  /// that the disc sees, with never_stop (see Decide). stall_time 0 = off.
  double stall_time = 2.0;
  double stall_distance = 0.1;
  double recovery_margin = 0.1;
  double recovery_time = 10.0;

  bool IsValid(std::string* error) const;
};

/// What one decision did.
struct CadrlDecision {
  CadrlAction action;
  double q_value = 0.0;        ///< R + discount * V of the chosen action
  int num_actions = 0;         ///< candidate actions
  int num_wall_rejected = 0;   ///< rejected by the static-map check
  int num_neighbors_used = 0;  ///< neighbours in the minimum (0 = the dummy agent)
  bool explored = false;       ///< chosen at random (epsilon-greedy)
  bool wall_escape = false;    ///< every action was rejected: the one keeping the most
                               ///< clearance was taken
  bool recovery = false;       ///< the stall recovery turned instead of stopping
  UnicycleState predicted;     ///< robot state after the look-ahead
};

/// The look-ahead policy around a value network (shared, read-only).
class CadrlPolicy {
 public:
  /// Throws InputError when the options are invalid or the network is not of feature set
  /// kCadrlFeatureSet or kCadrlWallFeatureSet with CadrlFeatureCount inputs.
  CadrlPolicy(std::shared_ptr<const ValueNetwork> network, CadrlOptions options);

  /// Candidate actions from the current state.
  std::vector<CadrlAction> Actions(const UnicycleState& state, const RobotParams& params) const;

  /// One decision for `observation`. With probability epsilon (using *rng) a random
  /// admissible action is taken instead of the best one.
  /// With `never_stop` (the stall recovery, CadrlOptions::stall_time): when the chosen action
  /// is standing still (speed and turn-rate targets 0), turn in place at omega_max towards the
  /// subgoal instead, or away from the nearest wall when already facing it (within 0.2 rad).
  /// Turning in place never brings a disc robot closer to a wall.
  CadrlDecision Decide(const LocalObservation& observation, double epsilon = 0.0,
                       std::mt19937_64* rng = nullptr, bool never_stop = false) const;

  /// V = free-space value + min_i network over the nearest neighbours (or the dummy), and the
  /// index of the minimiser in `others` (-1 for the dummy). Used by trainers for targets.
  double StateValue(const CadrlSelf& self, const std::vector<Obstacle>& others,
                    int* argmin = nullptr) const;

  /// Indices of the neighbours that enter the minimum (nearest max_neighbors by gap).
  std::vector<int> SelectNeighbors(const CadrlSelf& self,
                                   const std::vector<Obstacle>& others) const;

  const CadrlOptions& options() const { return options_; }
  const ValueNetwork& network() const { return *network_; }
  /// The network's feature set (2, or 3 = with the wall scan).
  std::uint32_t feature_set() const { return feature_set_; }

 private:
  std::shared_ptr<const ValueNetwork> network_;
  CadrlOptions options_;
  std::uint32_t feature_set_ = kCadrlFeatureSet;
};

/// The robot part of the joint state from an observation; for feature set 3 with a map, the
/// wall scan too (the other sets never read it, so it is not computed for them).
CadrlSelf CadrlSelfFromObservation(const LocalObservation& observation,
                                   std::uint32_t feature_set = kCadrlFeatureSet);
/// Loads a CADRL weight file of either feature set (InputError naming the file otherwise).
std::shared_ptr<const ValueNetwork> LoadCadrlNetwork(const std::string& path);
/// The unicycle state of the observed robot (signed speed from the velocity and heading).
UnicycleState UnicycleFromObservation(const LocalObservation& observation);

/// Where the default weights (local/models/cadrl.bin under a data directory) are looked for,
/// in order (docs/local.md#where-the-default-weights-are-found): $STWP_DATA_DIR alone when
/// it is set; else the running program's prefix (<dir of the executable>/../share/stwp), the
/// install prefix configured at build time (<prefix>/share/stwp), the source tree.
std::vector<std::string> CadrlModelSearchPaths();
/// The first of CadrlModelSearchPaths() that is a file; InputError naming every path tried
/// when none is.
std::string DefaultCadrlModelPath();

/// CADRL as a local planner.
class CadrlPlanner : public LocalPlanner {
 public:
  /// Loads the weight file (InputError naming the file and the problem on failure).
  explicit CadrlPlanner(const std::string& weights_path = DefaultCadrlModelPath(),
                        CadrlOptions options = {});
  CadrlPlanner(std::shared_ptr<const ValueNetwork> network, CadrlOptions options);
  std::string name() const override { return "cadrl"; }
  void Reset(std::uint64_t seed) override;
  VelocityCommand Act(const LocalObservation& observation) override;
  /// The last decision: action targets, Q value, wall-vetoed actions of all, neighbours in
  /// the minimum, and the mode (wall escape, stall recovery).
  std::string Explain() const override;
  const CadrlDecision& last_decision() const { return last_; }
  /// In the stall recovery (CadrlOptions::stall_time): steering to the carrot.
  bool recovering() const { return recovering_; }
  const CadrlPolicy& policy() const { return policy_; }

 private:
  CadrlPolicy policy_;
  CadrlDecision last_;
  double last_time_ = -1e300;
  bool have_last_ = false;
  Vec2 stall_anchor_ = Vec2::Zero();  ///< where the robot was when it last moved
  double stall_since_ = 0.0;          ///< since when it has stayed within stall_distance
  bool recovering_ = false;           ///< in the stall recovery
  double recovery_since_ = 0.0;
  /// The stall recovery's grid path to the subgoal. A grid search depends only on the grid
  /// and on the cells of its start and goal, so the path is searched again only when the
  /// robot or the subgoal enters another cell (or the map changes); while the robot turns in
  /// place it is reused. Reset clears it.
  /// The carrot (see CadrlOptions::stall_time); `subgoal_hidden`: the caller knows the disc
  /// does not see the subgoal from `robot`. Reuses the last carrot when the robot, the
  /// subgoal, the radius and the map are the same (turning in place).
  Vec2 RecoveryCarrot(const StaticMap& map, const Vec2& robot, const Vec2& subgoal,
                      double radius, bool subgoal_hidden);
  Vec2 FindCarrot(const StaticMap& map, const Vec2& robot, const Vec2& subgoal, double radius,
                  bool subgoal_hidden);
  bool carrot_valid_ = false;
  const StaticMap* carrot_map_ = nullptr;
  Vec2 carrot_robot_ = Vec2::Zero(), carrot_subgoal_ = Vec2::Zero(), carrot_ = Vec2::Zero();
  double carrot_radius_ = 0.0;
  GridPathSearch recovery_search_;
  GridPathResult recovery_path_;
  const StaticMap* recovery_map_ = nullptr;  ///< the map recovery_path_ was searched on
  Vec2i recovery_from_ = Vec2i::Zero(), recovery_to_ = Vec2i::Zero();
};

}  // namespace stwp
