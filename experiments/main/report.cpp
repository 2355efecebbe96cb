#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "experiment.hpp"
#include "figures.hpp"
#include "records.hpp"
#include "stats.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/sim/svg.hpp"
#include "stwp_build_info.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Aggregate over the episodes of one (generator, cell), or of one generator over a group.
struct Row {
  std::string generator;
  std::string group;
  std::string label;  ///< the cell's label; empty for a group's total
  int num_obstacles = 0;
  double speed = 0.0;
  std::string speed_label;
  int episodes = 0, successes = 0, successes_lt3 = 0, reached = 0, timeouts = 0,
      frozen_timeouts = 0, collisions = 0, stuck_events = 0, stuck_episodes = 0,
      wall_clock_caps = 0, ended_at_start = 0;
  int obstacles_placed = 0;  ///< summed over the episodes
  std::map<std::string, int> fallbacks;  ///< fallback kind -> times taken, over the episodes
  int fallback_episodes = 0;             ///< episodes with at least one fallback
  std::vector<double> time_to_goal, path_length, min_clearance, generator_p95, subgoals;
  double sim_time = 0.0, wall_time = 0.0;

  void Add(const EpisodeRecord& r) {
    ++episodes;
    obstacles_placed += r.obstacles_placed;
    const EpisodeResult& e = r.result;
    successes += e.success ? 1 : 0;
    successes_lt3 += e.success_lt3 ? 1 : 0;
    reached += e.reached_goal ? 1 : 0;
    timeouts += e.status == EpisodeStatus::kTimeout ? 1 : 0;
    frozen_timeouts += e.frozen ? 1 : 0;
    collisions += e.collisions;
    stuck_events += static_cast<int>(e.stuck_events.size());
    stuck_episodes += e.stuck_events.empty() ? 0 : 1;
    wall_clock_caps += e.wall_clock_caps;
    for (const auto& [kind, count] : e.fallbacks) fallbacks[kind] += count;
    fallback_episodes += e.fallbacks.empty() ? 0 : 1;
    ended_at_start += (e.status == EpisodeStatus::kUnreachable ||
                       e.status == EpisodeStatus::kInvalidStart ||
                       e.status == EpisodeStatus::kInvalidGoal ||
                       e.status == EpisodeStatus::kInvalidScenario)
                          ? 1
                          : 0;
    if (e.time_to_goal) time_to_goal.push_back(*e.time_to_goal);
    if (e.reached_goal) path_length.push_back(e.path_length);
    if (std::isfinite(e.min_clearance)) min_clearance.push_back(e.min_clearance);
    generator_p95.push_back(e.timings.generator.p95 * 1e3);
    subgoals.push_back(e.subgoal_count);
    sim_time += e.time;
    wall_time += e.timings.episode_wall_time_s;
  }
};

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string Fixed(double x, int digits) {
  if (!std::isfinite(x)) return "–";
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << x;
  return os.str();
}

std::pair<double, double> Wilson(int k, int n) {
  const Interval ci = WilsonInterval(k, n);
  return {ci.low, ci.high};
}

int GeneratorIndex(const ExperimentConfig& config, const std::string& g) {
  return static_cast<int>(std::find(config.generators.begin(), config.generators.end(), g) -
                          config.generators.begin());
}

/// One row per (cell, generator), in cell order.
std::vector<Row> Aggregate(const ExperimentConfig& config, const ExperimentResult& result) {
  std::map<std::tuple<int, int>, Row> rows;  // (cell, generator index)
  for (const auto& r : result.records) {
    Row& row = rows[{r.cell, GeneratorIndex(config, r.generator)}];
    row.generator = r.generator;
    row.group = r.group;
    row.label = r.label;
    row.num_obstacles = r.num_obstacles;
    row.speed = r.speed;
    row.speed_label = r.speed_label;
    row.Add(r);
  }
  std::vector<Row> out;
  for (auto& [key, row] : rows) out.push_back(std::move(row));
  return out;
}

/// The groups in order of first appearance.
std::vector<std::string> Groups(const ExperimentResult& result) {
  std::vector<std::string> groups;
  for (const auto& r : result.records)
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  return groups;
}

