#include "options.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace stwp::experiments {

using nlohmann::json;

namespace {

std::vector<std::string> Items(const OptionValue& v) {
  if (v.is_list) return v.items;
  std::vector<std::string> out;
  if (v.text.empty()) return out;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = v.text.find(',', begin);
    out.push_back(
        v.text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return out;
}

std::string Trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

bool ParseDouble(const std::string& raw, double* out, std::string* why) {
  const std::string text = Trim(raw);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    *why = "not a number";
    return false;
  }
  *out = x;
  return true;
}

template <typename T>
bool ParseInteger(const std::string& raw, T* out, std::string* why) {
  const std::string text = Trim(raw);
  char* end = nullptr;
  errno = 0;
  if (std::is_unsigned<T>::value && !text.empty() && text[0] == '-') {
    *why = "not a whole number >= 0";
    return false;
  }
  const long long x = std::is_unsigned<T>::value ? 0 : std::strtoll(text.c_str(), &end, 10);
  const unsigned long long u =
      std::is_unsigned<T>::value ? std::strtoull(text.c_str(), &end, 10) : 0;
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    *why = "not a whole number";
    return false;
  }
  if (std::is_unsigned<T>::value) {
    if (u > static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
      *why = "out of range";
      return false;
    }
    *out = static_cast<T>(u);
  } else {
    if (x < static_cast<long long>(std::numeric_limits<T>::min()) ||
        x > static_cast<long long>(std::numeric_limits<T>::max())) {
      *why = "out of range";
      return false;
    }
    *out = static_cast<T>(x);
  }
  return true;
}

/// A point as "x:y" (the separator cannot be a comma: a list splits at commas).
bool ParsePoint(const std::string& raw, Vec2* out, std::string* why) {
  const std::string t = Trim(raw);
  const std::size_t colon = t.find(':');
  double x = 0.0, y = 0.0;
  if (colon == std::string::npos || !ParseDouble(t.substr(0, colon), &x, why) ||
      !ParseDouble(t.substr(colon + 1), &y, why)) {
    *why = "not a point x:y";
    return false;
  }
  *out = Vec2(x, y);
  return true;
}

bool ParseBool(const std::string& raw, bool* out, std::string* why) {
  const std::string t = Trim(raw);
  if (t == "true" || t == "1" || t == "yes" || t == "on") {
    *out = true;
    return true;
  }
  if (t == "false" || t == "0" || t == "no" || t == "off") {
    *out = false;
    return true;
  }
  *why = "not a bool (true | false)";
  return false;
}

bool IsNullText(const std::string& raw) {
  const std::string t = Trim(raw);
  return t.empty() || t == "null" || t == "none" || t == "~";
}

/// A double for the manifest: non-finite values as strings (JSON has no inf).
json NumberJson(double x) {
  if (std::isfinite(x)) return x;
  if (std::isnan(x)) return "nan";
  return x > 0 ? "inf" : "-inf";
}

bool Scalar(const OptionValue& v, std::string* why) {
  if (!v.is_list) return true;
  *why = "a list where one value is expected";
  return false;
}

template <typename T, typename Parse>
std::function<bool(const OptionValue&, std::string*)> ListSetter(std::vector<T>* p, Parse parse) {
  return [p, parse](const OptionValue& v, std::string* why) {
    std::vector<T> out;
    for (const std::string& item : Items(v)) {
      T x{};
      if (!parse(item, &x, why)) {
        *why = "item \"" + item + "\": " + *why;
        return false;
      }
      out.push_back(x);
    }
    *p = std::move(out);
    return true;
  };
}

