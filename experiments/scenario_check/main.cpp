// stwp-scenario-check: loads scenario files with stwp's loader (any supported format) and
// prints, per file, the format, each scene's summary and the warnings.
//   stwp-scenario-check [--strict] [--quiet] FILE...
// Exit status (docs/reliability.md#exit-codes): 0 every file loaded; 2 bad input: at least
// one did not (its InputError is printed), or a usage error.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "stwp/sim/scenario.hpp"

namespace {

void PrintScene(const stwp::Scenario& s) {
  std::printf("  scene '%s': start (%s, %s) -> goal (%s, %s), repeats %d, %zu dynamic, %zu "
              "static circles, %zu static polygons, %zu watchers\n",
              s.name.c_str(), stwp::FormatNumber(s.start.x()).c_str(),
              stwp::FormatNumber(s.start.y()).c_str(), stwp::FormatNumber(s.goal.x()).c_str(),
              stwp::FormatNumber(s.goal.y()).c_str(), s.repeats, s.dynamic_obstacles.size(),
              s.static_circles.size(), s.static_polygons.size(), s.watchers.size());
}

int Usage() {
  std::cerr << "usage: stwp-scenario-check [--strict] [--quiet] FILE...\n"
               "  --strict  every warning is an error\n"
               "  --quiet   one line per file\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  stwp::ScenarioLoadOptions options;
  bool quiet = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--strict") {
      options.strict = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "-h" || a == "--help") {
      Usage();
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "unknown option " << a << "\n";
      return Usage();
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) return Usage();
  int failed = 0;
  for (const std::string& path : files) {
    try {
      const stwp::ScenarioFile f = stwp::LoadScenarioFile(path, options);
      std::printf("ok %s: %s, %zu scene(s), %zu warning(s)\n", path.c_str(),
                  stwp::ToString(f.format), f.scenarios.size(), f.warnings.size());
      if (quiet) continue;
      for (const stwp::Scenario& s : f.scenarios) PrintScene(s);
      for (const stwp::ScenarioWarning& w : f.warnings) {
        std::printf("  warning: %s\n", w.ToString().c_str());
      }
    } catch (const stwp::InputError& e) {
      ++failed;
      std::printf("FAILED %s\n", e.what());
    }
  }
  std::printf("%zu loaded, %d failed\n", files.size() - static_cast<std::size_t>(failed), failed);
  return failed == 0 ? 0 : 2;
}