/// One row per generator over every episode of `group` ("" = all).
std::vector<Row> Totals(const ExperimentConfig& config, const ExperimentResult& result,
                        const std::string& group) {
  std::map<int, Row> rows;
  for (const auto& r : result.records) {
    if (!group.empty() && r.group != group) continue;
    Row& row = rows[GeneratorIndex(config, r.generator)];
    row.generator = r.generator;
    row.group = group.empty() ? "all" : group;
    row.Add(r);
  }
  std::vector<Row> out;
  for (auto& [key, row] : rows) out.push_back(std::move(row));
  return out;
}

/// A paired comparison of arms a and b over the (cell, episode) scenarios both ran: one cell
/// (cell = its label), or pooled over a group's cells (cell empty; group "all" = every group).
struct PairedRow {
  std::string a, b, group, cell;
  PairedComparison cmp;
};

constexpr const char* kPairedMethod =
    "pairs: the same (cell, episode) scenario run by both arms; difference = success rate of "
    "a - success rate of b with a 95 % interval by Newcombe (1998, Stat. Med. 17:2635, method "
    "10: Wilson intervals of both rates combined with the pairs' phi correlation, "
    "continuity-corrected numerator); p: two-sided exact McNemar test (binomial test of the "
    "discordant pairs at 1/2)";

/// For every pair of arms (in --generators order): per cell, per group and, with several
/// groups, over all.
std::vector<PairedRow> Paired(const ExperimentConfig& config, const ExperimentResult& result) {
  // (cell, episode) -> arm index -> success; cell -> (group, label).
  std::map<std::pair<int, int>, std::map<int, bool>> outcomes;
  std::map<int, std::pair<std::string, std::string>> cells;
  for (const auto& r : result.records) {
    outcomes[{r.cell, r.episode}][GeneratorIndex(config, r.generator)] = r.result.success;
    cells[r.cell] = {r.group, r.label};
  }
  const std::vector<std::string> groups = Groups(result);
  std::vector<PairedRow> rows;
  const int ng = static_cast<int>(config.generators.size());
  for (int a = 0; a < ng; ++a) {
    for (int b = a + 1; b < ng; ++b) {
      std::map<int, PairedCounts> per_cell;
      std::map<std::string, PairedCounts> per_group;
      PairedCounts all;
      for (const auto& [key, arms] : outcomes) {
        const auto ia = arms.find(a), ib = arms.find(b);
        if (ia == arms.end() || ib == arms.end()) continue;
        per_cell[key.first].Add(ia->second, ib->second);
        per_group[cells[key.first].first].Add(ia->second, ib->second);
        all.Add(ia->second, ib->second);
      }
      const std::string& na = config.generators[a];
      const std::string& nb = config.generators[b];
      for (const std::string& g : groups) {
        for (const auto& [cell, counts] : per_cell)
          if (cells[cell].first == g)
            rows.push_back({na, nb, g, cells[cell].second, ComparePaired(counts)});
        if (per_group.count(g)) rows.push_back({na, nb, g, "", ComparePaired(per_group[g])});
      }
      if (groups.size() > 1) rows.push_back({na, nb, "all", "", ComparePaired(all)});
    }
  }
  return rows;
}

json PairedJson(const PairedRow& r) {
  const PairedComparison& c = r.cmp;
  auto number = [](double x) { return std::isfinite(x) ? json(x) : json(); };
  return json{{"a", r.a},
              {"b", r.b},
              {"group", r.group},
              {"cell", r.cell.empty() ? json() : json(r.cell)},
              {"pairs", c.counts.n()},
              {"both_success", c.counts.both},
              {"a_success_b_fail", c.counts.a_only},
              {"a_fail_b_success", c.counts.b_only},
              {"both_fail", c.counts.neither},
              {"success_rate_a", number(c.rate_a)},
              {"success_rate_b", number(c.rate_b)},
              {"difference", number(c.difference)},
              {"difference_ci95", {number(c.ci.low), number(c.ci.high)}},
              {"mcnemar_exact_p", c.p_value}};
}

/// A rate difference in whole percentage points ("0", never "-0").
std::string Points(double x) {
  const double pp = std::round(100.0 * x);
  return Fixed(pp == 0.0 ? 0.0 : pp, 0);
}

std::string PValue(double p) {
  if (p < 0.001) return "< 0.001";
  return Fixed(p, 3);
}