/// An enum option: its names are those of the enum's name table (stwp/core/enum_names.hpp).
template <typename E, std::size_t N>
NamedOption EnumOption(const std::string& name, E* p, const std::string& doc,
                       const EnumName<E> (&table)[N]) {
  std::string names;
  for (const EnumName<E>& row : table) names += (names.empty() ? "" : "|") + std::string(row.name);
  NamedOption o{name, "enum: " + names, doc, true, [p] { return json(ToString(*p)); }, {}};
  o.set = [p, &table, names](const OptionValue& v, std::string* why) {
    if (!Scalar(v, why)) return false;
    if (FromName(Trim(v.text), table, p)) return true;
    *why = "not one of " + names;
    return false;
  };
  return o;
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

void OptionTable::Push(NamedOption option) { options_.push_back(std::move(option)); }

void OptionTable::AddRetired(const std::string& name, double accepted, const std::string& rule) {
  Push({name, "double (retired)", "[retired] " + rule + "; only " + FormatNumber(accepted) +
                                      " is accepted (and ignored)",
        false, [accepted] { return json(accepted); },
        [accepted, rule](const OptionValue& v, std::string* why) {
          double x = 0.0;
          if (!Scalar(v, why) || !ParseDouble(v.text, &x, why)) return false;
          if (x == accepted) return true;
          if (why) *why = "retired: " + rule + " (only " + FormatNumber(accepted) + " is accepted)";
          return false;
        },
        true});
}

namespace {

/// A one-value option: `parse(text, p, why)` stores into *p; `get(*p)` is its manifest JSON.
template <typename T, typename Parse, typename Get>
NamedOption ScalarOption(const std::string& name, const char* type, const std::string& doc, T* p,
                         Parse parse, Get get) {
  return {name,
          type,
          doc,
          true,
          [p, get] { return get(*p); },
          [p, parse](const OptionValue& v, std::string* why) {
            return Scalar(v, why) && parse(v.text, p, why);
          }};
}

template <typename T>
json PlainJson(const T& x) {
  return json(x);
}

}  // namespace

void OptionTable::Add(const std::string& name, double* p, const std::string& doc) {
  Push(ScalarOption(name, "double", doc, p, ParseDouble, NumberJson));
}
void OptionTable::Add(const std::string& name, int* p, const std::string& doc) {
  Push(ScalarOption(name, "int", doc, p, ParseInteger<int>, PlainJson<int>));
}
void OptionTable::Add(const std::string& name, std::int64_t* p, const std::string& doc) {
  Push(ScalarOption(name, "int64", doc, p, ParseInteger<std::int64_t>, PlainJson<std::int64_t>));
}
void OptionTable::Add(const std::string& name, std::uint64_t* p, const std::string& doc) {
  Push(ScalarOption(name, "uint64", doc, p, ParseInteger<std::uint64_t>, PlainJson<std::uint64_t>));
}
void OptionTable::Add(const std::string& name, bool* p, const std::string& doc) {
  Push(ScalarOption(name, "bool", doc, p, ParseBool, PlainJson<bool>));
}
void OptionTable::Add(const std::string& name, std::string* p, const std::string& doc) {
  Push({name, "string", doc, true, [p] { return json(*p); },
        [p](const OptionValue& v, std::string* why) {
          if (!Scalar(v, why)) return false;
          *p = v.text;
          return true;
        }});
}
void OptionTable::Add(const std::string& name, std::vector<double>* p, const std::string& doc) {
  Push({name, "list of double", doc, true,
        [p] {
          json j = json::array();
          for (double x : *p) j.push_back(NumberJson(x));
          return j;
        },
        ListSetter(p, ParseDouble)});
}
void OptionTable::Add(const std::string& name, std::vector<Vec2>* p, const std::string& doc) {
  Push({name, "list of point (x:y)", doc, true,
        [p] {
          json j = json::array();
          for (const Vec2& q : *p) j.push_back(json::array({NumberJson(q.x()), NumberJson(q.y())}));
          return j;
        },
        ListSetter(p, ParsePoint)});
}
void OptionTable::Add(const std::string& name, std::vector<int>* p, const std::string& doc) {
  Push(
      {name, "list of int", doc, true, [p] { return json(*p); }, ListSetter(p, ParseInteger<int>)});
}
void OptionTable::Add(const std::string& name, std::vector<std::string>* p,
                      const std::string& doc) {
  Push({name, "list of string", doc, true, [p] { return json(*p); },
        [p](const OptionValue& v, std::string*) {
          *p = Items(v);
          return true;
        }});
}
void OptionTable::Add(const std::string& name, std::optional<double>* p, const std::string& doc) {
  Push({name, "double or null", doc, true, [p] { return *p ? NumberJson(**p) : json(); },
        [p](const OptionValue& v, std::string* why) {
          if (!Scalar(v, why)) return false;
          if (IsNullText(v.text)) {
            p->reset();
            return true;
          }
          double x = 0.0;
          if (!ParseDouble(v.text, &x, why)) return false;
          *p = x;
          return true;
        }});
}
void OptionTable::Add(const std::string& name, std::optional<bool>* p, const std::string& doc) {
  Push({name, "bool or null", doc, true, [p] { return *p ? json(**p) : json(); },
        [p](const OptionValue& v, std::string* why) {
          if (!Scalar(v, why)) return false;
          if (IsNullText(v.text)) {
            p->reset();
            return true;
          }
          bool x = false;
          if (!ParseBool(v.text, &x, why)) return false;
          *p = x;
          return true;
        }});
}
void OptionTable::Add(const std::string& name, EndpointPolicy* p, const std::string& doc) {
  Push(EnumOption(name, p, doc, kEndpointPolicyNames));
}
void OptionTable::Add(const std::string& name, SmootherLinearSolver* p, const std::string& doc) {
  Push(EnumOption(name, p, doc, kSmootherLinearSolverNames));
}
void OptionTable::Add(const std::string& name, backend::CeresBlockLayout* p,
                      const std::string& doc) {
  Push(EnumOption(name, p, doc, backend::kCeresBlockLayoutNames));
}
void OptionTable::Add(const std::string& name, backend::StaticCollisionModel* p,
                      const std::string& doc) {
  Push(EnumOption(name, p, doc, backend::kStaticCollisionModelNames));
}

const NamedOption* OptionTable::Find(const std::string& name) const {
  for (const NamedOption& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

std::vector<std::string> OptionTable::Nearest(const std::string& name, std::size_t count) const {
  // Ranked by the edit distance of the whole name, ties broken by that of the last component
  // (a field name given under the wrong group still finds itself).
  const std::string leaf =
      name.substr(name.rfind('.') == std::string::npos ? 0 : name.rfind('.') + 1);
  std::vector<std::tuple<std::size_t, std::size_t, std::string>> ranked;
  for (const NamedOption& o : options_) {
    const std::string other =
        o.name.substr(o.name.rfind('.') == std::string::npos ? 0 : o.name.rfind('.') + 1);
    const std::size_t whole = EditDistance(name, o.name), last = EditDistance(leaf, other);
    ranked.emplace_back(std::min(whole, last == 0 ? 0 : whole), last, o.name);
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < std::min(count, ranked.size()); ++i)
    out.push_back(std::get<2>(ranked[i]));
  return out;
}

namespace {

// Option structs that several arms hold, under the arm's prefix. ObstacleLayerOptions::enabled
// is the shorthand planners.obstacle_layer.
void AddGlobalPlanner(OptionTable* t, const std::string& prefix, GlobalPlannerOptions* o) {
  // The limits are the robot's (docs/experiments.md#options): the scenario's robot.v_max /
  // robot.a_max. The former keys hold 1 in every manifest written before they moved.
  const std::string limits_rule =
      "the global planner's limits are the robot's: set robot.v_max / robot.a_max in the "
      "scenario (docs/experiments.md#options)";
  for (const char* part : {"search.", "smoothing."}) {
    t->AddRetired(prefix + part + "v_max", RobotParams().v_max, limits_rule);
    t->AddRetired(prefix + part + "a_max", RobotParams().a_max, limits_rule);
  }
  t->Add(prefix + "search.accel_levels", &o->search.accel_levels,
         "input values per axis, odd, >= 3 (25 primitives for 5)");
  t->Add(prefix + "search.tau", &o->search.tau, "primitive duration [s], > 0");
  t->Add(prefix + "search.rho", &o->search.rho,
         "time weight in the edge cost (|u|^2 + rho) tau, > 0");
  t->Add(prefix + "search.epsilon", &o->search.epsilon, "heuristic weight, >= 1 (1 = plain A*)");
  t->Add(prefix + "search.heuristic_speed_fraction", &o->search.heuristic_speed_fraction,
         "Lower bound of the heuristic's T: T >= |dp|_inf / (heuristic_speed_fraction v_max), in "
         "(0, 1]. 1 is the true minimum time (admissible); the reference design writes 0.5,...");
  t->Add(prefix + "search.obstacle_heuristic", &o->search.obstacle_heuristic,
         "Also bound the cost-to-go from below by rho * d / v_max, where d is the free-space "
         "distance to the goal from one Dijkstra per plan over a coarse grid...");
  t->Add(prefix + "search.obstacle_heuristic_resolution", &o->search.obstacle_heuristic_resolution,
         "Coarse cell size [m], >= 0; rounded to a whole number (>= 1) of map cells so coarse "
         "cells are unions of map cells. 0 = derived: max(map cell, 2/3 robot...");
  t->Add(prefix + "search.max_coarse_cells", &o->search.max_coarse_cells,
         "bound of the derived coarse grid, > 0");
  t->Add(prefix + "search.resolution", &o->search.resolution,
         "Position hash cell [m], >= 0. 0 = derived: max(robot radius / 3, sqrt(map area / "
         "max_hash_cells)), or two map cells for a point robot (0.1 m for a 0.3 m...");
  t->Add(prefix + "search.max_hash_cells", &o->search.max_hash_cells,
         "bound of the derived hash grid, > 0");
  t->Add(prefix + "search.velocity_bins", &o->search.velocity_bins,
         "velocity hash bins per axis over [-v_max, v_max]; 0 = off");
  t->Add(prefix + "search.clearance", &o->search.clearance,
         "Margin [m] beyond the robot radius that every collision sample keeps from the blocked "
         "squares, > 0; samples at most 2 clearance apart then keep the robot...");
  t->Add(prefix + "search.min_samples", &o->search.min_samples,
         "collision samples per primitive, >= 1");
  t->Add(prefix + "search.max_sample_spacing_cells", &o->search.max_sample_spacing_cells,
         "max sample spacing in map cells, in (0, 1]");
  t->Add(prefix + "search.distance_certificate", &o->search.distance_certificate,
         "Skip the samples that an earlier lookup certifies free: a point with exact square "
         "distance d certifies the disc of radius d - robot_radius - clearance...");
  t->Add(prefix + "search.shot_distance", &o->search.shot_distance,
         "try the analytic shot within this distance of the goal [m]");
  t->Add(prefix + "search.shot_time_scales", &o->search.shot_time_scales,
         "Durations tried for the shot, as multiples of the heuristic's optimal T (all > 0).");
  t->Add(prefix + "search.min_shot_duration", &o->search.min_shot_duration,
         "lower bound of a shot's duration [s], > 0");
  t->Add(prefix + "search.start_policy", &o->search.start_policy, "start in collision");
  t->Add(prefix + "search.goal_policy", &o->search.goal_policy, "goal in collision");
  t->Add(prefix + "search.nudge_max_distance", &o->search.nudge_max_distance,
         "search radius of kNearestFree [m], > 0");
  t->Add(prefix + "search.connectivity_check", &o->search.connectivity_check,
         "Before searching, compare the 8-connected components of the map cells that may hold a "
         "free point (free cells whose raw ESDF + half a cell diagonal reaches...");
  t->Add(prefix + "search.max_nodes", &o->search.max_nodes,
         "Node pool limit, >= 0. 0 = derived: twice the number of hash keys, within [200 000, 4 "
         "000 000] (every key is closed at most once).");
  t->Add(prefix + "search.fallback_expansions", &o->search.fallback_expansions,
         "When the search has not reached the goal after this many expansions, or ends with the "
         "node pool full or the open list empty, the grid fallback runs (if on)....");
  t->Add(prefix + "search.grid_fallback", &o->search.grid_fallback,
         "Grid fallback: a shortest 8-connected path over the map cells whose centres are free by "
         "the search's rule (no corner cutting), string-pulled with the...");
  t->Add(prefix + "search.record_expansions", &o->search.record_expansions,
         "keep the expanded nodes for pictures");
  t->Add(prefix + "smoothing.control_point_spacing", &o->smoothing.control_point_spacing,
         "target control point spacing at v_max [m], > 0");
  t->Add(prefix + "smoothing.lambda_smooth", &o->smoothing.lambda_smooth, "jerk weight, >= 0");
  t->Add(prefix + "smoothing.lambda_clearance", &o->smoothing.lambda_clearance,
         "clearance weight, > 0");
  t->Add(prefix + "smoothing.lambda_feasibility", &o->smoothing.lambda_feasibility,
         "velocity / acceleration limit weight, >= 0");
  t->Add(prefix + "smoothing.safe_distance", &o->smoothing.safe_distance,
         "clearance term active below this d [m] (see above)");
  t->Add(prefix + "smoothing.min_clearance", &o->smoothing.min_clearance,
         "Accepted MinSplineDistance [m], >= 0; at most search.clearance / 2 (which the search's "
         "trajectories keep at samples 2 clearance apart; a larger value is an error).");
  t->Add(prefix + "smoothing.samples_per_span", &o->smoothing.samples_per_span,
         "clearance samples per knot span, >= 1");
  t->Add(prefix + "smoothing.max_iterations", &o->smoothing.max_iterations,
         "Ceres iterations per solve, >= 1");
  t->Add(prefix + "smoothing.function_tolerance", &o->smoothing.function_tolerance,
         "Ceres relative cost-change tolerance, > 0");
  t->Add(prefix + "smoothing.max_rebounds", &o->smoothing.max_rebounds,
         "extra solves with doubled lambda_clearance, >= 0");
  t->Add(prefix + "smoothing.shortcut", &o->smoothing.shortcut,
         "Before fitting, straighten the path: greedy string pulling over the raw path with "
         "segments that keep shortcut_clearance (raw points kept where the path runs...");
  t->Add(prefix + "smoothing.shortcut_clearance", &o->smoothing.shortcut_clearance,
         "exact disc clearance kept by shortcuts [m]");
  t->Add(prefix + "smoothing.shortcut_max_length", &o->smoothing.shortcut_max_length,
         "longest shortcut segment [m], > 0");
  t->Add(prefix + "smoothing.optimize", &o->smoothing.optimize, "false: fit and re-time only");
  t->Add(prefix + "smoothing.linear_solver", &o->smoothing.linear_solver,
         "solver of the smoothing problem (banded_lm: our banded Levenberg-Marquardt; else Ceres)");
  t->Add(prefix + "path_spacing", &o->path_spacing,
         "arc-length spacing of GlobalPlan::path [m], > 0");
}

void AddRefine(OptionTable* t, const std::string& prefix, backend::RefineOptions* o) {
  t->Add(prefix + "weights.smoothness", &o->weights.smoothness, "lambda_s, jerk differences; > 0");
  t->Add(prefix + "weights.static_collision", &o->weights.static_collision,
         "lambda_c, {p, v} pairs; >= 0. Far above the reference 0.5-1.5: a stiff penalty keeps the "
         "control points within millimetres of s_f, so the Ceres optimum is Ipopt's...");
  t->Add(prefix + "weights.esdf_clearance", &o->weights.esdf_clearance,
         "ESDF clearance (kEsdf model); >= 0");
  t->Add(prefix + "weights.dynamic_clearance", &o->weights.dynamic_clearance,
         "predicted-obstacle clearance; >= 0");
  t->Add(prefix + "weights.velocity", &o->weights.velocity,
         "lambda_f for velocity control points; >= 0");
  t->Add(prefix + "weights.acceleration", &o->weights.acceleration,
         "lambda_f for acceleration control points; >= 0");
  t->Add(prefix + "weights.fitness", &o->weights.fitness,
         "fit to RefineProblem::reference_points; >= 0");
  t->Add(prefix + "static_model", &o->static_model,
         "static collision model: EGO {p, v} pairs or ESDF clearance");
  t->Add(prefix + "pairs.walk_step", &o->pairs.walk_step,
         "polygon walk step in cells of the inflated grid; (0, 1]");
  t->Add(prefix + "pairs.window_margin", &o->pairs.window_margin,
         "A* window margin around a run [m]; > 0. A window without a path is searched to "
         "exhaustion before it grows: on the 200 map1 problems a 2 m margin did that in...");
  t->Add(prefix + "pairs.window_growths", &o->pairs.window_growths,
         "no detour: double the margin and retry this often; >= 0");
  t->Add(prefix + "pairs.max_expansions", &o->pairs.max_expansions,
         "A* expansion budget per search; >= 1");
  t->Add(prefix + "pairs.heuristic_weight", &o->pairs.heuristic_weight,
         "Weight of the A* heuristic; >= 1. The detour only gives the pairs their direction, so a "
         "weighted search (a path within this factor of the shortest) is enough.");
  t->Add(prefix + "pairs.max_surface_search", &o->pairs.max_surface_search,
         "Longest walk from a point to the obstacle surface along the ESDF gradient [m] (along an "
         "A* direction the walk reaches as far as the A* path); > 0.");
  t->Add(prefix + "check.max_sample_spacing", &o->check.max_sample_spacing,
         "largest distance between samples [m]; > 0");
  t->Add(prefix + "check.max_sample_dt", &o->check.max_sample_dt,
         "largest time between samples [s]; > 0");
  t->Add(prefix + "check.wall_margin", &o->check.wall_margin,
         "required robot-surface-to-wall distance [m]; >= 0");
  t->Add(prefix + "check.obstacle_margin", &o->check.obstacle_margin,
         "required surface-to-surface obstacle distance [m]");
  t->Add(prefix + "check.limit_tolerance", &o->check.limit_tolerance,
         "relative slack on v_max and a_max; >= 0");
  t->Add(prefix + "check.ignore_initial_overlap", &o->check.ignore_initial_overlap,
         "When the start itself is in collision (robot already too close), ignore collisions until "
         "the curve first becomes free, so an escape is not rejected. Reported.");
  t->Add(prefix + "dynamic_margin", &o->dynamic_margin,
         "Safe distance to a predicted obstacle: r_robot + r_obstacle + dynamic_margin [m]; >= 0.");
  t->Add(prefix + "dynamic_penalty_scale", &o->dynamic_penalty_scale,
         "s of the dynamic clearance penalty [m]; > 0.");
  t->Add(prefix + "dynamic_activation", &o->dynamic_activation,
         "A curve sample gets a dynamic term for an obstacle when it comes within safe distance + "
         "this [m] of its prediction (checked again after every solve); >= 0.");
  t->Add(prefix + "dynamic_sample_dt", &o->dynamic_sample_dt,
         "Largest time between dynamic-clearance samples [s]; > 0. The curve is sampled ceil(ts / "
         "this) times per knot span.");
  t->Add(prefix + "max_rebounds", &o->max_rebounds,
         "Rebound restarts: new collisions after a solve add pairs and restart; >= 0.");
  t->Add(prefix + "max_weight_doublings", &o->max_weight_doublings,
         "When the converged curve still collides or exceeds a limit, double the weights of the "
         "violated terms and re-solve at most this often; >= 0.");
  t->Add(prefix + "reference_ts", &o->reference_ts,
         "The weights are tuned at this knot span [s]; > 0. With scale_weights_with_ts, a problem "
         "of another span gets each term weighted so that it stays the same...");
  t->Add(prefix + "scale_weights_with_ts", &o->scale_weights_with_ts,
         "scale the weights from reference_ts to the problem's knot span");
  t->Add(prefix + "retime", &o->retime,
         "Slow the result down uniformly when it exceeds v_max or a_max.");
  t->Add(prefix + "fallback_to_initial", &o->fallback_to_initial,
         "Fallbacks when the refined curve fails the dense check.");
  t->Add(prefix + "fallback_to_quintic", &o->fallback_to_quintic,
         "a fallback when the refined curve fails the dense check (RefineOptions)");
}

void AddLayer(OptionTable* t, const std::string& prefix, ObstacleLayerOptions* o) {
  t->Add(prefix + "park_after_s", &o->park_after_s, "still for this long -> parked [s]; > 0");
  t->Add(prefix + "move_tolerance", &o->move_tolerance,
         "moving less than this from where it stopped is still [m]; > 0");
  t->Add(prefix + "moving_speed", &o->moving_speed,
         "an observed speed above this is moving [m/s]; >= 0");
  t->Add(prefix + "decay_s", &o->decay_s,
         "a parked obstacle unobserved this long is dropped [s]; > 0");
  t->Add(prefix + "margin", &o->margin, "painted as a disc of its radius + margin [m]; >= 0");
}

}  // namespace

OptionTable::OptionTable(ExperimentConfig* config) {
  OptionTable& t = *this;
  ExperimentConfig& c = *config;
  // ExperimentConfig (experiment.hpp).
  t.Add("map", &c.map, "builtin:office or a map_server YAML (needs scenario_files)");
  t.Add("scenario_files", &c.scenario_files,
        "arena-rosnav or stwp scenario files; empty = generated crowds");
  t.Add("suite", &c.suite,
        "a directory of scenes from stwp-scenes; excludes map and scenario_files");
  t.Add("scenario_speeds", &c.scenario_speeds,
        "scenario files and suites: run every file once per speed [m/s]; empty = as in the files");
  t.Add("strict", &c.strict, "scenario files: unknown keys are errors, not warnings");
  t.Add("generators", &c.generators, "waypoint generators (arms): st-wp, sh-wp, sub-wp, goal-only");
  t.Add("local", &c.local, "local planner: cadrl | orca | straight");
  t.Add("obstacles", &c.obstacles, "crowd sizes of generated scenarios");
  t.Add("speeds", &c.speeds, "obstacle speeds of generated scenarios [m/s]");
  t.Add("episodes", &c.episodes, "episodes per cell, >= 1");
  t.Add("seed", &c.seed, "master seed");
  t.Add("door_keep_out", &c.door_keep_out,
        "generated obstacle legs keep this far from the doors on the route [m]; 0 = off");
  t.Add("trigger_range", &c.trigger_range,
        "generated obstacles start when the robot comes this close to where their leg crosses the "
        "route [m]; 0 = from t = 0");
  t.Add("phase_jitter", &c.phase_jitter,
        "scenario files: advance each obstacle along its cycle by a seeded time in [-J, J] s; 0 = "
        "as written");
  // Run settings: not in the manifest's configuration (they change no result).
  t.Add("jobs", &c.jobs, "worker threads (results do not depend on it)");
  t.Add("out", &c.out, "output directory");
  t.Add("traces_per_cell", &c.traces_per_cell, "episodes per cell whose trace is drawn");
  for (NamedOption& o : options_)
    if (o.name == "jobs" || o.name == "out" || o.name == "traces_per_cell") o.identity = false;
  // SimOptions (sim/simulator.hpp); record_trace is decided per episode by traces_per_cell.
  t.Add("sim.physics_dt", &c.sim.physics_dt, "physics step [s]; > 0 and <= 0.05");
  t.Add("sim.waypoint_period", &c.sim.waypoint_period,
        "waypoint generator period [s]; a multiple of physics_dt");
  t.Add("sim.local_period", &c.sim.local_period,
        "local planner period [s]; a multiple of physics_dt");
  t.Add("sim.collision_distance", &c.sim.collision_distance,
        "centre-to-surface distance below which a collision event fires [m]; > 0");
  t.Add("sim.rearm_distance", &c.sim.rearm_distance,
        "a source re-arms once the distance exceeds this [m]; >= collision_distance");
  t.Add("sim.occlusion", &c.sim.occlusion,
        "walls hide dynamic obstacles (ray march on the raw grid)");
  t.Add("sim.allow_reverse", &c.sim.allow_reverse,
        "differential drive: allow v < 0 (down to -v_max)");
  t.Add("sim.stop_after_collisions", &c.sim.stop_after_collisions,
        "end the episode at this many collisions; 0 = never (the paper's protocol runs to goal "
        "or time limit); >= 0");
  t.Add("sim.trace_every", &c.sim.trace_every, "physics steps per trace frame; >= 1");
  t.Add("sim.catch_planner_exceptions", &c.sim.catch_planner_exceptions,
        "a throwing planner ends the episode with kPlannerError instead of propagating");
  t.Add("sim.stuck_after_s", &c.sim.stuck_after_s,
        "RunEpisode's no-progress detector: when the robot's path distance to the goal (on the "
        "inflated static map) has not fallen by progress_epsilon for this long,...");
  t.Add("sim.progress_epsilon", &c.sim.progress_epsilon, "[m]; > 0");
  t.Add("sim.still_speed", &c.sim.still_speed,
        "Below this speed the robot counts as standing still (EpisodeResult::max_still_s) [m/s].");
  t.Add("sim.frozen_after_s", &c.sim.frozen_after_s,
        "A timeout whose longest standstill lasted at least this long is a frozen timeout "
        "(EpisodeResult::frozen) [s]; > 0.");
  t.Add("sim.check_reachable", &c.sim.check_reachable,
        "RunEpisode ends at t = 0 with kUnreachable when no path joins start and goal on the "
        "inflated static map.");
  t.Add("sim.blocked_after_stuck", &c.sim.blocked_after_stuck,
        "After this many stuck events in a row (no progress in between), RunEpisode ends the "
        "episode with kBlocked when no path joins the robot and the goal around...");
  t.Add("sim.time_limit", &c.sim.time_limit,
        "episode limit [s] (unset: the scenario's, default 180); > 0");
  t.Add("sim.goal_tolerance", &c.sim.goal_tolerance,
        "[m] (unset: the scenario's, default 0.5); > 0");
  t.Add("sim.sensing_range", &c.sim.sensing_range,
        "[m] (unset: the scenario's robot, default 3.5); > 0");
  t.Add("sim.holonomic", &c.sim.holonomic, "holonomic robot instead of differential drive");
  // PlannerSettings (planners.hpp): the shorthands, then every module's options.
  t.Add("planners.backend", &c.planners.backend, "ST-WP back-end: ceres | ipopt | none");
  t.Add("planners.ceres_solver", &c.planners.ceres_solver,
        "ST-WP's Ceres solver by name; empty = the refiner's default");
  t.Add("planners.use_frontend", &c.planners.use_frontend,
        "ST-WP: false = straight initial path (ablation)");
  t.Add("planners.landmarks_final_goal_only", &c.planners.landmarks_final_goal_only,
        "ablation: the mid target is the final goal, not the next landmark");
  t.Add("planners.subgoal_lead", &c.planners.subgoal_lead,
        "ST-WP: subgoal at most this far ahead in trajectory time [s]; 0 = no limit; < 0 = default "
        "(3 s)");
  t.Add("planners.cadrl_weights", &c.planners.cadrl_weights,
        "CADRL weight file; empty = the committed model");
  t.Add("planners.obstacle_layer", &c.planners.obstacle_layer,
        "parked obstacles join every generator's global plan; false = the paper's set-up");
  // The module option structs: SUB-WP, SH-WP, ST-WP, ORCA, CADRL.
  AddGlobalPlanner(&t, "planners.sub_wp.planner.", &c.planners.sub_wp.planner);
  t.Add("planners.sub_wp.spacing", &c.planners.sub_wp.spacing,
        "waypoint spacing along the path [m], > 0");
  t.Add("planners.sub_wp.reach_radius", &c.planners.sub_wp.reach_radius,
        "advance when this close to the current waypoint [m], > 0");
  t.Add("planners.sub_wp.goal_radius", &c.planners.sub_wp.goal_radius,
        "the goal becomes the subgoal within this distance [m], >= 0");
  t.Add("planners.sub_wp.planning_budget_s", &c.planners.sub_wp.planning_budget_s,
        "Wall-clock safety cap of one global plan [s], > 0; the expansion limit is the budget that "
        "decides (the cap fires only on an overloaded machine, and is counted).");
  t.Add("planners.sub_wp.planning_max_expansions", &c.planners.sub_wp.planning_max_expansions,
        "expansion limit of one plan, > 0");
  AddLayer(&t, "planners.sub_wp.layer.", &c.planners.sub_wp.layer);
  AddGlobalPlanner(&t, "planners.sh_wp.planner.", &c.planners.sh_wp.planner);
  t.Add("planners.sh_wp.horizon", &c.planners.sh_wp.horizon, "H [m], > tolerance");
  t.Add("planners.sh_wp.tolerance", &c.planners.sh_wp.tolerance,
        "the annulus is (H - tol, H + tol) [m], > 0");
  t.Add("planners.sh_wp.goal_radius", &c.planners.sh_wp.goal_radius,
        "the goal becomes the subgoal within this distance [m], >= 0");
  t.Add("planners.sh_wp.min_replan_interval", &c.planners.sh_wp.min_replan_interval,
        "simulated seconds between replans, >= 0");
  t.Add("planners.sh_wp.forward_only", &c.planners.sh_wp.forward_only,
        "Only path points after the robot's progress point (the nearest path point, searched "
        "forward from the last one) count, so the subgoal never jumps back along...");
  t.Add("planners.sh_wp.progress_window", &c.planners.sh_wp.progress_window,
        "Arc-length window [m] in which the progress point may move forward per call, > 0.");
  t.Add("planners.sh_wp.require_line_of_sight", &c.planners.sh_wp.require_line_of_sight,
        "Deviation from the reference rule (false there): the subgoal is taken from the part of "
        "the path ahead that the robot can see (the visible prefix: up to the first path...");
  t.Add("planners.sh_wp.line_of_sight_margin", &c.planners.sh_wp.line_of_sight_margin,
        "A path point is in line of sight when the robot's disc, swept along the segment from the "
        "robot to it, keeps this margin from the raw map [m], >= 0: the raw...");
  t.Add("planners.sh_wp.planning_budget_s", &c.planners.sh_wp.planning_budget_s,
        "Wall-clock safety cap of one global plan [s], > 0 (see SubsamplingWaypointsOptions).");
  t.Add("planners.sh_wp.planning_max_expansions", &c.planners.sh_wp.planning_max_expansions,
        "expansion limit of one plan, > 0");
  AddLayer(&t, "planners.sh_wp.layer.", &c.planners.sh_wp.layer);
  AddGlobalPlanner(&t, "planners.st_wp.global.", &c.planners.st_wp.global);
  t.Add("planners.st_wp.landmarks.dt", &c.planners.st_wp.landmarks.dt, "integration step [s], > 0");
  t.Add("planners.st_wp.landmarks.delta_theta_threshold",
        &c.planners.st_wp.landmarks.delta_theta_threshold, "20 deg [rad], > 0");
  t.Add("planners.st_wp.landmarks.min_distance", &c.planners.st_wp.landmarks.min_distance,
        "D_th: min spacing between landmarks [m], >= 0");
  t.Add("planners.st_wp.landmarks.goal_exclusion_distance",
        &c.planners.st_wp.landmarks.goal_exclusion_distance,
        "no landmark this close to the goal [m], >= 0");
  t.Add("planners.st_wp.landmarks.reset_on_sign_change",
        &c.planners.st_wp.landmarks.reset_on_sign_change, "reset dtheta when omega changes sign");
  t.Add("planners.st_wp.landmarks.landmark_on_reversal",
        &c.planners.st_wp.landmarks.landmark_on_reversal, "emit a landmark when the turn reverses");
  t.Add("planners.st_wp.landmarks.reversal_min_turn", &c.planners.st_wp.landmarks.reversal_min_turn,
        "|dtheta| before a reversal to count");
  t.Add("planners.st_wp.landmarks.omega_deadband", &c.planners.st_wp.landmarks.omega_deadband,
        "|omega| below this has no sign [rad/s], >= 0");
  t.Add("planners.st_wp.landmarks.min_speed", &c.planners.st_wp.landmarks.min_speed,
        "heading defined above this speed [m/s], > 0");
  t.Add("planners.st_wp.frontend.graph.horizon", &c.planners.st_wp.frontend.graph.horizon,
        "planning horizon T_h [s], > 0");
  t.Add("planners.st_wp.frontend.graph.slice_dt", &c.planners.st_wp.frontend.graph.slice_dt,
        "slice step [s], > 0 and <= horizon");
  t.Add("planners.st_wp.frontend.graph.frame_points", &c.planners.st_wp.frontend.graph.frame_points,
        "frame points in the robot frame at t = 0 (x ahead, y left) [m], finite");
  t.Add("planners.st_wp.frontend.graph.range_slack", &c.planners.st_wp.frontend.graph.range_slack,
        "Obstacles farther than RobotParams::sensing_range + this from the robot at t = 0 are left "
        "out of the graph [m], >= 0.");
  t.Add("planners.st_wp.frontend.search.drive_speeds",
        &c.planners.st_wp.frontend.search.drive_speeds,
        "Drive speeds [m/s], each in (0, RobotParams::v_max]. Reference: v_max, 0.6 v_max, 0.3.");
  t.Add("planners.st_wp.frontend.search.safety_margin",
        &c.planners.st_wp.frontend.search.safety_margin,
        "SAFE_DIST = robot radius + obstacle radius + safety_margin [m], >= 0.");
  t.Add("planners.st_wp.frontend.search.edge_obstacle_radius",
        &c.planners.st_wp.frontend.search.edge_obstacle_radius,
        "Obstacle radius used for the edge-length test (edges shorter than robot radius + this + "
        "safety_margin give no samples) [m], >= 0.");
  t.Add("planners.st_wp.frontend.search.edge_samples",
        &c.planners.st_wp.frontend.search.edge_samples,
        "Points spread along each long-enough edge (k), >= 1; more on the first expansion.");
  t.Add("planners.st_wp.frontend.search.first_edge_samples",
        &c.planners.st_wp.frontend.search.first_edge_samples,
        "edge_samples on the first expansion (from the robot), >= 1");
  t.Add("planners.st_wp.frontend.search.t_safe", &c.planners.st_wp.frontend.search.t_safe,
        "A drive whose collision is nearer than this is rejected; otherwise it is shortened to end "
        "t_safe before the collision [s], > 0.");
  t.Add("planners.st_wp.frontend.search.min_shortened_length",
        &c.planners.st_wp.frontend.search.min_shortened_length,
        "A shortened drive is kept only when it is at least this long [m], > 0.");
  t.Add("planners.st_wp.frontend.search.always_try_target",
        &c.planners.st_wp.frontend.search.always_try_target,
        "Also try the target itself from every node, not only from the triangles that have it as a "
        "corner (an \"analytic shot\" as in hybrid A*).");
  t.Add("planners.st_wp.frontend.search.wait_durations",
        &c.planners.st_wp.frontend.search.wait_durations,
        "Extra actions that stand still for these durations [s] (each > 0); empty = none.");
  t.Add("planners.st_wp.frontend.search.heuristic_speed",
        &c.planners.st_wp.frontend.search.heuristic_speed, "[m/s], > 0 (reference: v_min)");
  t.Add("planners.st_wp.frontend.search.avoid_weight",
        &c.planners.st_wp.frontend.search.avoid_weight, ">= 0");
  t.Add("planners.st_wp.frontend.search.xy_resolution",
        &c.planners.st_wp.frontend.search.xy_resolution, "[m], > 0");
  t.Add("planners.st_wp.frontend.search.time_resolution",
        &c.planners.st_wp.frontend.search.time_resolution, "[s], > 0");
  t.Add("planners.st_wp.frontend.search.goal_tolerance",
        &c.planners.st_wp.frontend.search.goal_tolerance,
        "The search succeeds at a node within this distance of the (clipped) target [m], > 0.");
  t.Add("planners.st_wp.frontend.search.max_node_time",
        &c.planners.st_wp.frontend.search.max_node_time,
        "Nodes whose time exceeds this are not generated [s], > 0. Obstacles keep moving at "
        "constant velocity beyond the graph horizon for the collision checks.");
  t.Add("planners.st_wp.frontend.search.max_nodes", &c.planners.st_wp.frontend.search.max_nodes,
        "Bounded node pool: the search stops (best so far) when this many candidate children "
        "(checked or not) have been created, >= 2.");
  t.Add("planners.st_wp.frontend.search.max_expansions",
        &c.planners.st_wp.frontend.search.max_expansions,
        "The search stops (best so far, kApproximate) after this many expansions, >= 1. Most "
        "targets that can be reached at all are reached within a few dozen...");
  t.Add("planners.st_wp.frontend.search.wall_clearance",
        &c.planners.st_wp.frontend.search.wall_clearance,
        "Required clearance between the robot disc and the walls, from the static ESDF [m].");
  t.Add("planners.st_wp.frontend.search.escape_allowance",
        &c.planners.st_wp.frontend.search.escape_allowance,
        "Escape mode: an obstacle (wall) closer than SAFE_DIST (the wall clearance) at the start "
        "may come this much closer than at the start, no more [m], >= 0.");
  t.Add("planners.st_wp.frontend.search.output_dt", &c.planners.st_wp.frontend.search.output_dt,
        "Step of the output path [s], > 0.");
  AddRefine(&t, "planners.st_wp.ceres.refine.", &c.planners.st_wp.ceres.refine);
  t.Add("planners.st_wp.ceres.max_iterations", &c.planners.st_wp.ceres.max_iterations,
        "per solve; >= 1");
  t.Add("planners.st_wp.ceres.function_tolerance", &c.planners.st_wp.ceres.function_tolerance,
        "Relative cost change to stop; > 0. At 1e-4 the 200 map1 problems end 2 iterations earlier "
        "(median) than at Ceres' 1e-6 with the same final smoothness; the...");
  t.Add("planners.st_wp.ceres.gradient_tolerance", &c.planners.st_wp.ceres.gradient_tolerance,
        "max-norm of the projected gradient; > 0");
  t.Add("planners.st_wp.ceres.parameter_tolerance", &c.planners.st_wp.ceres.parameter_tolerance,
        "relative step size to stop; > 0");
  t.Add("planners.st_wp.ceres.lbfgs_rank", &c.planners.st_wp.ceres.lbfgs_rank,
        "L-BFGS memory (EGO-Planner: 16); >= 1");
  t.Add("planners.st_wp.ceres.sparse_library", &c.planners.st_wp.ceres.sparse_library,
        "Library behind SPARSE_NORMAL_CHOLESKY: \"suite_sparse\" | \"cx_sparse\" | "
        "\"eigen_sparse\" (must be compiled into Ceres).");
  t.Add("planners.st_wp.ceres.block_layout", &c.planners.st_wp.ceres.block_layout,
        "Least-squares methods: how the terms become residual and parameter blocks (the objective "
        "is the same in every layout).");
  t.Add("planners.st_wp.ceres.group_points", &c.planners.st_wp.ceres.group_points,
        "kPerGroup: free control points per parameter block; >= 1.");
  t.Add("planners.st_wp.ceres.jacobi_scaling", &c.planners.st_wp.ceres.jacobi_scaling,
        "Trust region: scale the columns of the Jacobian by their norms (Ceres' default). Off: "
        "every parameter is a control-point coordinate in metres, so there is...");
  AddRefine(&t, "planners.st_wp.ipopt.refine.", &c.planners.st_wp.ipopt.refine);
  t.Add("planners.st_wp.ipopt.exact_hessian", &c.planners.st_wp.ipopt.exact_hessian,
        "false: hessian_approximation limited-memory. The kEsdf model always uses limited-memory "
        "(the bilinear ESDF has no second derivative).");
  t.Add("planners.st_wp.ipopt.max_iterations", &c.planners.st_wp.ipopt.max_iterations,
        "per solve; >= 1");
  t.Add("planners.st_wp.ipopt.tolerance", &c.planners.st_wp.ipopt.tolerance, "Ipopt `tol`; > 0");
  t.Add("planners.st_wp.ipopt.acceptable_tolerance", &c.planners.st_wp.ipopt.acceptable_tolerance,
        "Ipopt `acceptable_tol`; > 0");
  t.Add("planners.st_wp.ipopt.print_level", &c.planners.st_wp.ipopt.print_level,
        "Ipopt `print_level`, 0..12");
  t.Add("planners.st_wp.subgoal.sample_dt", &c.planners.st_wp.subgoal.sample_dt,
        "spline sampling step [s]; > 0");
  t.Add("planners.st_wp.subgoal.horizon", &c.planners.st_wp.subgoal.horizon, "H [m]; > tolerance");
  t.Add("planners.st_wp.subgoal.tolerance", &c.planners.st_wp.subgoal.tolerance,
        "annulus half-width [m]; > 0");
  t.Add("planners.st_wp.subgoal.goal_radius", &c.planners.st_wp.subgoal.goal_radius,
        "the goal is the subgoal within this distance [m]; >= 0");
  t.Add(
      "planners.st_wp.subgoal.require_line_of_sight",
      &c.planners.st_wp.subgoal.require_line_of_sight,
      "Deviation from the reference rule (as SH-WP's): with a map, only the visible prefix of the "
      "trajectory counts (up to the first sample hidden from the robot by the raw...");
  t.Add("planners.st_wp.subgoal.line_of_sight_margin",
        &c.planners.st_wp.subgoal.line_of_sight_margin,
        "A sample is visible when the robot's disc, swept along the segment robot -> sample, keeps "
        "this margin from the raw map [m], >= 0: the raw ESDF along the...");
  t.Add("planners.st_wp.control_point_distance", &c.planners.st_wp.control_point_distance,
        "knot span ts = this / v_max [m]; > 0");
  t.Add("planners.st_wp.clearance", &c.planners.st_wp.clearance, "s_f of the refinement [m]; > 0");
  t.Add("planners.st_wp.replan_interval", &c.planners.st_wp.replan_interval,
        "mid replan at least this often [s]; > 0");
  t.Add("planners.st_wp.landmark_reach_radius", &c.planners.st_wp.landmark_reach_radius,
        "advance the mid target within this [m]; > 0");
  t.Add("planners.st_wp.max_mid_failures", &c.planners.st_wp.max_mid_failures,
        "consecutive failures before a global replan; >= 1");
  t.Add("planners.st_wp.min_global_replan_interval", &c.planners.st_wp.min_global_replan_interval,
        "simulated seconds between global replans; >= 0");
  t.Add("planners.st_wp.keep_trajectory_s", &c.planners.st_wp.keep_trajectory_s,
        "A failed mid plan keeps the previous trajectory this long [s]; >= 0.");
  t.Add("planners.st_wp.hold_distance", &c.planners.st_wp.hold_distance,
        "a subgoal this close [m] because the timed plan waits is a hold: the local planner "
        "stops there; 0 = never");
  t.Add("planners.st_wp.global_budget_s", &c.planners.st_wp.global_budget_s, "one global plan");
  t.Add("planners.st_wp.global_max_expansions", &c.planners.st_wp.global_max_expansions,
        "of one global plan; >= 1");
  t.Add("planners.st_wp.frontend_budget_s", &c.planners.st_wp.frontend_budget_s,
        "one front-end call");
  t.Add("planners.st_wp.backend_budget_s", &c.planners.st_wp.backend_budget_s, "one refinement");
  AddLayer(&t, "planners.st_wp.layer.", &c.planners.st_wp.layer);
  t.Add("planners.st_wp.backend_max_iterations", &c.planners.st_wp.backend_max_iterations,
        "Solver iterations of one refinement; >= 1. Bounds the cycle deterministically: a hopeless "
        "refinement stops here and the fallbacks take over.");
  t.Add("planners.orca.orca.time_horizon", &c.planners.orca.orca.time_horizon,
        "Time horizon tau for other agents [s]: avoid collisions within tau (reference: 5 s).");
  t.Add("planners.orca.orca.time_horizon_static", &c.planners.orca.orca.time_horizon_static,
        "Time horizon for static obstacles (walls) [s]; shorter so walls only matter nearby.");
  t.Add("planners.orca.orca.responsibility", &c.planners.orca.orca.responsibility,
        "Share of the avoidance this agent takes against a reactive neighbour (paper: 1/2).");
  t.Add("planners.orca.orca.collision_time_step", &c.planners.orca.orca.collision_time_step,
        "Period used to resolve pairs that already overlap [s] (push apart within one step).");
  t.Add("planners.orca.orca.neighbor_distance", &c.planners.orca.orca.neighbor_distance,
        "Neighbours further than this (centre to centre) are ignored [m].");
  t.Add("planners.orca.orca.max_neighbors", &c.planners.orca.orca.max_neighbors,
        "At most this many nearest neighbours give half-planes.");
  t.Add("planners.orca.obstacles_reactive", &c.planners.orca.obstacles_reactive,
        "Treat observed obstacles as reactive (each side takes half, as in ORCA). False: the "
        "robot takes the full avoidance, right for scripted obstacles that ignore it.");
  t.Add("planners.orca.radius_margin", &c.planners.orca.radius_margin,
        "Added to the robot radius in every half-plane [m]; covers the collision margin and the "
        "lag of a differential drive following a holonomic velocity.");
  t.Add("planners.orca.wall_range", &c.planners.orca.wall_range,
        "Range and angular sectors of the wall discs taken from the raw static map.");
  t.Add("planners.orca.wall_sectors", &c.planners.orca.wall_sectors,
        "angular sectors of the wall scan");
  t.Add("planners.orca.heading_gain", &c.planners.orca.heading_gain,
        "Heading controller for differential drive: omega = gain * heading error (clamped).");
  t.Add("planners.orca.goal_slowdown_distance", &c.planners.orca.goal_slowdown_distance,
        "Start slowing down this far from a subgoal that is the final goal [m].");
  t.Add("planners.orca.symmetry_breaking_angle", &c.planners.orca.symmetry_breaking_angle,
        "Clockwise turn of the preferred velocity [rad] (see OrcaCrowdOptions).");
  t.Add("planners.cadrl.lookahead_time", &c.planners.cadrl.lookahead_time,
        "One-step look-ahead horizon [s]: each action is held this long. CrowdNav's holonomic "
        "robot uses 0.25 s; a differential drive with omega_max 1 rad/s and...");
  t.Add("planners.cadrl.propagation_step", &c.planners.cadrl.propagation_step,
        "Propagation step [s]; equal to the simulator's physics step.");
  t.Add("planners.cadrl.speed_fractions", &c.planners.cadrl.speed_fractions,
        "Speed targets f * v_pref for each f in [0, 1] (the simulator ramps to them at a_max).");
  t.Add("planners.cadrl.omega_fractions", &c.planners.cadrl.omega_fractions,
        "Turn-rate targets: f * omega_max for each f.");
  t.Add("planners.cadrl.reward.gamma", &c.planners.cadrl.reward.gamma,
        "discount per metre at v_pref: gamma^(t * v_pref)");
  t.Add("planners.cadrl.reward.goal_reward", &c.planners.cadrl.reward.goal_reward,
        "reaching the (sub)goal");
  t.Add("planners.cadrl.reward.collision_reward", &c.planners.cadrl.reward.collision_reward,
        "surface gap below the collision margin");
  t.Add("planners.cadrl.reward.discomfort_distance", &c.planners.cadrl.reward.discomfort_distance,
        "gaps below this are penalised [m]");
  t.Add("planners.cadrl.reward.discomfort_offset", &c.planners.cadrl.reward.discomfort_offset,
        "reward -0.1 - gap/2 inside the discomfort band");
  t.Add("planners.cadrl.reward.discomfort_slope", &c.planners.cadrl.reward.discomfort_slope,
        "reward per metre of gap inside the discomfort band");
  t.Add("planners.cadrl.reward.collision_margin", &c.planners.cadrl.reward.collision_margin,
        "Gaps are measured beyond this margin [m]: the simulator counts a collision when the "
        "centre-to-surface distance is < radius + 0.05, so a \"collision\" here...");
  t.Add("planners.cadrl.goal_tolerance", &c.planners.cadrl.goal_tolerance,
        "The look-ahead counts as reaching the subgoal within this distance [m].");
  t.Add("planners.cadrl.lookahead_safety_margin", &c.planners.cadrl.lookahead_safety_margin,
        "Extra gap [m] that the look-ahead treats as a collision, on top of the reward's margin: a "
        "buffer for the error of the constant-velocity prediction of the...");
  t.Add("planners.cadrl.max_neighbors", &c.planners.cadrl.max_neighbors,
        "Only the nearest this many neighbours (by surface gap) enter the minimum.");
  t.Add("planners.cadrl.wall_clearance", &c.planners.cadrl.wall_clearance,
        "Reject actions whose look-ahead or braking path has less wall clearance [m].");
  t.Add("planners.cadrl.decision_period", &c.planners.cadrl.decision_period,
        "Act() reuses the previous decision until this much simulated time passed [s]; 0 = decide "
        "at every call.");
  t.Add("planners.cadrl.pass_through_distance", &c.planners.cadrl.pass_through_distance,
        "A subgoal that is not the final goal (LocalObservation::subgoal_is_goal false) is a point "
        "to drive through, not to stop at: when it is closer than this [m],...");
  t.Add("planners.cadrl.stall_time", &c.planners.cadrl.stall_time,
        "Stall recovery. The value only knows the straight line to the subgoal and walls only veto "
        "actions, so when every action toward the subgoal is vetoed (the...");
  t.Add("planners.cadrl.stall_distance", &c.planners.cadrl.stall_distance,
        "stalled: the robot stayed within this for stall_time [m]");
  t.Add("planners.cadrl.recovery_margin", &c.planners.cadrl.recovery_margin,
        "stall recovery: margin of the disc line-of-sight test to the subgoal [m]");
  t.Add("planners.cadrl.recovery_time", &c.planners.cadrl.recovery_time,
        "stall recovery: at most this long [s]");
}

json NamedOptionsJson(const ExperimentConfig& config) {
  ExperimentConfig copy = config;
  const OptionTable table(&copy);
  json out = json::object();
  for (const NamedOption& o : table.options()) {
    if (!o.identity) continue;
    json* node = &out;
    std::size_t begin = 0;
    for (std::size_t dot; (dot = o.name.find('.', begin)) != std::string::npos; begin = dot + 1)
      node = &(*node)[o.name.substr(begin, dot - begin)];
    (*node)[o.name.substr(begin)] = o.get();
  }
  return out;
}

bool ValueFromJson(const json& j, OptionValue* v) {
  auto text = [](const json& x, std::string* out) {
    if (x.is_string()) {
      *out = x.get<std::string>();
    } else if (x.is_null()) {
      *out = "null";
    } else if (x.is_boolean() || x.is_number()) {
      *out = x.dump();
    } else {
      return false;
    }
    return true;
  };
  if (j.is_array()) {
    v->is_list = true;
    for (const json& item : j) {
      std::string s;
      if (item.is_array() && item.size() == 2) {  // a point [x, y] of a list of points
        std::string x, y;
        if (!text(item[0], &x) || !text(item[1], &y)) return false;
        s = x + ":" + y;
      } else if (!text(item, &s)) {
        return false;
      }
      v->items.push_back(s);
    }
    return true;
  }
  return text(j, &v->text);
}

namespace {

[[noreturn]] void Unknown(const OptionTable& table, const std::string& where,
                          const std::string& name) {
  std::string near;
  for (const std::string& n : table.Nearest(name)) near += (near.empty() ? "" : ", ") + n;
  throw OptionError(where + ": unknown option \"" + name + "\"; nearest known: " + near +
                    " (stwp-experiment --list-options lists all)");
}

void Walk(const json& j, const std::string& prefix, const std::string& source,
          const OptionTable& table, std::vector<std::string>* seen) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string name = prefix + it.key();
    if (it.value().is_object()) {
      Walk(it.value(), name + ".", source, table, seen);
      continue;
    }
    const NamedOption* o = table.Find(name);
    if (o == nullptr) Unknown(table, source, name);
    OptionValue v;
    std::string why;
    if (!ValueFromJson(it.value(), &v)) why = "not a value (nested list)";
    if (!why.empty() || !o->set(v, &why)) {
      throw OptionError(source + ": option " + name + " = " + it.value().dump() + ": " + why +
                        " (type " + o->type + ")");
    }
    seen->push_back(name);
  }
}

json YamlToJson(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      json out = json::object();
      for (const auto& kv : node) out[kv.first.as<std::string>()] = YamlToJson(kv.second);
      return out;
    }
    case YAML::NodeType::Sequence: {
      json out = json::array();
      for (const auto& item : node) out.push_back(YamlToJson(item));
      return out;
    }
    case YAML::NodeType::Scalar:
      return node.Scalar();
    default:
      return json();
  }
}

