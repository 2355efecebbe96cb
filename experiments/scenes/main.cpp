// stwp-scenes: writes N generated scenes spread over the chosen kinds, each as
// DIR/<name>/map.yaml + map.pgm + scenario.json (arena-rosnav) + scene.svg, and
// DIR/index.json listing them (docs/scenes.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../common/exit_codes.hpp"
#include "stwp/sim/scene_family.hpp"

namespace {

// The scene pictures side by side in `columns` columns, as one SVG (each scene's own SVG,
// without its legend, nested at its place) under one legend line.
std::string Overview(const std::vector<stwp::GeneratedScene>& scenes, int columns) {
  constexpr double kCell = 420.0, kMargin = 10.0, kLegend = 24.0;
  std::ostringstream body;
  double x = 0.0, y = kLegend, row_h = 0.0, total_w = 0.0;
  int col = 0;
  for (const stwp::GeneratedScene& s : scenes) {
    const double w = s.grid.width() * s.grid.resolution();
    const double h = s.grid.height() * s.grid.resolution();
    std::string svg = stwp::SceneSvg(s, s.scenario.name + " (" + stwp::ToString(s.kind) + ")",
                                     kCell, /*legend=*/false);
    svg = svg.substr(svg.find("<svg"));
    svg.replace(0, 4, "<svg x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\"");
    body << svg << "\n";
    row_h = std::max(row_h, kCell * h / w + 2 * kMargin);
    x += kCell + 2 * kMargin;
    total_w = std::max(total_w, x);
    if (++col == columns) {
      col = 0;
      x = 0.0;
      y += row_h;
      row_h = 0.0;
    }
  }
  const double total_h = y + row_h;
  std::ostringstream legend;
  legend << "<text x=\"" << kMargin << "\" y=\"17\" font-family=\"sans-serif\" font-size=\"13\">"
         << "<tspan fill=\"#1e64c8\">route</tspan> (dashed: detour)  "
         << "<tspan fill=\"#2e7d32\">door</tspan>  start <tspan fill=\"#1b9e3a\">&#9679;</tspan> "
         << "goal <tspan fill=\"#c62828\">&#9679;</tspan>  obstacles:";
  for (int r = 0; r < stwp::kNumObstacleRoles; ++r) {
    const auto role = static_cast<stwp::ObstacleRole>(r);
    legend << " <tspan fill=\"" << stwp::SceneRoleColor(role) << "\">" << stwp::ToString(role)
           << "</tspan>";
  }
  legend << "  (dashed circles: watchers)</text>\n";
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << total_w << "\" height=\""
      << total_h << "\" viewBox=\"0 0 " << total_w << " " << total_h << "\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << legend.str() << body.str() << "</svg>\n";
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes a seeded family of generated scenes (maps + arena-rosnav scenarios)."};
  std::string out;
  int count = 10;
  std::uint64_t seed = 1;
  std::vector<std::string> kind_names;
  stwp::SceneFamilyOptions options;
  bool svg = true;
  std::string overview;
  int overview_count = 6;
  int overview_columns = 3;
  app.add_option("--out", out, "output directory (DIR/<scene>/..., DIR/index.json)")->required();
  app.add_option("--count", count, "number of scenes")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--seed", seed, "family seed")->capture_default_str();
  app.add_option("--kinds", kind_names,
                 "comma-separated kinds, scene i gets kind i mod K (default: office,field,"
                 "warehouse,maze,campus)")
      ->delimiter(',');
  app.add_option("--resolution", options.resolution, "map cell size [m]")->capture_default_str();
  app.add_option("--min-obstacles", options.min_obstacles, "dynamic obstacles per scene, at least")
      ->capture_default_str();
  app.add_option("--max-obstacles", options.max_obstacles, "dynamic obstacles per scene, at most")
      ->capture_default_str();
  app.add_flag("!--no-svg", svg, "do not write scene.svg per scene");
  app.add_option("--overview", overview, "also write one SVG showing the first scenes");
  app.add_option("--overview-count", overview_count, "scenes in the overview")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--overview-columns", overview_columns, "columns of the overview")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;

  std::vector<stwp::SceneKind> kinds;
  for (const std::string& name : kind_names) {
    const auto k = stwp::SceneKindFromString(name);
    if (!k) {
      std::fprintf(stderr,
                   "error: --kinds: unknown kind '%s' (expected office, field, warehouse, "
                   "maze or campus)\n",
                   name.c_str());
      return stwp::experiments::kExitBadInput;
    }
    kinds.push_back(*k);
  }
  if (kinds.empty()) kinds = stwp::AllSceneKinds();
  std::string error;
  if (!options.IsValid(&error)) {
    std::fprintf(stderr, "error: %s\n", error.c_str());
    return stwp::experiments::kExitBadInput;
  }

  try {
    std::vector<stwp::SceneIndexEntry> index;
    std::vector<stwp::GeneratedScene> shown;
    int failed = 0;
    double total_time_s = 0.0, max_seconds = 0.0;
    for (int i = 0; i < count; ++i) {
      const stwp::SceneKind kind = kinds[static_cast<std::size_t>(i) % kinds.size()];
      const std::string name = stwp::SceneName(kind, i);
      stwp::GeneratedScene scene = stwp::GenerateScene(kind, stwp::SceneSeed(seed, i), options);
      total_time_s += scene.time_s;
      max_seconds = std::max(max_seconds, scene.time_s);
      if (!scene.ok()) {
        std::fprintf(stderr, "%s: %s\n", name.c_str(), scene.message.c_str());
        ++failed;
        continue;
      }
      scene.scenario.name = name;
      stwp::WriteScene(scene, (std::filesystem::path(out) / name).string(), svg);
      for (const std::string& f : scene.summary.failures) {
        std::fprintf(stderr, "%s: not placed: %s\n", name.c_str(), f.c_str());
      }
      index.push_back(stwp::MakeIndexEntry(scene, name));
      std::printf("%-14s %5.1f x %4.1f m  route %5.1f m  %s  (%.0f ms)\n", name.c_str(),
                  index.back().width, index.back().height, scene.route_length,
                  scene.summary.Brief().c_str(), 1e3 * scene.time_s);
      if (static_cast<int>(shown.size()) < overview_count && !overview.empty()) {
        shown.push_back(std::move(scene));
      }
    }
    const std::string index_path = (std::filesystem::path(out) / "index.json").string();
    std::ofstream f(index_path, std::ios::binary);
    f << stwp::SceneIndexJson(index, seed);
    if (!f) throw stwp::InputError(index_path, "<file>", "", "write failed");
    if (!overview.empty()) {
      std::ofstream o(overview, std::ios::binary);
      o << Overview(shown, overview_columns);
      if (!o) throw stwp::InputError(overview, "<file>", "", "write failed");
    }
    std::printf(
        "wrote %zu scenes to %s (%d failed); generation %.0f ms per scene on average, "
        "%.0f ms at most\n",
        index.size(), out.c_str(), failed, 1e3 * total_time_s / count, 1e3 * max_seconds);
    return failed ? stwp::experiments::kExitRunFailed : stwp::experiments::kExitDone;
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-scenes", e);
  }
}