/// The paired table: pooled rows always, per-cell rows when a group has at most 24 cells.
std::string PairedMarkdown(const std::vector<PairedRow>& rows) {
  std::map<std::string, int> cells_per_group;
  for (const PairedRow& r : rows)
    if (!r.cell.empty() && r.a == rows.front().a && r.b == rows.front().b)
      ++cells_per_group[r.group];
  std::ostringstream md;
  md << "| a | b | table | cell | pairs | a ✓ b ✗ | a ✗ b ✓ | success a − b [95 % CI] | McNemar p "
        "|\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const PairedRow& r : rows) {
    if (!r.cell.empty() && cells_per_group[r.group] > 24) continue;
    const PairedComparison& c = r.cmp;
    md << "| " << r.a << " | " << r.b << " | " << r.group << " | "
       << (r.cell.empty() ? "**pooled**" : r.cell) << " | " << c.counts.n() << " | "
       << c.counts.a_only << " | " << c.counts.b_only << " | " << Points(c.difference) << " pp ["
       << Points(c.ci.low) << ", " << Points(c.ci.high) << "] | " << PValue(c.p_value) << " |\n";
  }
  return md.str();
}

json Optional(double x) { return std::isfinite(x) ? json(x) : json(); }

json RowJson(const Row& r) {
  const auto ci = Wilson(r.successes, r.episodes);
  const auto ci3 = Wilson(r.successes_lt3, r.episodes);
  json j{{"generator", r.generator},
         {"group", r.group},
         {"episodes", r.episodes},
         {"success_rate", static_cast<double>(r.successes) / r.episodes},
         {"success_rate_ci95", {ci.first, ci.second}},
         {"success_rate_lt3", static_cast<double>(r.successes_lt3) / r.episodes},
         {"success_rate_lt3_ci95", {ci3.first, ci3.second}},
         {"reached_rate", static_cast<double>(r.reached) / r.episodes},
         {"timeouts", r.timeouts},
         {"frozen_timeouts", r.frozen_timeouts},
         {"ended_at_start", r.ended_at_start},
         {"stuck_events", r.stuck_events},
         {"stuck_episodes", r.stuck_episodes},
         {"wall_clock_caps", r.wall_clock_caps},
         {"fallbacks", r.fallbacks},
         {"fallback_episodes", r.fallback_episodes},
         {"collisions_total", r.collisions},
         {"collisions_mean", static_cast<double>(r.collisions) / r.episodes},
         {"obstacles_placed_mean", static_cast<double>(r.obstacles_placed) / r.episodes},
         {"time_to_goal_mean_s", Optional(Mean(r.time_to_goal))},
         {"path_length_mean_m", Optional(Mean(r.path_length))},
         {"min_clearance_mean_m", Optional(Mean(r.min_clearance))},
         {"generator_p95_ms_mean", Optional(Mean(r.generator_p95))},
         {"real_time_factor", r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0}};
  if (!r.label.empty()) {
    j["cell"] = r.label;
    j["num_obstacles"] = r.num_obstacles;
    j["speed"] = r.speed;
    j["speeds"] = r.speed_label;
  }
  return j;
}

std::string Percent(int k, int n) { return Fixed(100.0 * k / std::max(n, 1), 0) + " %"; }

std::string PercentWithInterval(int k, int n) {
  const auto ci = Wilson(k, n);
  return Percent(k, n) + " [" + Fixed(100 * ci.first, 0) + ", " + Fixed(100 * ci.second, 0) + "]";
}

std::string MarkdownTable(const std::vector<Row>& rows) {
  std::ostringstream md;
  const bool cells = !rows.empty() && !rows.front().label.empty();
  md << "| generator | " << (cells ? "cell | obstacles | placed (mean) | speed [m/s] | " : "")
     << "episodes | success (< 2 coll.) [95 % CI] | success (< 3 coll.) | collisions (total) | "
        "collisions / episode | timeouts (frozen) | stuck events (episodes) | "
        "time to goal [s] | path length [m] | min clearance [m] | generator p95 [ms] | "
        "real-time factor |\n";
  md << "|---|" << (cells ? "---|---|---|---|" : "") << "---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    md << "| " << r.generator << " | ";
    if (cells) {
      md << r.label << " | " << r.num_obstacles << " | "
         << Fixed(static_cast<double>(r.obstacles_placed) / r.episodes, 1) << " | "
         << r.speed_label << " | ";
    }
    md << r.episodes << " | " << PercentWithInterval(r.successes, r.episodes) << " | "
       << Percent(r.successes_lt3, r.episodes) << " | " << r.collisions << " | "
       << Fixed(static_cast<double>(r.collisions) / r.episodes, 2) << " | " << r.timeouts << " ("
       << r.frozen_timeouts << ") | " << r.stuck_events << " (" << r.stuck_episodes << ") | "
       << Fixed(Mean(r.time_to_goal), 1) << " | " << Fixed(Mean(r.path_length), 1) << " | "
       << Fixed(Mean(r.min_clearance), 2) << " | " << Fixed(Mean(r.generator_p95), 2) << " | "
       << Fixed(r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0, 0) << "× |\n";
  }
  return md.str();
}

