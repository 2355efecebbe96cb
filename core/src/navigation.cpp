#include "stwp/core/navigation.hpp"

#include <cmath>

#include "stwp/core/types.hpp"

namespace stwp {
namespace {

std::string PointText(const Vec2& p) {
  return "(" + FormatNumber(std::round(p.x() * 100.0) / 100.0) + ", " +
         FormatNumber(std::round(p.y() * 100.0) / 100.0) + ")";
}

}  // namespace

bool SubgoalAcceptable(const StaticMap& map, const Vec2& p, const Vec2& goal) {
  if (!AllFinite(p)) return false;
  if (p == goal) return true;
  return map.IsFree(p);
}

Vec2 GuardSubgoal(const StaticMap& map, const Vec2& candidate, const Vec2& goal,
                  const Vec2* previous, const Vec2& robot, const std::string& why,
                  WaypointReport* report) {
  if (SubgoalAcceptable(map, candidate, goal)) return candidate;
  const std::string what =
      why + " gave " +
      (AllFinite(candidate) ? PointText(candidate) + ", where the robot does not fit"
                            : std::string("a non-finite point"));
  if (previous != nullptr && SubgoalAcceptable(map, *previous, goal)) {
    report->fallbacks.push_back({"previous_subgoal", what + "; kept " + PointText(*previous)});
    return *previous;
  }
  report->fallbacks.push_back({"hold_position", what + "; holding at " + PointText(robot)});
  return robot;
}

}  // namespace stwp
