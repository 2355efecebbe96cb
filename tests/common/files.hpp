#pragma once
// Reads a whole file, for tests that compare outputs byte for byte.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace stwp::testing {

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace stwp::testing