/// summary.md: per group the cells' table and the group's totals, then the totals over all
/// groups when there are several; notes on what ended at t = 0 and on wall-clock caps.
std::string SummaryText(const ExperimentConfig& config, const ExperimentResult& result) {
  const std::vector<Row> rows = Aggregate(config, result);
  const std::vector<std::string> groups = Groups(result);
  std::ostringstream md;
  for (const std::string& g : groups) {
    std::vector<Row> in_group;
    for (const Row& r : rows)
      if (r.group == g) in_group.push_back(r);
    if (groups.size() > 1) md << "### " << g << "\n\n";
    md << MarkdownTable(in_group);
    if (in_group.size() > config.generators.size()) {
      md << "\n" << MarkdownTable(Totals(config, result, g));
    }
    md << "\n";
  }
  if (groups.size() > 1) md << "### all kinds\n\n" << MarkdownTable(Totals(config, result, "")) << "\n";
  const std::vector<PairedRow> paired = Paired(config, result);
  if (!paired.empty()) {
    md << "Paired comparisons (success, same scenarios):\n\n"
       << PairedMarkdown(paired) << "\n"
       << "Method: " << kPairedMethod << ".\n\n";
  }
  // The fallbacks each arm took (EpisodeResult::fallbacks; the reasons are in episodes.jsonl).
  md << "Fallbacks taken (kind: times, over all episodes of the arm):";
  for (const Row& r : Totals(config, result, "")) {
    md << " " << r.generator << ": ";
    if (r.fallbacks.empty()) md << "none";
    std::string sep;
    for (const auto& [kind, count] : r.fallbacks) {
      md << sep << kind << " " << count;
      sep = ", ";
    }
    if (!r.fallbacks.empty()) md << " (in " << r.fallback_episodes << " of " << r.episodes << " episodes)";
    md << ";";
  }
  md << "\n\n";
  int caps = 0, at_start = 0;
  for (const auto& r : result.records) {
    caps += r.result.wall_clock_caps;
    at_start += r.result.time == 0.0 && r.result.status != EpisodeStatus::kSuccess ? 1 : 0;
  }
  md << "Success: the paper's rule (goal reached with < 2 collisions) is the headline; "
        "\"< 3 coll.\" is the authors' evaluation script's rule. Frozen: a timeout with the "
        "robot below " << FormatNumber(config.sim.still_speed) << " m/s for >= "
     << FormatNumber(config.sim.frozen_after_s) << " s. Obstacle layer: "
     << (config.planners.obstacle_layer ? "on" : "off (the paper's set-up)") << ".\n";
  md << "Planning calls stopped by a wall-clock safety cap: " << caps
     << (caps == 0 ? " (every outcome was decided by work budgets)" : " (outcomes may depend on load)")
     << ". Episodes ended at t = 0 (unreachable / invalid start or goal): " << at_start << ".\n";
  return md.str();
}

const char* GeneratorColor(int i) { return ArmColor(i); }

/// Grouped bar chart: success rate per (cell) for each generator.
/// The bar group a row belongs to in the chart: its cell, or its group for a total.
std::string ChartLabel(const Row& r) {
  if (r.label.empty()) return r.group;
  if (r.group == "office" && r.label.rfind("office_n", 0) == 0) {
    return std::to_string(r.num_obstacles) + " obs, " + Fixed(r.speed, 1) + " m/s";
  }
  return r.label;
}

