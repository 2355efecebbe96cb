#pragma once
// Optimal Reciprocal Collision Avoidance (van den Berg, Guy, Lin, Manocha, "Reciprocal n-body
// collision avoidance", ISRR 2011), written from the paper's geometry.
//
// Three uses (docs/local.md#orca-van-den-berg-guy-lin-manocha-2011): a LocalPlanner (OrcaPlanner),
// the teacher of CADRL's imitation phase, and a reactive crowd model (StepOrcaCrowd).
//
// Velocity space. Each neighbour induces a half-plane {x : n . (x - p) >= 0} of permitted
// velocities; the new velocity is the one nearest the preferred velocity inside all
// half-planes and the speed disc (2-D incremental linear program, paper §5.3). When no
// velocity satisfies every half-plane, the velocity that minimises the largest violation is
// taken instead (the paper's 3-D linear program).
#include <cstdint>
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/obstacle.hpp"
#include "stwp/core/occupancy_grid.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

/// Permitted velocities {x : normal . (x - point) >= 0}; `normal` has unit length.
struct VelocityHalfPlane {
  Vec2 point = Vec2::Zero();
  Vec2 normal = Vec2::UnitX();
  /// Signed distance of x inside the half-plane (negative = violated by that much).
  double Margin(const Vec2& x) const { return normal.dot(x - point); }
};

enum class VelocityLpStatus {
  kFeasible,  ///< every half-plane and the speed limit hold
  kFallback,  ///< infeasible: the velocity minimises the largest violation (3-D program)
};
/// The names of VelocityLpStatus's values: ToString and FromName read only this table.
inline constexpr EnumName<VelocityLpStatus> kVelocityLpStatusNames[] = {
    {VelocityLpStatus::kFeasible, "feasible"},
    {VelocityLpStatus::kFallback, "fallback"},
};
inline const char* ToString(VelocityLpStatus value) {
  return NameOf(kVelocityLpStatusNames, value);
}

struct VelocityLpResult {
  VelocityLpStatus status = VelocityLpStatus::kFeasible;
  Vec2 velocity = Vec2::Zero();
  /// First half-plane the 2-D program could not satisfy (-1 when feasible).
  int failed_constraint = -1;
  /// Largest violation of a soft half-plane at `velocity` [m/s] (0 when feasible).
  double max_violation = 0.0;
  /// True when the hard half-planes were infeasible on their own and were softened too.
  bool hard_softened = false;

  /// Every half-plane and the speed limit hold (kFeasible). A kFallback velocity is still
  /// usable (the least-violating one; failed_constraint and max_violation say by how much),
  /// so this result carries no message: the numbers are the why.
  bool ok() const { return status == VelocityLpStatus::kFeasible; }
};

/// Minimises ||x - preferred|| subject to every half-plane and ||x|| <= max_speed by the 2-D
/// incremental (Seidel-style) linear program. On infeasibility it minimises the largest
/// violation of half-planes [num_hard, end) while keeping [0, num_hard) satisfied (softening
/// those too if they alone are infeasible). Requires max_speed >= 0 and finite inputs.
VelocityLpResult SolveVelocityLp(const std::vector<VelocityHalfPlane>& half_planes, int num_hard,
                                 const Vec2& preferred, double max_speed);

struct OrcaOptions {
  /// Time horizon tau for other agents [s]: avoid collisions within tau (default 5 s,
  /// docs/local.md).
  double time_horizon = 5.0;
  /// Time horizon for static obstacles (walls) [s]; shorter so walls only matter nearby.
  double time_horizon_static = 1.5;
  /// Share of the avoidance this agent takes against a reactive neighbour (paper: 1/2).
  double responsibility = 0.5;
  /// Period used to resolve pairs that already overlap [s] (push apart within one step).
  double collision_time_step = 0.1;
  /// Neighbours further than this (centre to centre) are ignored [m].
  double neighbor_distance = 8.0;
  /// At most this many nearest neighbours give half-planes.
  int max_neighbors = 16;

  bool IsValid(std::string* error) const;
};

/// ORCA's agents are Obstacles (core/obstacle.hpp): `self` is the agent choosing a velocity
/// (its `reactive` flag is not read); a neighbour may (Obstacle::reactive) or may not
/// (a scripted obstacle, a wall disc) take its share of the avoidance.
///
/// The ORCA half-plane of `self` induced by `other` (paper §5.2): u is the smallest change of
/// the relative velocity that leaves the truncated velocity obstacle VO^tau; self takes
/// `responsibility` of it. For overlapping discs, tau is replaced by `collision_time_step`.
VelocityHalfPlane OrcaHalfPlane(const Obstacle& self, const Obstacle& other, double time_horizon,
                                double responsibility, double collision_time_step);

struct OrcaVelocityResult {
  VelocityLpResult lp;
  int num_agent_constraints = 0;
  int num_static_constraints = 0;
};

