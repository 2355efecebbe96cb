#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "experiment.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/core/svg.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Aggregate over the episodes of one (generator, cell).
struct Row {
  std::string generator;
  int num_obstacles = 0;
  double speed = 0.0;
  int episodes = 0, successes = 0, reached = 0, timeouts = 0, collisions = 0;
  int obstacles_placed = 0;  ///< summed over the episodes
  std::vector<double> time_to_goal, path_length, min_clearance, generator_p95, subgoals;
  double sim_time = 0.0, wall_time = 0.0;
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

std::vector<Row> Aggregate(const ExperimentConfig& config, const ExperimentResult& result) {
  std::map<std::tuple<int, int>, Row> rows;  // (cell, generator index)
  for (const auto& r : result.records) {
    const int g = static_cast<int>(
        std::find(config.generators.begin(), config.generators.end(), r.generator) -
        config.generators.begin());
    Row& row = rows[{r.cell, g}];
    row.generator = r.generator;
    row.num_obstacles = r.num_obstacles;
    row.speed = r.speed;
    ++row.episodes;
    row.obstacles_placed += r.obstacles_placed;
    const EpisodeResult& e = r.result;
    row.successes += e.success ? 1 : 0;
    row.reached += e.reached_goal ? 1 : 0;
    row.timeouts += e.status == EpisodeStatus::kTimeout ? 1 : 0;
    row.collisions += e.collisions;
    if (e.time_to_goal) row.time_to_goal.push_back(*e.time_to_goal);
    if (e.reached_goal) row.path_length.push_back(e.path_length);
    row.min_clearance.push_back(e.min_clearance);
    row.generator_p95.push_back(e.timings.generator.p95 * 1e3);
    row.subgoals.push_back(e.subgoal_count);
    row.sim_time += e.time;
    row.wall_time += e.timings.episode_wall_s;
  }
  std::vector<Row> out;
  for (auto& [key, row] : rows) out.push_back(std::move(row));
  return out;
}

json RowJson(const Row& r) {
  return json{{"generator", r.generator},
              {"num_obstacles", r.num_obstacles},
              {"speed", r.speed},
              {"episodes", r.episodes},
              {"obstacles_placed_mean", static_cast<double>(r.obstacles_placed) / r.episodes},
              {"success_rate", static_cast<double>(r.successes) / r.episodes},
              {"reached_rate", static_cast<double>(r.reached) / r.episodes},
              {"timeouts", r.timeouts},
              {"collisions_total", r.collisions},
              {"collisions_mean", static_cast<double>(r.collisions) / r.episodes},
              {"time_to_goal_mean_s", std::isfinite(Mean(r.time_to_goal)) ? json(Mean(r.time_to_goal)) : json()},
              {"path_length_mean_m", std::isfinite(Mean(r.path_length)) ? json(Mean(r.path_length)) : json()},
              {"min_clearance_mean_m", Mean(r.min_clearance)},
              {"generator_p95_ms_mean", Mean(r.generator_p95)},
              {"real_time_factor", r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0}};
}

std::string MarkdownTable(const std::vector<Row>& rows) {
  std::ostringstream md;
  md << "| generator | obstacles | placed (mean) | speed [m/s] | episodes | success | "
        "collisions (total) | collisions / episode | timeouts | time to goal [s] | "
        "path length [m] | min clearance [m] | generator p95 [ms] | real-time factor |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    md << "| " << r.generator << " | " << r.num_obstacles << " | "
       << Fixed(static_cast<double>(r.obstacles_placed) / r.episodes, 1) << " | "
       << Fixed(r.speed, 2) << " | " << r.episodes << " | "
       << Fixed(100.0 * r.successes / r.episodes, 0) << " % | " << r.collisions << " | "
       << Fixed(static_cast<double>(r.collisions) / r.episodes, 2) << " | " << r.timeouts << " | "
       << Fixed(Mean(r.time_to_goal), 1) << " | " << Fixed(Mean(r.path_length), 1) << " | "
       << Fixed(Mean(r.min_clearance), 2) << " | " << Fixed(Mean(r.generator_p95), 2) << " | "
       << Fixed(r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0, 0) << "× |\n";
  }
  return md.str();
}

