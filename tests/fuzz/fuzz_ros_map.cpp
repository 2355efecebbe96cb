// Fuzzes the map_server reader (LoadRosMap: YAML fields + PGM/PNG image). An input is the
// YAML text, a NUL byte, then the image bytes; the harness writes them to m.yaml and m.pgm
// (the image format is detected by content, so a PNG works under that name too). A map that
// loads must survive SaveRosMap -> LoadRosMap with the same cells, size, resolution, origin.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_util.hpp"
#include "stwp/core/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using stwp::fuzz::Broken;
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t yaml_size = nul ? static_cast<std::size_t>(nul - data) : size;
  const std::size_t image_offset = nul ? yaml_size + 1 : size;
  const std::string yaml = stwp::fuzz::WriteScratch("m.yaml", data, yaml_size);
  stwp::fuzz::WriteScratch("m.pgm", data + image_offset, size - image_offset);
  stwp::OccupancyGrid grid;
  try {
    grid = stwp::LoadRosMap(yaml);
  } catch (const stwp::InputError&) {
    return 0;  // rejected with a message: the expected outcome for most inputs
  }
  if (grid.empty()) Broken("LoadRosMap returned an empty grid");
  // The trinary writer must reproduce exactly what was read.
  const std::string saved = stwp::fuzz::ScratchDir() + "/saved.yaml";
  stwp::SaveRosMap(grid, saved);
  const stwp::OccupancyGrid back = stwp::LoadRosMap(saved);
  if (back.width() != grid.width() || back.height() != grid.height() ||
      back.resolution() != grid.resolution() || back.origin() != grid.origin()) {
    Broken("SaveRosMap -> LoadRosMap changed the map geometry");
  }
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (back.at(x, y) != grid.at(x, y)) Broken("SaveRosMap -> LoadRosMap changed a cell");
    }
  }
  return 0;
}