/// New velocity of `self`: nearest to `preferred` within the half-planes of `neighbors`
/// (horizon time_horizon; responsibility `options.responsibility` for reactive ones, 1 for
/// non-reactive ones) and `static_obstacles` (horizon time_horizon_static, responsibility 1,
/// kept hard in the fallback), and ||v|| <= max_speed.
OrcaVelocityResult ComputeOrcaVelocity(const Obstacle& self, const Vec2& preferred,
                                       double max_speed, const std::vector<Obstacle>& neighbors,
                                       const std::vector<Obstacle>& static_obstacles,
                                       const OrcaOptions& options);

/// Static walls as static discs: within `range` of `center`, the nearest blocked cell of
/// `grid` in each of `sectors` equal angular sectors, as a non-reactive disc of the cell's
/// half diagonal. Cells outside the grid are not reported (maps carry their own border).
std::vector<Obstacle> WallDiscsNear(const OccupancyGrid& grid, const Vec2& center, double range,
                                    int sectors);

/// One member of a reactive crowd (paper §6: agents stepping by ORCA to their goals): a
/// moving disc with a goal and its speeds.
struct CrowdAgent {
  Obstacle disc;  ///< position, velocity, radius (id and reactive are not read)
  Vec2 goal = Vec2::Zero();
  double preferred_speed = 1.0;
  double max_speed = 1.0;
};

struct OrcaCrowdOptions {
  OrcaOptions orca;
  /// An agent closer to its goal than this stops wanting to move [m].
  double goal_tolerance = 0.05;
  /// The preferred velocity is turned clockwise by this angle [rad]. ORCA alone deadlocks in
  /// exactly symmetric encounters (head-on, agents on a circle): the half-planes then have
  /// no sideways component. A common small bias to the right resolves them like a traffic
  /// rule, deterministically.
  double symmetry_breaking_angle = 0.05;
};

/// New velocities of every agent, all from the same snapshot (see StepOrcaCrowd).
std::vector<Vec2> OrcaCrowdVelocities(const std::vector<CrowdAgent>& agents,
                                      const std::vector<Obstacle>& external,
                                      const OccupancyGrid* map, const OrcaCrowdOptions& options,
                                      double dt);

/// Turns v clockwise by `angle` [rad].
Vec2 RotateClockwise(const Vec2& v, double angle);

/// Advances every agent by dt: all new velocities are computed from the same snapshot
/// (agents avoid each other reciprocally and the `external` discs with full responsibility),
/// then positions integrate. Agents do not see anything not in `external` (pass an empty list
/// for a crowd that ignores the robot). `map` (may be null) adds wall discs.
void StepOrcaCrowd(std::vector<CrowdAgent>* agents, const std::vector<Obstacle>& external,
                   const OccupancyGrid* map, const OrcaCrowdOptions& options, double dt);

struct OrcaPlannerOptions {
  OrcaOptions orca;
  /// Treat observed obstacles as reactive (each side takes half, as in ORCA). False: the
  /// robot takes the full avoidance, right for scripted obstacles that ignore it.
  bool obstacles_reactive = true;
  /// Added to the robot radius in every half-plane [m]; covers the collision margin and
  /// the lag of a differential drive following a holonomic velocity.
  double radius_margin = 0.05;
  /// Range and angular sectors of the wall discs taken from the raw static map.
  double wall_range = 2.0;
  int wall_sectors = 32;
  /// Heading controller for differential drive: omega = gain * heading error (clamped).
  double heading_gain = 2.0;
  /// Start slowing down this far from a subgoal that is the final goal [m].
  double goal_slowdown_distance = 1.0;
  /// Clockwise turn of the preferred velocity [rad] (see OrcaCrowdOptions).
  double symmetry_breaking_angle = 0.05;

  bool IsValid(std::string* error) const;
};

/// ORCA as a local planner: holonomic velocity toward the subgoal, converted to (v, omega)
/// for a differential drive by turning toward it and driving at its projection on the heading.
class OrcaPlanner : public LocalPlanner {
 public:
  /// Throws InputError when the options are invalid.
  explicit OrcaPlanner(OrcaPlannerOptions options = {});
  std::string name() const override { return "orca"; }
  VelocityCommand Act(const LocalObservation& observation) override;
  /// The holonomic velocity of the last Act() and its LP status.
  const OrcaVelocityResult& last_result() const { return last_; }

 private:
  OrcaPlannerOptions options_;
  OrcaVelocityResult last_;
};

/// Converts a desired world-frame velocity into (v, omega) for a differential drive: omega =
/// gain * heading error within +-omega_max; v = the projection on the heading, >= 0.
VelocityCommand HolonomicToDifferential(const Vec2& desired, double yaw, double v_max,
                                        double omega_max, double heading_gain);

}  // namespace stwp
