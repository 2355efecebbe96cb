#include "figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "records.hpp"
#include "stwp/sim/svg.hpp"

namespace stwp::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

const char* ArmColor(int i) {
  static const char* kColors[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"};
  return kColors[((i % 5) + 5) % 5];
}

namespace {

int ArmIndex(const ExperimentConfig& config, const std::string& g) {
  return static_cast<int>(std::find(config.generators.begin(), config.generators.end(), g) -
                          config.generators.begin());
}

/// %.6g, or "" for NaN / infinity (a CSV field that pandas / csv read as missing).
std::string CsvNumber(double x) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string XmlText(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string Num(double x, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

/// A step of 1, 2 or 5 x 10^k giving about `ticks` ticks over [0, top].
double NiceStep(double top, int ticks) {
  if (!(top > 0.0)) return 1.0;
  const double raw = top / ticks, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

/// Rounded to millimetres (what the trace data stores).
double Mm(double x) { return std::round(x * 1000.0) / 1000.0; }

}  // namespace

std::vector<FigureRow> FigureRows(const ExperimentConfig& config, const ExperimentResult& result) {
  std::vector<std::string> groups;
  for (const auto& r : result.records)
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  struct Samples {
    FigureRow row;
    std::vector<double> collisions, path, time;
  };
  std::map<std::tuple<int, int, double, int>, Samples> cells;
  for (const auto& r : result.records) {
    const int g =
        static_cast<int>(std::find(groups.begin(), groups.end(), r.group) - groups.begin());
    Samples& s = cells[{g, r.num_obstacles, r.speed, ArmIndex(config, r.generator)}];
    s.row.group = r.group;
    s.row.generator = r.generator;
    s.row.num_obstacles = r.num_obstacles;
    s.row.speed = r.speed;
    if (s.row.speed_label.empty()) s.row.speed_label = r.speed_label;
    ++s.row.episodes;
    s.row.successes += r.result.success ? 1 : 0;
    s.row.collisions_total += r.result.collisions;
    s.collisions.push_back(r.result.collisions);
    if (r.result.reached_goal) s.path.push_back(r.result.path_length);
    if (r.result.time_to_goal) s.time.push_back(*r.result.time_to_goal);
  }
  std::vector<FigureRow> rows;
  for (auto& [key, s] : cells) {
    s.row.success_ci = WilsonInterval(s.row.successes, s.row.episodes);
    s.row.collisions = MeanWithInterval(s.collisions);
    s.row.path_length = MeanWithInterval(s.path);
    s.row.time_to_goal = MeanWithInterval(s.time);
    rows.push_back(s.row);
  }
  return rows;
}

std::string FigureCsv(const std::vector<FigureRow>& rows) {
  std::ostringstream os;
  os << "group,num_obstacles,speed,speeds,generator,episodes,successes,success_rate,"
        "success_low,success_high,collisions_total,collisions_mean,collisions_low,"
        "collisions_high,path_length_n,path_length_mean,path_length_low,path_length_high,"
        "time_to_goal_n,time_to_goal_mean,time_to_goal_low,time_to_goal_high\n";
  for (const FigureRow& r : rows) {
    os << CsvText(r.group) << "," << r.num_obstacles << "," << CsvNumber(r.speed) << ","
       << CsvText(r.speed_label) << "," << CsvText(r.generator) << "," << r.episodes << ","
       << r.successes << "," << CsvNumber(static_cast<double>(r.successes) / r.episodes) << ","
       << CsvNumber(r.success_ci.low) << "," << CsvNumber(r.success_ci.high) << ","
       << r.collisions_total;
    for (const MeanEstimate* m : {&r.collisions, &r.path_length, &r.time_to_goal}) {
      if (m != &r.collisions) os << "," << m->n;
      os << "," << CsvNumber(m->mean) << "," << CsvNumber(m->ci.low) << ","
         << CsvNumber(m->ci.high);
    }
    os << "\n";
  }
  return os.str();
}

std::string FigureSvg(const ExperimentConfig& config, const std::vector<FigureRow>& rows) {
  // Panel rows: (group, obstacle count) in row order.
  std::vector<std::pair<std::string, int>> panel_rows;
  for (const FigureRow& r : rows) {
    const auto key = std::make_pair(r.group, r.num_obstacles);
    if (std::find(panel_rows.begin(), panel_rows.end(), key) == panel_rows.end())
      panel_rows.push_back(key);
  }
  struct Metric {
    const char* title;
    const char* unit;
  };
  const Metric metrics[4] = {{"success rate", "%"},
                             {"collisions / episode", ""},
                             {"path length (reached)", "m"},
                             {"time to goal (reached)", "s"}};
  auto value = [](const FigureRow& r, int m, double* mean, double* lo, double* hi) {
    if (m == 0) {
      *mean = 100.0 * r.successes / r.episodes;
      *lo = 100.0 * r.success_ci.low;
      *hi = 100.0 * r.success_ci.high;
      return;
    }
    const MeanEstimate& e = m == 1 ? r.collisions : m == 2 ? r.path_length : r.time_to_goal;
    *mean = e.mean;
    *lo = e.ci.low;
    *hi = e.ci.high;
  };
  const double pw = 300, ph = 210, left = 58, right = 14, top = 52, bottom = 44, legend = 34;
  const double width = 4 * (pw + left + right),
               height = legend + panel_rows.size() * (ph + top + bottom);
  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
         "width=\""
      << Num(width, 0) << "\" height=\"" << Num(height, 0) << "\" viewBox=\"0 0 " << Num(width, 0)
      << " " << Num(height, 0) << "\" font-family=\"sans-serif\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << Num(width, 0) << "\" height=\"" << Num(height, 0)
      << "\" fill=\"white\"/>\n";
  // Legend: one swatch per generator.
  const int ng = static_cast<int>(config.generators.size());
  for (int g = 0; g < ng; ++g) {
    const double x = 20 + g * 150.0;
    svg << "<line x1=\"" << Num(x) << "\" y1=\"17\" x2=\"" << Num(x + 28)
        << "\" y2=\"17\" stroke=\"" << ArmColor(g) << "\" stroke-width=\"2.5\"/><circle cx=\""
        << Num(x + 14) << "\" cy=\"17\" r=\"3.5\" fill=\"" << ArmColor(g) << "\"/><text x=\""
        << Num(x + 34) << "\" y=\"21\" font-size=\"13\">" << XmlText(config.generators[g])
        << "</text>\n";
  }
  svg << "<text x=\"" << Num(width - 10)
      << "\" y=\"21\" font-size=\"11\" text-anchor=\"end\" "
         "fill=\"#555555\">local planner: "
      << XmlText(config.local)
      << "; bars: 95 % CI (Wilson for rates, Student t for means)</text>\n";
  for (std::size_t pr = 0; pr < panel_rows.size(); ++pr) {
    std::vector<const FigureRow*> in_row;
    std::set<double> speed_set;
    for (const FigureRow& r : rows) {
      if (r.group != panel_rows[pr].first || r.num_obstacles != panel_rows[pr].second) continue;
      in_row.push_back(&r);
      speed_set.insert(r.speed);
    }
    const std::vector<double> speeds(speed_set.begin(), speed_set.end());
    for (int m = 0; m < 4; ++m) {
      const double x0 = m * (pw + left + right) + left;
      const double y0 = legend + pr * (ph + top + bottom) + top;
      double ymax = m == 0 ? 100.0 : 0.0;
      if (m > 0) {
        for (const FigureRow* r : in_row) {
          double mean, lo, hi;
          value(*r, m, &mean, &lo, &hi);
          for (double v : {mean, hi})
            if (std::isfinite(v)) ymax = std::max(ymax, v);
        }
        ymax = ymax > 0.0 ? ymax * 1.1 : 1.0;
      }
      const double step = m == 0 ? 25.0 : NiceStep(ymax, 4);
      if (m > 0) ymax = std::ceil(ymax / step - 1e-9) * step;
      auto Y = [&](double v) { return y0 + ph - std::max(0.0, std::min(v, ymax)) / ymax * ph; };
      const double slot = pw / std::max<std::size_t>(speeds.size(), 1);
      auto X = [&](std::size_t i, int g) {
        const double dodge = ng > 1 ? (g - (ng - 1) / 2.0) * std::min(10.0, slot * 0.5 / ng) : 0.0;
        return x0 + (i + 0.5) * slot + dodge;
      };
      svg << "<rect x=\"" << Num(x0) << "\" y=\"" << Num(y0) << "\" width=\"" << Num(pw)
          << "\" height=\"" << Num(ph) << "\" fill=\"none\" stroke=\"#888888\"/>\n";
      for (double v = 0.0; v <= ymax + 1e-9; v += step) {
        svg << "<line x1=\"" << Num(x0) << "\" y1=\"" << Num(Y(v)) << "\" x2=\"" << Num(x0 + pw)
            << "\" y2=\"" << Num(Y(v)) << "\" stroke=\"#dddddd\"/><text x=\"" << Num(x0 - 5)
            << "\" y=\"" << Num(Y(v) + 4) << "\" font-size=\"11\" text-anchor=\"end\">"
            << (step < 1.0 ? Num(v, step < 0.1 ? 2 : 1) : Num(v, 0)) << "</text>\n";
      }
      for (std::size_t i = 0; i < speeds.size(); ++i) {
        std::string label = FormatNumber(speeds[i]);
        for (const FigureRow* r : in_row)
          if (r->speed == speeds[i]) label = r->speed_label;
        svg << "<text x=\"" << Num(x0 + (i + 0.5) * slot) << "\" y=\"" << Num(y0 + ph + 16)
            << "\" font-size=\"11\" text-anchor=\"middle\">" << XmlText(label) << "</text>\n";
      }
      svg << "<text x=\"" << Num(x0 + pw / 2) << "\" y=\"" << Num(y0 + ph + 34)
          << "\" font-size=\"12\" text-anchor=\"middle\">obstacle speed [m/s]</text>\n";
      const std::string unit = metrics[m].unit[0] ? std::string(" [") + metrics[m].unit + "]" : "";
      svg << "<text x=\"" << Num(x0 + pw / 2) << "\" y=\"" << Num(y0 - 8)
          << "\" font-size=\"13\" text-anchor=\"middle\">(" << static_cast<char>('a' + m) << ") "
          << metrics[m].title << unit << "</text>\n";
      if (m == 0) {
        // The row's header: its table and obstacle count.
        svg << "<text x=\"" << Num(x0 - left + 12) << "\" y=\"" << Num(y0 - 30)
            << "\" font-size=\"14\" font-weight=\"bold\">" << XmlText(panel_rows[pr].first) << ", "
            << panel_rows[pr].second << " obstacles</text>\n";
      }
      for (int g = 0; g < ng; ++g) {
        std::string points;
        for (std::size_t i = 0; i < speeds.size(); ++i) {
          for (const FigureRow* r : in_row) {
            if (r->generator != config.generators[g] || r->speed != speeds[i]) continue;
            double mean, lo, hi;
            value(*r, m, &mean, &lo, &hi);
            if (!std::isfinite(mean)) continue;
            const double x = X(i, g);
            points += Num(x) + "," + Num(Y(mean)) + " ";
            if (std::isfinite(lo) && std::isfinite(hi)) {
              svg << "<path d=\"M" << Num(x) << " " << Num(Y(lo)) << "V" << Num(Y(hi)) << "M"
                  << Num(x - 3) << " " << Num(Y(lo)) << "h6M" << Num(x - 3) << " " << Num(Y(hi))
                  << "h6\" stroke=\"" << ArmColor(g) << "\" stroke-width=\"1.3\" fill=\"none\"/>\n";
            }
            svg << "<circle cx=\"" << Num(x) << "\" cy=\"" << Num(Y(mean)) << "\" r=\"3.5\" fill=\""
                << ArmColor(g) << "\"/>\n";
          }
        }
        if (!points.empty()) {
          svg << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << ArmColor(g)
              << "\" stroke-width=\"2\"/>\n";
        }
      }
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

void WriteFigures(const ExperimentConfig& config, const ExperimentResult& result) {
  const fs::path out(config.out);
  const std::vector<FigureRow> rows = FigureRows(config, result);
  WriteFileAtomically(out / "figure.csv", FigureCsv(rows));
  WriteFileAtomically(out / "figure.svg", FigureSvg(config, rows));
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) {
    std::fprintf(stderr,
                 "stwp-experiment: rsvg-convert not found; figure.png not written "
                 "(figure.svg is)\n");
    return;
  }
  const std::string svg = (out / "figure.svg").string(), png = (out / "figure.png").string();
  auto quoted = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  if (std::system(("rsvg-convert -o " + quoted(png) + " " + quoted(svg)).c_str()) != 0)
    std::fprintf(stderr, "stwp-experiment: rsvg-convert failed on %s\n", svg.c_str());
}

// ---------------------------------------------------------------------------------------
// Trace data and overlays
// ---------------------------------------------------------------------------------------

std::string TraceDataJson(const EpisodeRecord& r) {
  const EpisodeTrace& t = r.result.trace;
  if (t.empty()) return "";
  json path = json::array();
  Vec2 last(0, 0);
  for (int i = 0; i < t.num_frames(); ++i) {
    const Vec2 p = t.robot_xy[i];
    if (i == 0 || i + 1 == t.num_frames() || (p - last).norm() >= 0.05) {
      path.push_back({Mm(p.x()), Mm(p.y())});
      last = p;
    }
  }
  json collisions = json::array();
  for (const CollisionEvent& c : r.result.collision_events) {
    collisions.push_back({{"x", Mm(c.position.x())},
                          {"y", Mm(c.position.y())},
                          {"time", Mm(c.time)},
                          {"source", ToString(c.source)}});
  }
  return json{{"cell", r.cell},
              {"episode", r.episode},
              {"generator", r.generator},
              {"label", r.label},
              {"scenario", r.scenario},
              {"status", ToString(r.result.status)},
              {"success", r.result.success},
              {"collisions", r.result.collisions},
              {"start", {Mm(t.start.x()), Mm(t.start.y())}},
              {"goal", {Mm(t.goal.x()), Mm(t.goal.y())}},
              {"path", path},
              {"collision_events", collisions}}
             .dump() +
         "\n";
}

void WriteOverlayWhenComplete(const ExperimentConfig& config, const EpisodeRecord& r) {
  if (r.map == nullptr) return;
  const fs::path traces = fs::path(config.out) / "traces";
  std::vector<json> arms;
  for (const std::string& g : config.generators) {
    EpisodeRecord key = r;
    key.generator = g;
    const fs::path file = traces / fs::path(TraceFileName(key)).replace_extension(".json");
    std::ifstream in(file);
    if (!in) return;  // another arm is still running (or was not traced)
    try {
      arms.push_back(json::parse(in));
    } catch (const std::exception&) {
      return;  // being written; the arm that writes it draws the overlay
    }
  }
  const OccupancyGrid& grid = r.map->raw;
  Vec2 lo = grid.max_corner(), hi = grid.min_corner();
  auto grow = [&](double x, double y) {
    lo = lo.cwiseMin(Vec2(x, y));
    hi = hi.cwiseMax(Vec2(x, y));
  };
  for (const json& a : arms) {
    for (const json& p : a["path"]) grow(p[0].get<double>(), p[1].get<double>());
    grow(a["start"][0].get<double>(), a["start"][1].get<double>());
    grow(a["goal"][0].get<double>(), a["goal"][1].get<double>());
  }
  lo = (lo - Vec2(2.0, 2.0)).cwiseMax(grid.min_corner());
  hi = (hi + Vec2(2.0, 2.0)).cwiseMin(grid.max_corner());
  SvgWriter svg(lo, hi, 900.0, 10.0);
  svg.Map(grid);
  std::vector<SvgLegendEntry> legend;
  json overlay_arms = json::array();
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const json& a = arms[i];
    std::vector<Vec2> path;
    for (const json& p : a["path"]) path.emplace_back(p[0].get<double>(), p[1].get<double>());
    const SvgStyle line{ArmColor(static_cast<int>(i)), 2.5, "none", 0.9, ""};
    svg.Polyline(path, line);
    for (const json& c : a["collision_events"]) {
      svg.Circle(Vec2(c["x"].get<double>(), c["y"].get<double>()), 0.18,
                 SvgStyle{"black", 1.0, ArmColor(static_cast<int>(i)), 1.0, ""});
    }
    legend.push_back({a["generator"].get<std::string>() + ": " + a["status"].get<std::string>() +
                          ", " + std::to_string(a["collisions"].get<int>()) + " collisions",
                      line, true});
    overlay_arms.push_back(a);
  }
  const Vec2 start(arms[0]["start"][0].get<double>(), arms[0]["start"][1].get<double>());
  const Vec2 goal(arms[0]["goal"][0].get<double>(), arms[0]["goal"][1].get<double>());
  svg.Circle(start, 0.25, SvgStyle{"black", 1.5, "white", 1.0, ""});
  svg.Circle(goal, 0.25, SvgStyle{"black", 1.5, "#ffd700", 1.0, ""});
  legend.push_back(
      {"collision (dot in the arm's colour)", SvgStyle{"black", 1.0, "#999999", 1.0, ""}, false});
  svg.Legend(legend);
  svg.TextPx(Vec2(svg.width_px() / 2, svg.height_px() - 14),
             r.scenario + " (cell " + std::to_string(r.cell) + ", episode " +
                 std::to_string(r.episode) + "), start white, goal yellow",
             13, "black", "middle");
  const fs::path dir = fs::path(config.out) / "overlays";
  fs::create_directories(dir);
  const std::string stem =
      r.label + "_c" + std::to_string(r.cell) + "_e" + std::to_string(r.episode);
  WriteFileAtomically(dir / (stem + ".svg"), svg.str());
  // The map's blocked cells at 0.1 m as rectangles [x0, y0, x1, y1] (runs along x), for plot.py.
  json blocked = json::array();
  const int k = std::max(1, static_cast<int>(std::lround(0.1 / grid.resolution())));
  for (int by = 0; by * k < grid.height(); ++by) {
    int run = -1;
    for (int bx = 0; bx <= (grid.width() + k - 1) / k; ++bx) {
      bool b = false;
      for (int iy = by * k; iy < std::min(grid.height(), (by + 1) * k) && !b; ++iy)
        for (int ix = bx * k; ix < std::min(grid.width(), (bx + 1) * k) && !b; ++ix)
          b = grid.IsBlocked(ix, iy);
      if (b && run < 0) run = bx;
      if (!b && run >= 0) {
        const Vec2 a = grid.origin() + grid.resolution() * Vec2(run * k, by * k);
        const Vec2 c =
            grid.origin() + grid.resolution() * Vec2(std::min(grid.width(), bx * k),
                                                     std::min(grid.height(), (by + 1) * k));
        blocked.push_back({Mm(a.x()), Mm(a.y()), Mm(c.x()), Mm(c.y())});
        run = -1;
      }
    }
  }
  WriteFileAtomically(dir / (stem + ".json"),
                      json{{"cell", r.cell},
                           {"episode", r.episode},
                           {"scenario", r.scenario},
                           {"view", {Mm(lo.x()), Mm(lo.y()), Mm(hi.x()), Mm(hi.y())}},
                           {"blocked", blocked},
                           {"arms", overlay_arms}}
                              .dump() +
                          "\n");
}

}  // namespace stwp::experiments
