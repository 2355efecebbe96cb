#pragma once
// The corridor scenes' options by name, for stwp-train-cadrl (config files, <out>.config.json)
// and stwp-eval-local (its JSON summary): one list of fields for both directions.
#include <nlohmann/json.hpp>

#include "stwp/local/crossing.hpp"

namespace stwp::experiments {

/// Every field of the corridor scenes by name, for both directions (one list).
template <typename Options, typename Visit>
void CorridorFields(Options& o, Visit&& visit) {
  visit("min_width", o.min_width);
  visit("max_width", o.max_width);
  visit("min_length", o.min_length);
  visit("max_length", o.max_length);
  visit("min_crossers", o.min_crossers);
  visit("max_crossers", o.max_crossers);
  visit("min_speed", o.min_speed);
  visit("max_speed", o.max_speed);
  visit("min_agent_radius", o.min_agent_radius);
  visit("max_agent_radius", o.max_agent_radius);
  visit("trigger_fraction", o.trigger_fraction);
  visit("trigger_range", o.trigger_range);
  visit("max_leg_skew", o.max_leg_skew);
  visit("along_fraction", o.along_fraction);
  visit("max_doors", o.max_doors);
  visit("max_heading_offset", o.max_heading_offset);
  visit("resolution", o.resolution);
  visit("time_limit", o.time_limit);
  visit("goal_tolerance", o.goal_tolerance);
}

inline nlohmann::json ToJson(const stwp::CorridorCrossingOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  CorridorFields(o, [&j](const char* name, const auto& value) { j[name] = value; });
  return j;
}

}  // namespace stwp::experiments
