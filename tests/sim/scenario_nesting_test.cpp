// Deeply nested JSON is rejected while parsing. Found while writing the fuzz harnesses (their
// inputs are too short to reach it): 200 000 nested brackets in any field parsed fine, then the
// error message's json::dump recursed past the end of the stack and the reader crashed.
#include <gtest/gtest.h>

#include <string>

#include "stwp/sim/scenario.hpp"

namespace stwp {
namespace {

std::string Nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenarios(text, "deep.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioNesting, DeepArraysInAnyFieldAreAnInputError) {
  const std::string arena = "{\"scenarios\": [{\"scene_name\": " + Nested(200000) + "}]}";
  const std::string stwp =
      "{\"format\": \"stwp-scenario-1\", \"scene_name\": \"x\", \"junk\": " + Nested(200000) + "}";
  for (const std::string& text : {arena, stwp}) {
    const std::string what = ErrorOf(text);
    EXPECT_NE(what.find("deep.json"), std::string::npos) << what.substr(0, 200);
    EXPECT_NE(what.find("nested too deeply"), std::string::npos) << what.substr(0, 200);
  }
  // The arena message names where the nesting went too deep.
  EXPECT_NE(ErrorOf(arena).find("'scenarios[0].scene_name[0][0]"), std::string::npos);
}

TEST(ScenarioNesting, ModestNestingStillReachesTheFieldCheck) {
  // 10 levels parse; the field check then rejects the array with its own message.
  const std::string what =
      ErrorOf("{\"scenarios\": [{\"scene_name\": " + Nested(10) + "}]}");
  EXPECT_NE(what.find("scenarios[0].scene_name"), std::string::npos) << what;
  EXPECT_NE(what.find("must be a string"), std::string::npos) << what;
}

}  // namespace
}  // namespace stwp