void Validate(const ExperimentConfig& config, const std::string& where) {
  std::string error;
  if (!config.IsValid(&error)) throw OptionError(where + ": rejected: " + error);
}

}  // namespace

void ApplyOptionsJson(const json& j, const std::string& source, bool require_all,
                      ExperimentConfig* config) {
  if (!j.is_object()) throw OptionError(source + ": must be an object of options by name");
  const OptionTable table(config);
  std::vector<std::string> seen;
  Walk(j, "", source, table, &seen);
  if (!require_all) return;
  for (const NamedOption& o : table.options()) {
    if (o.identity && std::find(seen.begin(), seen.end(), o.name) == seen.end())
      throw OptionError(source + ": option " + o.name + " missing");
  }
}

void ApplyConfigFile(const std::string& path, ExperimentConfig* config) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::ifstream in(path);
  if (!in) throw OptionError("--config " + path + ": cannot be read");
  json j;
  try {
    if (ext == ".json") {
      j = json::parse(in);
    } else if (ext == ".yaml" || ext == ".yml") {
      j = YamlToJson(YAML::Load(in));
    } else {
      throw OptionError("--config " + path + ": not .json, .yaml or .yml");
    }
  } catch (const OptionError&) {
    throw;
  } catch (const std::exception& e) {
    throw OptionError("--config " + path + ": malformed: " + e.what());
  }
  if (j.is_null()) return;  // an empty YAML file
  ApplyOptionsJson(j, "--config " + path, false, config);
  Validate(*config, "--config " + path);
}

