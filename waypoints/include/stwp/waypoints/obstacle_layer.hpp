#pragma once
// Parked obstacles as temporary static obstacles (an obstacle layer with decay, as a Nav2
// costmap keeps one): an observed dynamic obstacle that has not moved for park_after_s joins
// the static map the global planner sees, and leaves it when it is seen moving, when the
// robot is close enough to see its place empty, or when it has not been observed for
// decay_s. LayeredGlobalPlanner plans on the base map plus that layer, and falls back to the
// base map alone when the layer closes every route (the obstacle may still move on).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/navigation.hpp"
#include "stwp/global/global_planner.hpp"

namespace stwp {

struct ObstacleLayerOptions {
  /// Off: the layer stays empty (the paper's set-up: the global plan sees the map only).
  bool enabled = true;
  double park_after_s = 3.0;    ///< still for this long -> parked [s]; > 0
  double move_tolerance = 0.1;  ///< moving less than this from where it stopped is still [m]; > 0
  double moving_speed = 0.05;   ///< an observed speed above this is moving [m/s]; >= 0
  double decay_s = 30.0;        ///< a parked obstacle unobserved this long is dropped [s]; > 0
  double margin = 0.05;         ///< painted as a disc of its radius + margin [m]; >= 0

  bool IsValid(std::string* error) const;
};

struct ParkedObstacle {
  int id = -1;
  Vec2 position = Vec2::Zero();
  double radius = 0.3;
  double since = 0.0;  ///< simulated time it stopped [s]
};

class ObstacleLayer {
 public:
  /// Throws InputError for invalid options.
  explicit ObstacleLayer(const ObstacleLayerOptions& options = {});

  /// Starts an episode on `base` (the layer is emptied).
  void Reset(std::shared_ptr<const StaticMap> base);
  /// Feeds one observation (the obstacles within query.sensing_range). True when the set of
  /// parked obstacles changed; then map() includes the new set.
  bool Update(const WaypointQuery& query);

  const std::vector<ParkedObstacle>& parked() const { return parked_; }
  /// The base map with every parked disc painted in; the base map itself while none is.
  const std::shared_ptr<const StaticMap>& map() const { return map_; }
  const std::shared_ptr<const StaticMap>& base() const { return base_; }
  /// True when the robot's disc along `path`, from its point nearest `robot` on, would touch
  /// a parked disc.
  bool Blocks(const std::vector<Vec2>& path, const Vec2& robot) const;
  /// "parked: #3 at (4.1, 2.0), #7 at (9.5, 1.2)" or "no parked obstacles".
  std::string Describe() const;
  const ObstacleLayerOptions& options() const { return options_; }

 private:
  struct Track {
    Vec2 anchor = Vec2::Zero();  ///< where it stopped
    double since = 0.0;          ///< when it stopped
    double last_seen = 0.0;
    double radius = 0.3;
    bool parked = false;
  };
  void Rebuild();

  ObstacleLayerOptions options_;
  std::shared_ptr<const StaticMap> base_, map_;
  std::map<int, Track> tracks_;  // by obstacle id; ordered, so the layer is deterministic
  std::vector<ParkedObstacle> parked_;
};

/// A global planner on the base map plus the obstacle layer, for every waypoint generator.
class LayeredGlobalPlanner {
 public:
  /// Throws InputError for invalid options or an invalid robot (the generator's: both
  /// planners are built for it).
  LayeredGlobalPlanner(const GlobalPlannerOptions& planner, const ObstacleLayerOptions& layer,
                       const RobotParams& robot);

  /// Starts an episode on `map` (planners are rebuilt only when the map changes). Throws
  /// InputError for a null map or one built for another radius than the robot's
  /// (map->robot_radius != robot.radius).
  void Reset(std::shared_ptr<const StaticMap> map);
  /// Feeds the observation to the layer; true when the layer changed.
  bool Observe(const WaypointQuery& query) { return layer_.Update(query); }

  /// Plans on the layered map; when the layer closes every route, on the base map (`note`
  /// says so). Adds 1 to *wall_clock_caps when the budget's wall clock ran out.
  /// `faults` (test-only, core/faults.hpp) at simulated `time`: kGlobalNoPath returns a plan
  /// with status kNoPath and no path without searching; kGlobalBudget gives the search a
  /// budget of 1 expansion.
  GlobalPlan Plan(const Vec2& start, const Vec2& goal, const Vec2& velocity, const Budget& budget,
                  std::string* note = nullptr, int* wall_clock_caps = nullptr,
                  const FaultPlan* faults = nullptr, double time = 0.0);

  const ObstacleLayer& layer() const { return layer_; }
  /// The map the last plan was made on.
  const std::shared_ptr<const StaticMap>& map() const { return planned_on_; }
  const std::shared_ptr<const StaticMap>& base() const { return layer_.base(); }

 private:
  GlobalPlanner& PlannerFor(const std::shared_ptr<const StaticMap>& map);

  GlobalPlannerOptions options_;
  RobotParams robot_;
  ObstacleLayer layer_;
  std::unique_ptr<GlobalPlanner> base_planner_, layer_planner_;
  std::shared_ptr<const StaticMap> planned_on_;
};

/// Adds 1 to *count when `budget`'s wall clock has run out (a safety cap, not the work
/// budget, ended the work: the only way the machine's load changes a result).
void CountWallClockCap(const Budget& budget, int* count);

}  // namespace stwp