void WriteSuccessChart(const ExperimentConfig& config, const std::vector<Row>& rows,
                       const std::string& path) {
  std::vector<std::string> cells;
  for (const Row& r : rows) {
    const std::string c = ChartLabel(r);
    if (std::find(cells.begin(), cells.end(), c) == cells.end()) cells.push_back(c);
  }
  const int ng = static_cast<int>(config.generators.size());
  const double group_w = ng + 1.0;
  const double width = group_w * static_cast<double>(std::max<std::size_t>(cells.size(), 1));
  // World units: x in bar widths; y = success * kTall, so that the chart is about half as
  // tall as it is wide (SvgWriter keeps the aspect ratio of the world box).
  const double kTall = 0.45 * (width + 5.0);
  const double legend_x = width + 0.6;
  SvgWriter svg(Vec2(-2.0, -0.16 * kTall), Vec2(width + 3.0, 1.16 * kTall),
                110.0 * static_cast<double>(cells.size()) + 260.0, 10);
  for (int k = 0; k <= 4; ++k) {
    const double y = 0.25 * k * kTall;
    svg.Line(Vec2(-0.2, y), Vec2(width, y), SvgStyle{"#cccccc", 1.0, "none", 1.0, "3 3"});
    svg.Text(Vec2(-0.3, y - 0.015 * kTall), Fixed(25.0 * k, 0) + " %", 11, "black", "end");
  }
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int g = 0; g < ng; ++g) {
      for (const Row& r : rows) {
        if (r.generator != config.generators[g] || ChartLabel(r) != cells[c]) continue;
        const double x0 = static_cast<double>(c) * group_w + g + 0.5;
        const double h = static_cast<double>(r.successes) / r.episodes;
        svg.Rect(Vec2(x0, 0), Vec2(x0 + 0.9, std::max(h, 0.004) * kTall),
                 SvgStyle{"none", 0, GeneratorColor(g), 1.0, ""});
        svg.Text(Vec2(x0 + 0.45, h * kTall + 0.02 * kTall), Fixed(100 * h, 0), 10, "black",
                 "middle");
      }
    }
    svg.Text(Vec2(static_cast<double>(c) * group_w + group_w / 2, -0.09 * kTall),
             cells[c], 12, "black", "middle");
  }
  for (int g = 0; g < ng; ++g) {
    const double y = (0.95 - 0.1 * g) * kTall;
    svg.Rect(Vec2(legend_x, y), Vec2(legend_x + 0.5, y + 0.05 * kTall),
             SvgStyle{"none", 0, GeneratorColor(g), 1.0, ""});
    svg.Text(Vec2(legend_x + 0.7, y + 0.005 * kTall), config.generators[g], 12, "black", "start");
  }
  svg.Text(Vec2(width / 2, 1.09 * kTall), "success rate (local planner: " + config.local + ")", 14,
           "black", "middle");
  svg.Save(path);
}


/// The configuration that the run used: options that did not apply are left out.
json ConfigJson(const ExperimentConfig& config) {
  json c{{"generators", config.generators},
         {"local", config.local},
         {"episodes", config.episodes},
         {"seed", config.seed},
         {"obstacle_layer", config.planners.obstacle_layer},
         {"time_limit", config.sim.time_limit ? json(*config.sim.time_limit) : json("scenario")},
         {"goal_tolerance",
          config.sim.goal_tolerance ? json(*config.sim.goal_tolerance) : json("scenario")},
         {"occlusion", config.sim.occlusion},
         {"stuck_after_s", config.sim.stuck_after_s},
         {"check_reachable", config.sim.check_reachable}};
  if (!config.suite.empty() || !config.scenario_files.empty()) {
    if (!config.suite.empty()) {
      c["suite"] = config.suite;
    } else {
      c["map"] = config.map;
      c["scenario_files"] = config.scenario_files;
    }
    c["scenario_speeds"] = config.scenario_speeds.empty() ? json("as in the files")
                                                           : json(config.scenario_speeds);
    c["phase_jitter"] = config.phase_jitter;
    c["strict"] = config.strict;
  } else {
    c["map"] = config.map;
    c["obstacles"] = config.obstacles;
    c["speeds"] = config.speeds;
    c["door_keep_out"] = config.door_keep_out;
    c["trigger_range"] = config.trigger_range;
  }
  if (std::find(config.generators.begin(), config.generators.end(), "st-wp") !=
      config.generators.end()) {
    c["st_wp"] = {{"backend", config.planners.backend},
                  {"ceres_solver", config.planners.ceres_solver.empty()
                                       ? json("default")
                                       : json(config.planners.ceres_solver)},
                  {"use_frontend", config.planners.use_frontend},
                  {"landmarks_final_goal_only", config.planners.landmarks_final_goal_only},
                  {"subgoal_lead", config.planners.subgoal_lead < 0.0
                                       ? json("default (3 s)")
                                       : json(config.planners.subgoal_lead)}};
  }
  if (config.local == "cadrl") {
    c["cadrl_weights"] =
        config.planners.cadrl_weights.empty() ? json("committed model") : json(config.planners.cadrl_weights);
  }
  return c;
}

}  // namespace

