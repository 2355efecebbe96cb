#include "generate.hpp"

#include <cstdio>
#include <filesystem>

#include "stwp/backend/problem_io.hpp"

namespace stwp::refine {

namespace fs = std::filesystem;

std::vector<std::string> GenerateProblems(const GeneratorOptions& options, const std::string& dir) {
  if (options.map.empty()) throw InputError("<flags>", "--map", "", "--generate needs --map");
  if (options.count < 1) {
    throw InputError("<flags>", "--count", std::to_string(options.count), "must be >= 1");
  }
  backend::StaticMapCache cache;
  const auto map = cache.Get(options.map, options.robot_radius);
  fs::create_directories(dir);
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(options.map), fs::absolute(dir), ec);
  const std::string map_field =
      ec || rel.empty() ? fs::absolute(options.map).string() : rel.string();
  std::vector<std::string> files;
  for (int index = 0; index < options.count; ++index) {
    const backend::RefineProblem problem =
        backend::GenerateLineProblem(map, options.problem, options.seed, index);
    char name[64];
    std::snprintf(name, sizeof(name), "problem_%03d.json", index);
    const std::string path = (fs::path(dir) / name).string();
    backend::SaveRefineProblem(
        problem, map_field, path,
        {{"generator", "stwp-refine --generate, seed " + std::to_string(options.seed) + ", index " +
                           std::to_string(index)}});
    files.push_back(path);
  }
  return files;
}

}  // namespace stwp::refine