const char* GeneratorColor(int i) {
  static const char* kColors[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"};
  return kColors[i % 5];
}

/// Grouped bar chart: success rate per (cell) for each generator.
void WriteSuccessChart(const ExperimentConfig& config, const std::vector<Row>& rows,
                       const std::string& path) {
  std::vector<std::pair<int, double>> cells;
  for (const Row& r : rows) {
    const std::pair<int, double> c{r.num_obstacles, r.speed};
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
        if (r.generator != config.generators[g] || r.num_obstacles != cells[c].first ||
            r.speed != cells[c].second)
          continue;
        const double x0 = static_cast<double>(c) * group_w + g + 0.5;
        const double h = static_cast<double>(r.successes) / r.episodes;
        svg.Rect(Vec2(x0, 0), Vec2(x0 + 0.9, std::max(h, 0.004) * kTall),
                 SvgStyle{"none", 0, GeneratorColor(g), 1.0, ""});
        svg.Text(Vec2(x0 + 0.45, h * kTall + 0.02 * kTall), Fixed(100 * h, 0), 10, "black",
                 "middle");
      }
    }
    svg.Text(Vec2(static_cast<double>(c) * group_w + group_w / 2, -0.09 * kTall),
             std::to_string(cells[c].first) + " obs, " + Fixed(cells[c].second, 1) + " m/s", 12,
             "black", "middle");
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

}  // namespace

void WriteReport(const ExperimentConfig& config, const ExperimentResult& result) {
  fs::create_directories(config.out);
  fs::create_directories(fs::path(config.out) / "traces");
  {
    std::ofstream f(fs::path(config.out) / "episodes.jsonl");
    for (const auto& r : result.records) {
      json j = json::parse(EpisodeResultToJson(r.result, /*include_timings=*/true, -1));
      j["cell"] = r.cell;
      j["episode"] = r.episode;
      j["num_obstacles"] = r.num_obstacles;
      j["obstacles_placed"] = r.obstacles_placed;
      j["label"] = r.label;
      j["obstacle_speed"] = r.speed;
      f << j.dump() << "\n";
    }
  }
  const std::vector<Row> rows = Aggregate(config, result);
  json summary;
  summary["stwp_version"] = "0.1.0";
  summary["config"] = {{"map", config.map},
                       {"scenario_files", config.scenario_files},
                       {"generators", config.generators},
                       {"local", config.local},
                       {"obstacles", config.obstacles},
                       {"speeds", config.speeds},
                       {"episodes", config.episodes},
                       {"seed", config.seed},
                       {"door_keep_out", config.door_keep_out},
                       {"trigger_range", config.trigger_range},
                       {"phase_jitter", config.phase_jitter},
                       {"backend", config.planners.backend},
                       {"use_frontend", config.planners.use_frontend},
                       {"landmarks_final_goal_only", config.planners.landmarks_final_goal_only},
                       {"subgoal_lead", config.planners.subgoal_lead}};
  summary["wall_seconds"] = result.wall_seconds;
  for (const Row& r : rows) summary["rows"].push_back(RowJson(r));
  std::ofstream(fs::path(config.out) / "summary.json") << summary.dump(2) << "\n";
  std::ofstream(fs::path(config.out) / "summary.md") << MarkdownTable(rows);
  WriteSuccessChart(config, rows, (fs::path(config.out) / "success.svg").string());

  // Trace pictures, over the map the episode ran on (with the scenario's static obstacles).
  for (const auto& r : result.records) {
    if (r.result.trace.empty() || r.map == nullptr) continue;
    EpisodeSvgOptions options;
    options.title = r.generator + " + " + config.local + ": " + r.scenario + " — " +
                    ToString(r.result.status) + ", " + std::to_string(r.result.collisions) +
                    " collisions";
    const std::string name = TraceFileName(r);
    std::ofstream(fs::path(config.out) / "traces" / name)
        << RenderEpisodeSvg(r.result.trace, r.map->raw, options);
  }
}

std::string SummaryMarkdown(const ExperimentConfig& config, const ExperimentResult& result) {
  return MarkdownTable(Aggregate(config, result));
}

}  // namespace stwp::experiments
