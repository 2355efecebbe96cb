#include "stwp/waypoints/obstacle_layer.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "stwp/core/validation.hpp"

namespace stwp {

bool ObstacleLayerOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "ObstacleLayerOptions::");
  if (!IsPositive(park_after_s)) return fail("park_after_s", park_after_s, "> 0");
  if (!IsPositive(move_tolerance)) return fail("move_tolerance", move_tolerance, "> 0");
  if (!IsNonNegative(moving_speed)) return fail("moving_speed", moving_speed, ">= 0");
  if (!IsPositive(decay_s)) return fail("decay_s", decay_s, "> 0");
  if (!IsNonNegative(margin)) return fail("margin", margin, ">= 0");
  return true;
}

ObstacleLayer::ObstacleLayer(const ObstacleLayerOptions& options)
    : options_(ValidateOrThrow(options, "<input>", "ObstacleLayerOptions", "invalid")) {}

void ObstacleLayer::Reset(std::shared_ptr<const StaticMap> base) {
  base_ = std::move(base);
  map_ = base_;
  tracks_.clear();
  parked_.clear();
}

bool ObstacleLayer::Update(const WaypointQuery& query) {
  if (!options_.enabled || base_ == nullptr) return false;
  const double t = query.time;
  bool changed = false;
  std::set<int> seen;
  for (const Obstacle& o : query.obstacles) {
    seen.insert(o.id);
    auto it = tracks_.find(o.id);
    if (it == tracks_.end()) {
      Track track;
      track.anchor = o.position;
      track.since = t;
      it = tracks_.emplace(o.id, track).first;
    }
    Track& track = it->second;
    track.last_seen = t;
    track.radius = o.radius;
    const bool moving = (o.position - track.anchor).norm() > options_.move_tolerance ||
                        o.velocity.norm() > options_.moving_speed;
    if (moving) {
      track.anchor = o.position;
      track.since = t;
      if (track.parked) {
        track.parked = false;
        changed = true;
      }
    } else if (!track.parked && t - track.since >= options_.park_after_s - 1e-9) {
      track.parked = true;
      changed = true;
    }
  }
  // Unobserved tracks: a parked one is gone when its whole disc lies well inside the sensing
  // range (the robot would see it there), or when it has not been seen for decay_s.
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    Track& track = it->second;
    if (seen.count(it->first) != 0) {
      ++it;
      continue;
    }
    const double d = (track.anchor - query.robot.position).norm();
    const bool visible_place = d + track.radius < query.sensing_range - options_.move_tolerance;
    const bool stale = t - track.last_seen >= options_.decay_s;
    if (visible_place || stale) {
      if (track.parked) changed = true;
      it = tracks_.erase(it);
    } else {
      ++it;
    }
  }
  if (changed) Rebuild();
  return changed;
}

void ObstacleLayer::Rebuild() {
  parked_.clear();
  for (const auto& [id, track] : tracks_) {
    if (!track.parked) continue;
    parked_.push_back(ParkedObstacle{id, track.anchor, track.radius, track.since});
  }
  if (parked_.empty()) {
    map_ = base_;
    return;
  }
  OccupancyGrid raw = base_->raw;
  for (const ParkedObstacle& p : parked_) raw.FillCircle(p.position, p.radius + options_.margin);
  map_ = StaticMap::Build(std::move(raw), base_->robot_radius);
}

bool ObstacleLayer::Blocks(const std::vector<Vec2>& path, const Vec2& robot) const {
  if (parked_.empty() || base_ == nullptr) return false;
  std::size_t from = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if ((path[i] - robot).squaredNorm() < (path[from] - robot).squaredNorm()) from = i;
  }
  for (std::size_t i = from; i < path.size(); ++i) {
    for (const ParkedObstacle& p : parked_) {
      if ((path[i] - p.position).norm() < p.radius + options_.margin + base_->robot_radius) {
        return true;
      }
    }
  }
  return false;
}

