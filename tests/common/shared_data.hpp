#pragma once
// Tests that read the real map and scenarios of ../shared/data (STWP_SHARED_DATA_DIR): a
// user's clone has none, so they skip with a message; under CI (CI=true) the data must be
// there, and its absence fails the test instead.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace stwp::testing {
inline bool InCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::strcmp(ci, "true") == 0;
}
}  // namespace stwp::testing

/// Skips the test (fails it under CI=true) when `path` does not exist.
#define STWP_REQUIRE_SHARED_DATA(path)                                                    \
  do {                                                                                    \
    if (!std::filesystem::exists(path)) {                                                 \
      if (::stwp::testing::InCi()) {                                                      \
        GTEST_FAIL() << "shared data absent at " << (path) << " (CI=true: it must be there)"; \
      } else {                                                                            \
        GTEST_SKIP() << "shared data absent at " << (path);                               \
      }                                                                                   \
    }                                                                                     \
  } while (0)
