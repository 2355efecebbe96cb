#pragma once
// Files of the experiment tests: read a whole file, make a fresh directory under the test
// temp dir.
#include <gtest/gtest.h>

#include "files.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace stwp::experiments::testing {

using stwp::testing::ReadFile;

inline std::filesystem::path FreshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace stwp::experiments::testing