std::string ObstacleLayer::Describe() const {
  if (parked_.empty()) return "no parked obstacles";
  std::string out = "parked:";
  for (std::size_t i = 0; i < parked_.size(); ++i) {
    const ParkedObstacle& p = parked_[i];
    out += (i ? ", #" : " #") + std::to_string(p.id) + " at (" +
           FormatNumber(std::round(p.position.x() * 10.0) / 10.0) + ", " +
           FormatNumber(std::round(p.position.y() * 10.0) / 10.0) + ")";
  }
  return out;
}

// --------------------------------------------------------------------------------------------

LayeredGlobalPlanner::LayeredGlobalPlanner(const GlobalPlannerOptions& planner,
                                           const ObstacleLayerOptions& layer,
                                           const RobotParams& robot)
    : options_(ValidateOrThrow(planner, "<input>", "GlobalPlannerOptions", "invalid")),
      robot_(ValidateOrThrow(robot, "<input>", "robot", "invalid")),
      layer_(layer) {}

void LayeredGlobalPlanner::Reset(std::shared_ptr<const StaticMap> map) {
  if (map == nullptr) throw InputError("<input>", "map", "null", "the global planner needs a map");
  if (map->robot_radius != robot_.radius) {
    throw InputError("<input>", "map.robot_radius", FormatNumber(map->robot_radius),
                     "the map must be built for the generator's robot (radius " +
                         FormatNumber(robot_.radius) + ")");
  }
  if (base_planner_ == nullptr || base_planner_->map() != map) {
    base_planner_ = std::make_unique<GlobalPlanner>(map, options_, robot_);
  }
  layer_planner_.reset();
  layer_.Reset(map);
  planned_on_ = map;
}

GlobalPlanner& LayeredGlobalPlanner::PlannerFor(const std::shared_ptr<const StaticMap>& map) {
  if (map == base_planner_->map()) return *base_planner_;
  if (layer_planner_ == nullptr || layer_planner_->map() != map) {
    layer_planner_ = std::make_unique<GlobalPlanner>(map, options_, robot_);
  }
  return *layer_planner_;
}

GlobalPlan LayeredGlobalPlanner::Plan(const Vec2& start, const Vec2& goal, const Vec2& velocity,
                                      const Budget& given, std::string* note,
                                      int* wall_clock_caps, const FaultPlan* faults,
                                      double time) {
  if (base_planner_ == nullptr) {
    throw InputError("<input>", "LayeredGlobalPlanner", "", "Plan() before Reset()");
  }
  planned_on_ = layer_.map();
  if (faults != nullptr && faults->Active(FaultKind::kGlobalNoPath, time)) {
    GlobalPlan none;
    none.status = HybridAStarStatus::kNoPath;
    none.message = "injected fault global_no_path: the global planner found nothing";
    return none;
  }
  const bool starved = faults != nullptr && faults->Active(FaultKind::kGlobalBudget, time);
  const Budget budget(given.max_seconds(), starved ? 1 : given.max_iterations());
  GlobalPlan plan = PlannerFor(planned_on_).Plan(start, goal, velocity, budget);
  CountWallClockCap(budget, wall_clock_caps);
  if (starved) plan.message = "injected fault global_budget (1 expansion): " + plan.message;
  if (!plan.ok() && planned_on_ != layer_.base()) {
    // The parked obstacles close every route: plan through them (they may move on).
    const Budget retry(budget.max_seconds(), budget.max_iterations());
    planned_on_ = layer_.base();
    plan = base_planner_->Plan(start, goal, velocity, retry);
    CountWallClockCap(retry, wall_clock_caps);
    if (note) *note = "no route around " + layer_.Describe() + "; planned on the map alone";
  } else if (note && planned_on_ != layer_.base()) {
    *note = "planned around " + layer_.Describe();
  }
  return plan;
}

void CountWallClockCap(const Budget& budget, int* count) {
  if (count != nullptr && budget.ElapsedSeconds() >= budget.max_seconds()) ++*count;
}

}  // namespace stwp
