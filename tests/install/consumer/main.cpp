// A program outside the stwp tree, built against the installed package and installed into
// the same prefix (argv[1]). It checks that the library finds its own installed data: the
// default CADRL weights resolve to <prefix>/share/stwp (the running program's prefix comes
// before the source tree, docs/local.md#where-the-default-weights-are-found) and load, and
// that STWP_DATA_DIR pointing elsewhere is obeyed, or named in the error when it lacks them.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "stwp/core/esdf.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/sim/office_map.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: stwp_consumer <install prefix>\n");
    return 2;
  }
  const stwp::OccupancyGrid office = stwp::MakeOfficeMap();
  const stwp::Esdf esdf(office);
  const double d = esdf.Distance(stwp::OfficeStart());
  if (office.empty() || !(d > 0.0)) {
    std::fprintf(stderr, "consumer: office start not free (distance %g)\n", d);
    return 1;
  }
  std::printf("consumer: office map %dx%d, start clearance %.3f m\n", office.width(),
              office.height(), d);

  const fs::path installed =
      fs::canonical(argv[1]) / "share" / "stwp" / "local" / "models" / "cadrl.bin";
  unsetenv("STWP_DATA_DIR");
  const std::string found = stwp::DefaultCadrlModelPath();
  if (fs::weakly_canonical(found) != installed) {
    std::fprintf(stderr, "consumer: default CADRL weights resolve to %s, not the installed %s\n",
                 found.c_str(), installed.c_str());
    return 1;
  }
  const stwp::CadrlPlanner planner(found);
  std::printf("consumer: CADRL planner '%s' loaded from %s\n", planner.name().c_str(),
              found.c_str());

  // An explicit data directory is the only place looked at: the weights when it has them,
  // an InputError naming it when it does not.
  const fs::path share = installed.parent_path().parent_path().parent_path();
  setenv("STWP_DATA_DIR", share.c_str(), 1);
  if (fs::weakly_canonical(stwp::DefaultCadrlModelPath()) != installed) {
    std::fprintf(stderr, "consumer: STWP_DATA_DIR=%s not obeyed\n", share.c_str());
    return 1;
  }
  const fs::path empty = fs::canonical(argv[1]).parent_path() / "no-data";
  fs::create_directories(empty);
  setenv("STWP_DATA_DIR", empty.c_str(), 1);
  try {
    stwp::DefaultCadrlModelPath();
    std::fprintf(stderr, "consumer: no error for STWP_DATA_DIR=%s without weights\n",
                 empty.c_str());
    return 1;
  } catch (const stwp::InputError& e) {
    if (std::string(e.what()).find(empty.string()) == std::string::npos) {
      std::fprintf(stderr, "consumer: the error does not name %s: %s\n", empty.c_str(), e.what());
      return 1;
    }
    std::printf("consumer: without weights: %s\n", e.what());
  }
  return 0;
}
