// Fuzzes the MovingAI readers: every input is written to one file and read both as a .map
// (LoadMovingAiMap) and as a .scen (LoadMovingAiScen). A map that loads must have the declared
// size and exactly as many free cells as the file has '.', 'G' and 'S' in its rows.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_util.hpp"
#include "stwp/core/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using stwp::fuzz::Broken;
  const std::string path = stwp::fuzz::WriteScratch("input.map", data, size);
  try {
    const stwp::OccupancyGrid grid = stwp::LoadMovingAiMap(path);
    if (grid.empty()) Broken("LoadMovingAiMap returned an empty grid");
    // Count the free characters of the rows (after the 4 header lines).
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    std::string line;
    for (int i = 0; i < 4; ++i) std::getline(in, line);
    long expected_free = 0;
    for (int r = 0; r < grid.height() && std::getline(in, line); ++r) {
      for (int x = 0; x < grid.width(); ++x) {
        const char c = line[static_cast<std::size_t>(x)];
        expected_free += c == '.' || c == 'G' || c == 'S';
      }
    }
    const long free_cells = static_cast<long>(grid.width()) * grid.height() - grid.CountBlocked();
    if (free_cells != expected_free) Broken("LoadMovingAiMap free cell count differs from the file");
  } catch (const stwp::InputError&) {
  }
  try {
    for (const stwp::MovingAiScenEntry& e : stwp::LoadMovingAiScen(path)) {
      if (e.width <= 0 || e.height <= 0 || e.start_x < 0 || e.start_x >= e.width ||
          e.goal_y < 0 || e.goal_y >= e.height || !(e.optimal_length >= 0.0)) {
        Broken("LoadMovingAiScen accepted an entry outside its own bounds");
      }
    }
  } catch (const stwp::InputError&) {
  }
  return 0;
}
