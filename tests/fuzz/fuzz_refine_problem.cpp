// Fuzzes the refinement-problem reader (ParseRefineProblem, the stwp-refine JSON format). The
// harness's scratch directory holds a small valid map m.yaml + m.pgm that inputs name as
// "map": "m.yaml" (a relative path resolves against that directory). A problem that parses
// must pass RefineProblem::IsValid, and SaveRefineProblem -> ParseRefineProblem must give back
// the same numbers bit for bit.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "fuzz_util.hpp"
#include "stwp/backend/problem_io.hpp"

namespace {

void WriteMap() {
  // 8 x 6 cells of 0.25 m, free inside, a wall along the top row.
  std::string pgm = "P5\n8 6\n255\n";
  pgm += std::string(8, '\0');
  pgm += std::string(5 * 8, static_cast<char>(254));
  stwp::fuzz::WriteScratch("m.pgm", pgm);
  stwp::fuzz::WriteScratch("m.yaml",
                           "image: m.pgm\nresolution: 0.25\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                           "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

bool Same(const stwp::backend::RefineProblem& a, const stwp::backend::RefineProblem& b) {
  if (a.initial.ts() != b.initial.ts() ||
      a.initial.control_points() != b.initial.control_points() ||
      a.obstacles.size() != b.obstacles.size() || a.limits.v_max != b.limits.v_max ||
      a.limits.a_max != b.limits.a_max || a.clearance != b.clearance ||
      a.map->robot_radius != b.map->robot_radius) {
    return false;
  }
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    const auto &p = a.obstacles[i], &q = b.obstacles[i];
    if (p.position != q.position || p.velocity != q.velocity || p.radius != q.radius) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  WriteMap();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using stwp::fuzz::Broken;
  namespace be = stwp::backend;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string& dir = stwp::fuzz::ScratchDir();
  be::LoadedProblem loaded;
  try {
    loaded = be::ParseRefineProblem(text, "fuzz.json", dir, nullptr);
  } catch (const stwp::InputError&) {
    return 0;
  }
  std::string why;
  if (!loaded.problem.IsValid(&why)) Broken("a parsed problem is invalid: " + why);
  const std::string saved = dir + "/saved.json";
  be::SaveRefineProblem(loaded.problem, loaded.map_path, saved);
  std::ifstream in(saved);
  std::stringstream ss;
  ss << in.rdbuf();
  be::LoadedProblem back;
  try {
    back = be::ParseRefineProblem(ss.str(), saved, dir, nullptr);
  } catch (const stwp::InputError& e) {
    Broken(std::string("a saved problem does not parse: ") + e.what());
  }
  if (!Same(loaded.problem, back.problem)) Broken("the problem round trip is not exact");
  return 0;
}
