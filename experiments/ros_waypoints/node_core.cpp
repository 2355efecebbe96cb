#include "node_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "stwp/core/validation.hpp"
#include "stwp/waypoints/st_wp.hpp"

namespace stwp::ros_bridge {

namespace {
const std::string kPlannerPrefix = "planners.";
}  // namespace

std::string DescribeValue(const experiments::OptionValue& v) {
  if (!v.is_list) return v.text;
  std::string out;
  for (const std::string& item : v.items) out += (out.empty() ? "" : ",") + item;
  return "[" + out + "]";
}

std::vector<std::string> PlannerOptionNames() {
  experiments::ExperimentConfig config;
  const experiments::OptionTable table(&config);
  std::vector<std::string> names;
  for (const experiments::NamedOption& o : table.options())
    if (!o.retired && o.name.rfind(kPlannerPrefix, 0) == 0)
      names.push_back(o.name.substr(kPlannerPrefix.size()));
  std::sort(names.begin(), names.end());
  return names;
}

void SetPlannerOptions(const std::vector<NamedValue>& values, const std::string& source,
                       experiments::PlannerSettings* settings) {
  experiments::ExperimentConfig config;
  config.planners = *settings;
  const experiments::OptionTable table(&config);
  for (const NamedValue& nv : values) {
    const experiments::NamedOption* o = table.Find(kPlannerPrefix + nv.name);
    if (o == nullptr) {
      std::string near;
      for (const std::string& n : table.Nearest(kPlannerPrefix + nv.name))
        if (n.rfind(kPlannerPrefix, 0) == 0)
          near += (near.empty() ? "" : ", ") + n.substr(kPlannerPrefix.size());
      throw InputError(source, nv.name, DescribeValue(nv.value),
                       "not a planner option" + (near.empty() ? "" : "; nearest known: " + near));
    }
    std::string why;
    if (!o->set(nv.value, &why)) throw InputError(source, nv.name, DescribeValue(nv.value), why);
  }
  std::string error;
  if (!config.planners.IsValid(&error)) {
    std::string names;
    for (const NamedValue& nv : values) names += (names.empty() ? "" : ", ") + nv.name;
    throw InputError(source, names, "(as set)", "rejected: " + error);
  }
  *settings = config.planners;
}

bool GridThresholds::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "GridThresholds::");
  if (occupied_threshold < 1 || occupied_threshold > 100) {
    return fail("occupied_threshold", occupied_threshold, "in 1..100");
  }
  if (free_threshold < 0 || free_threshold >= occupied_threshold) {
    return fail("free_threshold", free_threshold, "in 0..occupied_threshold-1");
  }
  return true;
}

OccupancyGrid ToOccupancyGrid(const GridMessage& m, const GridThresholds& thresholds,
                              const std::string& source) {
  ValidateOrThrow(thresholds, source, "thresholds");
  if (m.width <= 0) throw InputError(source, "info.width", std::to_string(m.width), "> 0");
  if (m.height <= 0) throw InputError(source, "info.height", std::to_string(m.height), "> 0");
  if (!IsPositive(m.resolution)) {
    throw InputError(source, "info.resolution", FormatNumber(m.resolution), "finite and > 0");
  }
  if (!std::isfinite(m.origin.x()) || !std::isfinite(m.origin.y())) {
    throw InputError(source, "info.origin.position",
                     FormatNumber(m.origin.x()) + ", " + FormatNumber(m.origin.y()), "finite");
  }
  if (!std::isfinite(m.origin_yaw) || std::abs(m.origin_yaw) > 1e-6) {
    throw InputError(source, "info.origin.orientation", "yaw " + FormatNumber(m.origin_yaw),
                     "0 (rotated maps are not supported)");
  }
  const std::size_t cells = static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height);
  if (m.data.size() != cells) {
    throw InputError(source, "data", std::to_string(m.data.size()) + " values",
                     "width * height = " + std::to_string(cells));
  }
  OccupancyGrid grid(m.width, m.height, m.resolution, m.origin);
  for (int iy = 0; iy < m.height; ++iy) {
    for (int ix = 0; ix < m.width; ++ix) {
      const int v = m.data[static_cast<std::size_t>(iy) * static_cast<std::size_t>(m.width) +
                           static_cast<std::size_t>(ix)];
      if (v < -1 || v > 100) {
        throw InputError(source, "data[" + std::to_string(iy * m.width + ix) + "]",
                         std::to_string(v), "-1 (unknown) or 0..100");
      }
      Cell c = Cell::kUnknown;
      if (v >= thresholds.occupied_threshold) {
        c = Cell::kOccupied;
      } else if (v >= 0 && v <= thresholds.free_threshold) {
        c = Cell::kFree;
      }
      grid.set(ix, iy, c);
    }
  }
  return grid;
}

