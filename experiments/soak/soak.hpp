#pragma once
// The soak run (docs/reliability.md#soak): seeded random episodes on generated scenes, with
// every waypoint generator and both learned and geometric local planners, counting outcomes,
// escaped exceptions and the process's memory as it goes.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "stwp/core/faults.hpp"

namespace stwp::experiments {

struct SoakOptions {
  int episodes = 2000;        ///< >= 1
  std::uint64_t seed = 1;
  int jobs = 1;               ///< worker threads, >= 1; the episodes do not depend on it
  std::vector<std::string> arms = {"st-wp", "sh-wp", "sub-wp", "goal-only"};
  std::vector<std::string> locals = {"cadrl", "orca"};
  int min_obstacles = 0, max_obstacles = 40;    ///< per episode, uniform; 0 <= min <= max
  double min_speed = 0.1, max_speed = 1.5;      ///< obstacle speed [m/s], 0 < min <= max
  double min_size = 12.0, max_size = 20.0;      ///< map width and height [m], 10 <= min <= max
  double min_route = 6.0, max_route = 16.0;     ///< route length [m], 0 < min <= max
  double time_limit = 20.0;                     ///< simulated seconds per episode, > 0
  /// Every episode gets one random fault (core/faults.hpp) lasting 1-3 s somewhere in the
  /// first half of the episode.
  bool faults = false;
  int rss_every = 100;  ///< sample the memory after every this many episodes, >= 1

  bool IsValid(std::string* error) const;
};

/// One episode of the soak.
struct SoakEpisode {
  int index = 0;
  std::string kind, arm, local;
  int obstacles = 0;  ///< requested
  double speed = 0.0;
  std::string fault;   ///< Fault::Describe(), empty without
  std::string status;  ///< EpisodeStatus name, "no_layout" (the generator found no scene)
                       ///< or "exception"
  std::string message;
  double time = 0.0;   ///< simulated [s]
  int fallbacks = 0;   ///< fallbacks the generator took
  int wall_clock_caps = 0;
  double wall_time_s = 0.0;
};

struct MemorySample {
  int episodes_done = 0;
  long vm_rss_kb = 0;     ///< /proc/self/status VmRSS (0 where unavailable)
  long vm_hwm_kb = 0;     ///< /proc/self/status VmHWM
  long ru_maxrss_kb = 0;  ///< getrusage(RUSAGE_SELF).ru_maxrss
};

struct SoakResult {
  std::vector<SoakEpisode> episodes;  ///< in index order
  std::map<std::string, int> outcomes;  ///< per status
  std::map<std::string, int> fallbacks;  ///< per fallback kind, over all episodes
  int exceptions = 0;                 ///< exceptions that escaped an episode
  int without_outcome = 0;            ///< episodes that ended still "running" (must be 0)
  int planner_errors = 0;             ///< kPlannerError + kInvalidCommand episodes
  std::vector<MemorySample> memory;
  double wall_time_s = 0.0;
  bool ok() const { return exceptions == 0 && without_outcome == 0 && planner_errors == 0; }
};

/// Memory of this process now.
MemorySample SampleMemory(int episodes_done);
/// Runs the soak. Throws InputError for invalid options or unknown planner names.
SoakResult RunSoak(const SoakOptions& options, bool progress);
/// JSON report: options, outcomes, fallbacks, exceptions, memory samples, every episode.
std::string SoakJson(const SoakOptions& options, const SoakResult& result);

}  // namespace stwp::experiments
