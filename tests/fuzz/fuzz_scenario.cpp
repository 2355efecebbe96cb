// Fuzzes the scenario reader through its public in-memory entry point ParseScenarios (both
// formats: arena-rosnav's "scenarios" list and stwp-scenario-1). Every scenario that parses
// must serialise, parse back, and serialise to the same text (SerializeScenario promises an
// exact round trip).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "stwp/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using stwp::fuzz::Broken;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<stwp::Scenario> scenarios;
  try {
    scenarios = stwp::ParseScenarios(text, "fuzz.json");
  } catch (const stwp::InputError&) {
    return 0;
  }
  if (scenarios.empty()) Broken("ParseScenarios returned no scenario and no error");
  for (const stwp::Scenario& s : scenarios) {
    std::string once;
    try {
      once = stwp::SerializeScenario(s);
    } catch (const stwp::InputError& e) {
      Broken(std::string("a parsed scenario does not serialise: ") + e.what());
    }
    std::vector<stwp::Scenario> back;
    try {
      back = stwp::ParseScenarios(once, "fuzz.json");
    } catch (const stwp::InputError& e) {
      Broken(std::string("a serialised scenario does not parse: ") + e.what());
    }
    if (back.size() != 1) Broken("a serialised scenario parses to " + std::to_string(back.size()));
    if (stwp::SerializeScenario(back[0]) != once) Broken("the scenario round trip is not exact");
  }
  return 0;
}