void WriteReport(const ExperimentConfig& config, const ExperimentResult& result) {
  fs::create_directories(config.out);
  fs::create_directories(fs::path(config.out) / "traces");
  {
    // episodes.jsonl holds what the same flags and seed reproduce bit for bit; the wall-clock
    // timings go to timings.jsonl, line for line.
    std::ofstream f(fs::path(config.out) / "episodes.jsonl");
    std::ofstream t(fs::path(config.out) / "timings.jsonl");
    for (const auto& r : result.records) {
      f << EpisodeLine(r) << "\n";
      t << TimingsLine(r) << "\n";
    }
  }
  const std::vector<Row> rows = Aggregate(config, result);
  json summary;
  summary["stwp_version"] = STWP_VERSION_STRING;
  summary["config"] = ConfigJson(config);
  summary["wall_time_s"] = result.wall_time_s;
  summary["success_rule"] = "paper: goal reached with < 2 collisions (headline); *_lt3: the "
                            "authors' evaluation script, < 3 collisions";
  for (const Row& r : rows) summary["rows"].push_back(RowJson(r));
  for (const std::string& g : Groups(result)) {
    for (const Row& r : Totals(config, result, g)) summary["groups"].push_back(RowJson(r));
  }
  for (const Row& r : Totals(config, result, "")) summary["overall"].push_back(RowJson(r));
  summary["paired_method"] = kPairedMethod;
  summary["paired"] = json::array();
  for (const PairedRow& r : Paired(config, result)) summary["paired"].push_back(PairedJson(r));
  std::ofstream(fs::path(config.out) / "summary.json") << summary.dump(2) << "\n";
  std::ofstream(fs::path(config.out) / "summary.md") << SummaryText(config, result);
  // One bar group per cell; per kind when a suite has too many cells to read.
  const std::size_t cells = rows.size() / std::max<std::size_t>(config.generators.size(), 1);
  std::vector<Row> chart = rows;
  if (cells > 24) {
    chart.clear();
    for (const std::string& g : Groups(result))
      for (const Row& r : Totals(config, result, g)) chart.push_back(r);
  }
  WriteSuccessChart(config, chart, (fs::path(config.out) / "success.svg").string());
  WriteFigures(config, result);

  // Trace pictures, over the map the episode ran on (with the scenario's static obstacles).
  for (const auto& r : result.records) WriteTrace(config, r);
}

std::string TraceSvg(const ExperimentConfig& config, const EpisodeRecord& r) {
  if (r.result.trace.empty() || r.map == nullptr)
    throw std::invalid_argument("TraceSvg: record without trace or map");
  EpisodeSvgOptions options;
  options.title = r.generator + " + " + config.local + ": " + r.scenario + " — " +
                  ToString(r.result.status) + ", " + std::to_string(r.result.collisions) +
                  " collisions";
  return RenderEpisodeSvg(r.result.trace, r.map->raw, options);
}

void WriteTrace(const ExperimentConfig& config, const EpisodeRecord& r) {
  if (r.result.trace.empty() || r.map == nullptr) return;
  fs::create_directories(fs::path(config.out) / "traces");
  WriteFileAtomically(fs::path(config.out) / "traces" / TraceFileName(r), TraceSvg(config, r));
  // The path as data (plot.py), then the overlay of all arms once the last one is here.
  WriteFileAtomically(
      fs::path(config.out) / "traces" / fs::path(TraceFileName(r)).replace_extension(".json"),
      TraceDataJson(r));
  WriteOverlayWhenComplete(config, r);
}

std::string SummaryMarkdown(const ExperimentConfig& config, const ExperimentResult& result) {
  return SummaryText(config, result);
}

}  // namespace stwp::experiments
