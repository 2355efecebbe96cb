// stwp-plan: runs the global planner (hybrid A* + smoothing + re-timing) on one map, for one
// query (--start/--goal) or the queries of a MovingAI .scen file (--scen), and reports per
// query the status, the path length (and its ratio to the .scen optimum), the exact clearance
// of the robot disc along the path (distance to the nearest blocked cell square minus the
// radius) and the times; a summary on stdout, optionally JSON, CSV and an SVG picture.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <ctime>

#include "../common/exit_codes.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/map_io.hpp"
#include "stwp/core/static_map.hpp"
#include "stwp/global/global_planner.hpp"
#include "stwp/sim/svg.hpp"

namespace {

using stwp::Vec2;

struct Query {
  int index = 0;
  int bucket = -1;
  Vec2 start = Vec2::Zero(), goal = Vec2::Zero();
  double optimum = std::numeric_limits<double>::quiet_NaN();  // [m], from the .scen
};

struct Outcome {
  Query query;
  std::string status, smoothing, message;
  bool ok = false, fallback = false;
  double length = 0.0, ratio = std::numeric_limits<double>::quiet_NaN();
  double clearance = std::numeric_limits<double>::quiet_NaN();
  double search_ms = 0.0, smoothing_ms = 0.0, total_ms = 0.0, cpu_ms = 0.0;
  long long expansions = 0;
  std::vector<Vec2> path;
};

// CPU time of this thread [ms]: on a shared machine it varies far less than the wall clock.
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Smallest exact clearance of the robot disc over points at most 1 cm apart on the path
// (capped at 0.5 m); between the points it is at most 5 mm lower.
double PathClearance(const stwp::StaticMap& map, const std::vector<Vec2>& path) {
  double worst = std::numeric_limits<double>::infinity();
  const double cutoff = map.robot_radius + 0.5;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Vec2 a = path[i], b = i + 1 < path.size() ? path[i + 1] : path[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
    for (int k = 0; k < n; ++k) {
      worst = std::min(worst, map.SquareDistance(a + (b - a) * (static_cast<double>(k) / n), cutoff));
    }
  }
  return worst - map.robot_radius;
}

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<double> ParsePair(const std::string& text, const std::string& flag) {
  std::vector<double> xy;
  std::size_t comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    xy = {std::stod(text.substr(0, comma)), std::stod(text.substr(comma + 1))};
  } catch (const std::exception&) {
    throw stwp::InputError("<command line>", flag, "'" + text + "'", "expected X,Y in metres");
  }
  if (!std::isfinite(xy[0]) || !std::isfinite(xy[1])) {
    throw stwp::InputError("<command line>", flag, "'" + text + "'", "must be finite");
  }
  return xy;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Plans with the global planner on a map_server YAML or a MovingAI .map."};
  std::string map_path, scen_path, start_text, goal_text, json_path, csv_path, svg_path;
  double cell_size = 1.0, robot_radius = 0.3;
  int paint = 1, per_bucket = 0, spread = 0, max_queries = 0, repeat = 1;
  bool search_only = false, no_fallback = false;
  double fallback_weight = stwp::HybridAStarOptions().fallback_heuristic_weight;
  long long fallback_expansions = 0;
  app.add_option("--map", map_path, "map_server YAML or MovingAI .map")->required();
  app.add_option("--cell-size", cell_size, "metres per MovingAI cell")
      ->check(CLI::Range(1e-3, 1e3))
      ->capture_default_str();
  app.add_option("--paint", paint, "paint every map cell as K x K cells (resolution / K)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--radius", robot_radius, "robot radius [m]")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--start", start_text, "start X,Y [m] (with --goal)");
  app.add_option("--goal", goal_text, "goal X,Y [m] (with --start)");
  app.add_option("--scen", scen_path, "MovingAI .scen file: its queries (MovingAI maps only)");
  app.add_option("--per-bucket", per_bucket,
                 "queries per .scen bucket, spread over the bucket (0: all)")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--queries", spread,
                 "this many queries, evenly spaced over the .scen sorted by bucket (0: all)")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--max-queries", max_queries, "at most this many queries (0: no limit)")
      ->check(CLI::Range(0, 100000000));
  app.add_option("--repeat", repeat, "plan every query this many times; times are medians")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_flag("--search-only", search_only, "hybrid A* only (no smoothing)");
  app.add_flag("--no-fallback", no_fallback, "disable the search's grid fallback");
  app.add_option("--fallback-weight", fallback_weight,
                 "weight on the grid fallback's A* heuristic (HybridAStarOptions::fallback_heuristic_weight)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  app.add_option("--fallback-expansions", fallback_expansions,
                 "kinodynamic expansions before the grid fallback (HybridAStarOptions::"
                 "fallback_expansions; 0: derived)")
      ->check(CLI::Range(0LL, 1000000000LL))
      ->capture_default_str();
  app.add_option("--json", json_path, "write per-query results and the summary as JSON");
  app.add_option("--csv", csv_path, "write per-query results as CSV");
  app.add_option("--svg", svg_path, "write a picture of the map and the paths");
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;

  try {
    const bool moving_ai = EndsWith(map_path, ".map");
    if (scen_path.empty() == (start_text.empty() || goal_text.empty())) {
      if (scen_path.empty()) {
        throw stwp::InputError("<command line>", "--start/--goal", "missing",
                               "give --start and --goal, or --scen");
      }
      throw stwp::InputError("<command line>", "--scen", scen_path,
                             "give either --scen or --start/--goal, not both");
    }
    if (!scen_path.empty() && !moving_ai) {
      throw stwp::InputError("<command line>", "--scen", scen_path,
                             "needs a MovingAI .map (--map ends in .map)");
    }
    stwp::Stopwatch load_watch;
    stwp::OccupancyGrid file_grid =
        moving_ai ? stwp::LoadMovingAiMap(map_path, cell_size) : stwp::LoadRosMap(map_path);
    const double load_ms = 1e3 * load_watch.Seconds();
    const int file_height = file_grid.height();
    const double file_cell = file_grid.resolution();
    stwp::Stopwatch build_watch;
    auto map = stwp::StaticMap::Build(file_grid.Subdivided(paint), robot_radius);
    const double build_ms = 1e3 * build_watch.Seconds();
    stwp::GlobalPlannerOptions options;
    options.search.grid_fallback = !no_fallback;
    options.search.fallback_heuristic_weight = fallback_weight;
    options.search.fallback_expansions = fallback_expansions;
    stwp::Stopwatch construct_watch;
    const double construct_cpu0 = ThreadCpuMs();
    stwp::RobotParams robot;  // the default robot with the map's inflation radius
    robot.radius = robot_radius;
    stwp::GlobalPlanner planner(map, options, robot);
    const double construct_ms = 1e3 * construct_watch.Seconds();
    const double construct_cpu_ms = ThreadCpuMs() - construct_cpu0;

    std::vector<Query> queries;
    if (!scen_path.empty()) {
      const auto entries = stwp::LoadMovingAiScen(scen_path);
      std::map<int, std::vector<int>> buckets;
      std::vector<int> order;  // by bucket, then file order
      for (int i = 0; i < static_cast<int>(entries.size()); ++i) buckets[entries[i].bucket].push_back(i);
      for (const auto& [bucket, members] : buckets) order.insert(order.end(), members.begin(), members.end());
      if (spread > 0 && spread < static_cast<int>(order.size())) {
        // Evenly spaced over the sorted list, first and last included: every bucket range.
        std::map<int, std::vector<int>> picked;
        for (int j = 0; j < spread; ++j) {
          const int i = order[static_cast<std::size_t>(
              std::llround(static_cast<double>(j) * (order.size() - 1) / std::max(1, spread - 1)))];
          picked[entries[i].bucket].push_back(i);
        }
        buckets = picked;
      }
      for (const auto& [bucket, members] : buckets) {
        const int m = static_cast<int>(members.size());
        const int take = per_bucket > 0 ? std::min(per_bucket, m) : m;
        for (int j = 0; j < take; ++j) {
          const auto& e = entries[members[static_cast<std::size_t>(j) * m / take]];
          // .scen coordinates are file cells, y down, row 0 at the top.
          auto world = [&](int x, int y) {
            return Vec2((x + 0.5) * file_cell, (file_height - 1 - y + 0.5) * file_cell);
          };
          Query q;
          q.index = static_cast<int>(queries.size());
          q.bucket = bucket;
          q.start = world(e.start_x, e.start_y);
          q.goal = world(e.goal_x, e.goal_y);
          q.optimum = e.optimal_length * file_cell;
          queries.push_back(q);
        }
      }
    } else {
      const auto s = ParsePair(start_text, "--start"), g = ParsePair(goal_text, "--goal");
      Query q;
      q.start = Vec2(s[0], s[1]);
      q.goal = Vec2(g[0], g[1]);
      queries.push_back(q);
    }
    if (max_queries > 0 && static_cast<int>(queries.size()) > max_queries) queries.resize(max_queries);

    std::vector<Outcome> outcomes;
    for (const Query& q : queries) {
      Outcome o;
      o.query = q;
      std::vector<double> search_ms, smoothing_ms, total_ms, cpu_ms;
      for (int rep = 0; rep < repeat; ++rep) {
        const double cpu0 = ThreadCpuMs();
        if (search_only) {
          stwp::Stopwatch watch;
          const stwp::HybridAStarResult r = planner.search().Plan(q.start, Vec2::Zero(), q.goal);
          total_ms.push_back(1e3 * watch.Seconds());
          search_ms.push_back(1e3 * r.time_s);
          smoothing_ms.push_back(0.0);
          o.status = stwp::ToString(r.status);
          o.smoothing = "off";
          o.ok = r.ok();
          o.fallback = r.grid_fallback;
          o.message = r.message;
          o.expansions = r.expansions;
          o.path = r.trajectory.empty() ? std::vector<Vec2>() : r.trajectory.Sample(0.01);
        } else {
          const stwp::GlobalPlan plan = planner.Plan(q.start, q.goal);
          search_ms.push_back(1e3 * plan.search_time_s);
          smoothing_ms.push_back(1e3 * plan.smoothing_time_s);
          total_ms.push_back(1e3 * plan.total_time_s);
          o.status = stwp::ToString(plan.status);
          o.smoothing = stwp::ToString(plan.smoothing.outcome);
          o.ok = plan.ok();
          o.fallback = plan.search.grid_fallback;
          o.message = plan.message;
          o.expansions = plan.search.expansions;
          o.path = plan.path;
        }
        cpu_ms.push_back(ThreadCpuMs() - cpu0);
      }
      o.cpu_ms = Median(cpu_ms);
      o.search_ms = Median(search_ms);
      o.smoothing_ms = Median(smoothing_ms);
      o.total_ms = Median(total_ms);
      if (!o.path.empty()) {
        for (std::size_t i = 1; i < o.path.size(); ++i) o.length += (o.path[i] - o.path[i - 1]).norm();
        o.clearance = PathClearance(*map, o.path);
      }
      if (o.ok && std::isfinite(q.optimum) && q.optimum > 0.0) o.ratio = o.length / q.optimum;
      outcomes.push_back(std::move(o));
    }

    // Summary.
    int solved = 0, fallbacks = 0, clear = 0;
    std::vector<double> ratios, search_times, total_times, cpu_times;
    double worst_clearance = std::numeric_limits<double>::infinity();
    for (const Outcome& o : outcomes) {
      if (o.ok) ++solved;
      if (o.fallback) ++fallbacks;
      if (o.ok && o.clearance >= 0.0) ++clear;
      if (o.ok) worst_clearance = std::min(worst_clearance, o.clearance);
      ratios.push_back(o.ratio);
      search_times.push_back(o.search_ms);
      total_times.push_back(o.total_ms);
      cpu_times.push_back(o.cpu_ms);
    }
    const int n = static_cast<int>(outcomes.size());
    std::printf("map %s: %d x %d cells at %.4g m, radius %.3g m; load %.1f ms, StaticMap %.1f ms, "
                "planner %.1f ms (CPU %.1f ms)\n",
                map_path.c_str(), map->raw.width(), map->raw.height(), map->raw.resolution(),
                robot_radius, load_ms, build_ms, construct_ms, construct_cpu_ms);
    std::printf("queries %d: solved %d (%.1f %%), grid fallback %d, disc clear %d, worst clearance "
                "%.4f m, median length / optimum %.4f, median search %.2f ms, median total %.2f ms "
                "(CPU %.2f ms)\n",
                n, solved, n > 0 ? 100.0 * solved / n : 0.0, fallbacks, clear,
                std::isfinite(worst_clearance) ? worst_clearance : std::nan(""), Median(ratios),
                Median(search_times), Median(total_times), Median(cpu_times));
    if (n == 1) std::printf("%s; length %.3f m\n", outcomes[0].message.c_str(), outcomes[0].length);

    if (!json_path.empty()) {
      nlohmann::json j;
      j["map"] = map_path;
      j["width"] = map->raw.width();
      j["height"] = map->raw.height();
      j["resolution"] = map->raw.resolution();
      j["robot_radius"] = robot_radius;
      j["load_ms"] = load_ms;
      j["static_map_ms"] = build_ms;
      j["planner_ms"] = construct_ms;
      j["planner_cpu_ms"] = construct_cpu_ms;
      j["median_cpu_ms"] = Median(cpu_times);
      j["queries"] = n;
      j["solved"] = solved;
      j["grid_fallbacks"] = fallbacks;
      j["disc_clear"] = clear;
      j["median_ratio"] = Median(ratios);
      j["median_search_ms"] = Median(search_times);
      j["median_total_ms"] = Median(total_times);
      nlohmann::json list = nlohmann::json::array();
      for (const Outcome& o : outcomes) {
        list.push_back({{"index", o.query.index},
                        {"bucket", o.query.bucket},
                        {"start", {o.query.start.x(), o.query.start.y()}},
                        {"goal", {o.query.goal.x(), o.query.goal.y()}},
                        {"status", o.status},
                        {"smoothing", o.smoothing},
                        {"ok", o.ok},
                        {"grid_fallback", o.fallback},
                        {"length", o.length},
                        {"optimum", std::isfinite(o.query.optimum) ? nlohmann::json(o.query.optimum)
                                                                   : nlohmann::json()},
                        {"ratio", std::isfinite(o.ratio) ? nlohmann::json(o.ratio) : nlohmann::json()},
                        {"clearance", std::isfinite(o.clearance) ? nlohmann::json(o.clearance)
                                                                 : nlohmann::json()},
                        {"expansions", o.expansions},
                        {"search_ms", o.search_ms},
                        {"smoothing_ms", o.smoothing_ms},
                        {"total_ms", o.total_ms},
                        {"cpu_ms", o.cpu_ms},
                        {"message", o.message}});
      }
      j["results"] = list;
      std::ofstream out(json_path);
      if (!(out << j.dump(1) << "\n")) {
        throw stwp::InputError(json_path, "--json", json_path, "cannot write the file");
      }
    }
    if (!csv_path.empty()) {
      std::ofstream out(csv_path);
      out << "index,bucket,start_x,start_y,goal_x,goal_y,status,smoothing,ok,grid_fallback,length,"
             "optimum,ratio,clearance,expansions,search_ms,smoothing_ms,total_ms,cpu_ms\n";
      char line[512];
      for (const Outcome& o : outcomes) {
        std::snprintf(line, sizeof(line),
                      "%d,%d,%.4f,%.4f,%.4f,%.4f,%s,%s,%d,%d,%.4f,%.4f,%.5f,%.5f,%lld,%.4f,%.4f,%.4f,%.4f\n",
                      o.query.index, o.query.bucket, o.query.start.x(), o.query.start.y(),
                      o.query.goal.x(), o.query.goal.y(), o.status.c_str(), o.smoothing.c_str(),
                      o.ok ? 1 : 0, o.fallback ? 1 : 0, o.length, o.query.optimum, o.ratio,
                      o.clearance, o.expansions, o.search_ms, o.smoothing_ms, o.total_ms, o.cpu_ms);
        out << line;
      }
      if (!out) throw stwp::InputError(csv_path, "--csv", csv_path, "cannot write the file");
    }
    if (!svg_path.empty()) {
      stwp::SvgWriter svg(map->raw.min_corner(), map->raw.max_corner(), 1000.0);
      svg.Map(map->raw, std::max(map->raw.resolution(),
                                 (map->raw.max_corner() - map->raw.min_corner()).maxCoeff() / 1000.0));
      for (const Outcome& o : outcomes) {
        stwp::SvgStyle style;
        style.stroke = o.ok ? (o.fallback ? "#e08000" : "#d02020") : "#2040d0";
        style.stroke_width = 1.5;
        if (!o.path.empty()) svg.Polyline(o.path, style);
        svg.Dot(o.query.start, 3.0, "#20a020");
        svg.Dot(o.query.goal, 3.0, "#202020");
      }
      svg.Save(svg_path);
    }
    return solved == n ? stwp::experiments::kExitDone : stwp::experiments::kExitRunFailed;
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-plan", e);
  }
}