void ApplySets(const std::vector<std::string>& sets, ExperimentConfig* config) {
  if (sets.empty()) return;
  const OptionTable table(config);
  std::vector<const NamedOption*> applied;
  for (const std::string& s : sets) {
    const std::size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw OptionError("--set " + s + ": must be NAME=VALUE");
    const std::string name = Trim(s.substr(0, eq));
    const NamedOption* o = table.Find(name);
    if (o == nullptr) Unknown(table, "--set " + s, name);
    OptionValue v;
    v.text = s.substr(eq + 1);
    std::string why;
    if (!o->set(v, &why))
      throw OptionError("--set " + s + ": option " + name + " = \"" + v.text + "\": " + why +
                        " (type " + o->type + ")");
    applied.push_back(o);
  }
  std::string error;
  if (config->IsValid(&error)) return;
  // Name the --set the message is about: the last one whose field name it mentions.
  for (std::size_t i = sets.size(); i-- > 0;) {
    const std::string& name = applied[i]->name;
    const std::string leaf =
        name.substr(name.rfind('.') == std::string::npos ? 0 : name.rfind('.') + 1);
    if (error.find(leaf + " = ") != std::string::npos ||
        error.find(leaf + ":") != std::string::npos)
      throw OptionError("--set " + sets[i] + ": rejected: " + error);
  }
  std::string all;
  for (const std::string& s : sets) all += " " + s;
  throw OptionError("--set" + all + ": rejected: " + error);
}

std::string ConfigFileArgument(int argc, const char* const* argv) {
  std::string file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    if (a == "--config" && i + 1 < argc) file = argv[++i];
    if (a.rfind("--config=", 0) == 0) file = a.substr(9);
  }
  return file;
}

std::string DescribeOptions(const ExperimentConfig& config) {
  ExperimentConfig copy = config;
  const OptionTable table(&copy);
  std::ostringstream os;
  for (const NamedOption& o : table.options()) {
    os << o.name << " (" << o.type << ") = " << o.get().dump()
       << (o.identity ? "" : " [run setting]") << "\n    " << o.doc << "\n";
  }
  return os.str();
}

}  // namespace stwp::experiments