GridMessage ToGridMessage(const OccupancyGrid& grid) {
  GridMessage m;
  m.width = grid.width();
  m.height = grid.height();
  m.resolution = grid.resolution();
  m.origin = grid.origin();
  m.data.resize(grid.cells().size());
  for (std::size_t i = 0; i < grid.cells().size(); ++i) {
    const Cell c = grid.cells()[i];
    m.data[i] = c == Cell::kFree ? 0 : c == Cell::kOccupied ? 100 : -1;
  }
  return m;
}

double ResolutionFromFloat(float resolution) {
  if (!std::isfinite(resolution) || resolution <= 0.0f) return resolution;
  char text[32];
  std::snprintf(text, sizeof(text), "%.7g", static_cast<double>(resolution));
  return std::strtod(text, nullptr);
}

double YawFromQuaternion(double x, double y, double z, double w, const std::string& source) {
  const double n2 = x * x + y * y + z * z + w * w;
  if (!std::isfinite(n2) || n2 < 1e-12) {
    throw InputError(source, "orientation",
                     FormatNumber(x) + ", " + FormatNumber(y) + ", " + FormatNumber(z) + ", " +
                         FormatNumber(w),
                     "a finite, non-zero quaternion");
  }
  return std::atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z);
}

bool ObstacleTrackerOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "ObstacleTrackerOptions::");
  if (!IsPositive(stale_after_s)) return fail("stale_after_s", stale_after_s, "finite and > 0");
  if (!IsPositive(min_velocity_dt)) {
    return fail("min_velocity_dt", min_velocity_dt, "finite and > 0");
  }
  if (!IsPositive(default_radius)) return fail("default_radius", default_radius, "finite and > 0");
  return true;
}

ObstacleTracker::ObstacleTracker(const ObstacleTrackerOptions& options)
    : options_(ValidateOrThrow(options, "<params>", "obstacles")) {}

void ObstacleTracker::Clear() {
  tracks_.clear();
  next_id_ = 0;
  ignored_ = 0;
}

void ObstacleTracker::Update(const std::string& source,
                             const std::vector<MarkerObservation>& markers) {
  constexpr int kSphere = 2, kCylinder = 3, kDelete = 2, kDeleteAll = 3;
  for (const MarkerObservation& m : markers) {
    if (m.action == kDeleteAll) {
      for (auto it = tracks_.begin(); it != tracks_.end();) {
        it = std::get<0>(it->first) == source ? tracks_.erase(it) : std::next(it);
      }
      continue;
    }
    const auto key = std::make_tuple(source, m.ns, m.id);
    if (m.action == kDelete) {
      tracks_.erase(key);
      continue;
    }
    if ((m.type != kSphere && m.type != kCylinder) || !std::isfinite(m.position.x()) ||
        !std::isfinite(m.position.y()) || !std::isfinite(m.stamp)) {
      ++ignored_;
      continue;
    }
    auto [it, inserted] = tracks_.try_emplace(key);
    Track& t = it->second;
    if (inserted) t.id = next_id_++;
    const double diameter = std::max(m.scale_x, m.scale_y);
    t.radius = std::isfinite(diameter) && diameter > 0.0 ? 0.5 * diameter : options_.default_radius;
    if (t.has_pose) {
      const double dt = m.stamp - t.stamp;
      if (dt < 0.0) continue;  // an older pose than the one held: keep the newer
      if (dt >= options_.min_velocity_dt) t.velocity = (m.position - t.position) / dt;
    }
    t.position = m.position;
    t.stamp = m.stamp;
    t.has_pose = true;
  }
}

std::vector<Obstacle> ObstacleTracker::Current(double now) const {
  std::vector<Obstacle> out;
  for (const auto& entry : tracks_) {
    const Track& t = entry.second;
    if (!t.has_pose || now - t.stamp > options_.stale_after_s) continue;
    Obstacle o;
    o.id = t.id;
    o.position = t.position;
    o.velocity = t.velocity;
    o.radius = t.radius;
    out.push_back(o);
  }
  std::sort(out.begin(), out.end(),
            [](const Obstacle& a, const Obstacle& b) { return a.id < b.id; });
  return out;
}

std::vector<std::vector<Vec2>> PredictObstacles(const std::vector<Obstacle>& obstacles,
                                                double horizon, double step) {
  std::vector<std::vector<Vec2>> out;
  if (!IsPositive(step) || !IsNonNegative(horizon)) return out;
  const int n = static_cast<int>(std::floor(horizon / step + 1e-9));
  for (const Obstacle& o : obstacles) {
    std::vector<Vec2> line;
    for (int k = 0; k <= n; ++k) line.push_back(o.PositionAt(k * step));
    out.push_back(std::move(line));
  }
  return out;
}

bool WaypointNodeOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "WaypointNodeOptions::");
  const std::vector<std::string> names = experiments::GeneratorNames();
  if (std::find(names.begin(), names.end(), generator) == names.end()) {
    return fail("generator", generator, "one of st-wp, sh-wp, sub-wp, goal-only");
  }
  if (!IsPositive(rate_hz)) return fail("rate_hz", rate_hz, "finite and > 0");
  if (!IsPositive(robot_radius)) return fail("robot_radius", robot_radius, "finite and > 0");
  if (!IsPositive(sensing_range)) return fail("sensing_range", sensing_range, "finite and > 0");
  if (!IsNonNegative(same_goal_distance)) {
    return fail("same_goal_distance", same_goal_distance, "finite and >= 0");
  }
  return NestedValid(thresholds, "WaypointNodeOptions", "thresholds", error) &&
         NestedValid(tracker, "WaypointNodeOptions", "tracker", error);
}

WaypointNodeCore::WaypointNodeCore(const WaypointNodeOptions& options)
    : options_(ValidateOrThrow(options, "<params>", "options")),
      generator_(experiments::MakeGenerator(options.generator, options.planner, options.Robot())) {}

RobotParams WaypointNodeOptions::Robot() const {
  RobotParams robot;
  robot.radius = robot_radius;
  robot.sensing_range = sensing_range;
  return robot;
}

void WaypointNodeCore::SetMap(const GridMessage& message, const std::string& source) {
  SetMap(ToOccupancyGrid(message, options_.thresholds, source));
}

void WaypointNodeCore::SetMap(const OccupancyGrid& grid) {
  map_ = StaticMap::Build(grid, options_.robot_radius);
  needs_reset_ = true;
}

void WaypointNodeCore::SetGoal(const Vec2& goal) {
  if (goal_ && (*goal_ - goal).norm() <= options_.same_goal_distance) return;
  goal_ = goal;
  needs_reset_ = true;
}

void WaypointNodeCore::SetOdometry(const RobotState& state, double stamp) {
  robot_ = state;
  odometry_stamp_ = stamp;
}

void WaypointNodeCore::SetObstacles(std::vector<Obstacle> obstacles) {
  obstacles_ = std::move(obstacles);
}

NodeStep WaypointNodeCore::Step() {
  NodeStep step;
  step.odometry_stamp = odometry_stamp_;
  if (!map_) {
    step.status = NodeStatus::kWaitingForMap;
    step.message = "no map received yet";
    return step;
  }
  if (!robot_) {
    step.status = NodeStatus::kWaitingForOdometry;
    step.message = "no odometry received yet";
    return step;
  }
  if (!goal_) {
    step.status = NodeStatus::kWaitingForGoal;
    step.message = "no goal received yet";
    return step;
  }
  if (needs_reset_) {
    needs_reset_ = false;
    episode_ = false;
    if (map_->inflated.IsBlockedWorld(*goal_)) {
      step.status = NodeStatus::kInvalidGoal;
      step.message = "goal (" + FormatNumber(goal_->x()) + ", " + FormatNumber(goal_->y()) +
                     ") is outside the map or within robot_radius of a wall";
      return step;
    }
    generator_->Reset(map_, robot_->position, *goal_);
    episode_ = true;
    episode_start_stamp_ = odometry_stamp_;
    step.reset = true;
    ++stats_.resets;
  }
  if (!episode_) {
    step.status = NodeStatus::kInvalidGoal;
    step.message = "waiting for a valid goal";
    return step;
  }
  WaypointQuery query;
  query.time = odometry_stamp_ - episode_start_stamp_;
  query.robot = *robot_;
  query.sensing_range = options_.sensing_range;
  const double r2 = options_.sensing_range * options_.sensing_range;
  for (const Obstacle& o : obstacles_) {
    if ((o.position - robot_->position).squaredNorm() <= r2) query.obstacles.push_back(o);
  }
  step.report = generator_->Update(query);
  step.status = NodeStatus::kPlanned;
  step.query_time = query.time;
  step.obstacles = std::move(query.obstacles);
  step.global_path = generator_->GlobalPath();
  if (const auto* st = dynamic_cast<const SpatioTemporalWaypoints*>(generator_.get())) {
    for (const Landmark& l : st->landmarks()) step.landmarks.push_back(l.position);
  }
  const double t = step.report.planning_time_s;
  ++stats_.calls;
  stats_.last_s = t;
  stats_.mean_s += (t - stats_.mean_s) / stats_.calls;
  stats_.max_s = std::max(stats_.max_s, t);
  stats_.wall_clock_caps += step.report.wall_clock_caps;
  if (!step.report.ok()) ++stats_.failed;
  step.message = step.report.reason;
  return step;
}

}  // namespace stwp::ros_bridge
