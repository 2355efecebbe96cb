// stwp-soak: seeded random episodes on generated scenes (every waypoint generator, CADRL and
// ORCA) for the sanitizer builds: no crash, no escaped exception, every episode with an
// outcome, and the process's memory sampled along the run. See docs/reliability.md#soak.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <string>

#include "../common/exit_codes.hpp"
#include "soak.hpp"

int main(int argc, char** argv) {
  namespace ex = stwp::experiments;
  ex::SoakOptions o;
  std::string out;
  bool quiet = false;
  CLI::App app{"stwp-soak: seeded random episodes under every arm and local planner"};
  app.add_option("--episodes", o.episodes, "episodes")->capture_default_str();
  app.add_option("--seed", o.seed, "master seed")->capture_default_str();
  app.add_option("--jobs", o.jobs, "worker threads (the episodes do not depend on it)")
      ->capture_default_str();
  app.add_option("--arms", o.arms, "waypoint generators: st-wp, sh-wp, sub-wp, goal-only")
      ->delimiter(',');
  app.add_option("--local", o.locals, "local planners: cadrl, orca, straight")->delimiter(',');
  app.add_option("--min-obstacles", o.min_obstacles, "dynamic obstacles per episode, at least")
      ->capture_default_str();
  app.add_option("--max-obstacles", o.max_obstacles, "dynamic obstacles per episode, at most")
      ->capture_default_str();
  app.add_option("--min-speed", o.min_speed, "obstacle speed [m/s], at least")
      ->capture_default_str();
  app.add_option("--max-speed", o.max_speed, "obstacle speed [m/s], at most")
      ->capture_default_str();
  app.add_option("--time-limit", o.time_limit, "simulated seconds per episode")
      ->capture_default_str();
  app.add_flag("--faults", o.faults,
               "inject one random fault (core/faults.hpp) into every episode");
  app.add_option("--rss-every", o.rss_every, "sample the memory every this many episodes")
      ->capture_default_str();
  app.add_option("--out", out, "write the JSON report here");
  app.add_flag("--quiet", quiet, "no progress line");
  if (const auto code = ex::ParseCommandLine(app, argc, argv)) return *code;

  try {
    const ex::SoakResult r = ex::RunSoak(o, !quiet);
    if (!out.empty()) {
      std::ofstream f(out, std::ios::binary);
      f << ex::SoakJson(o, r) << "\n";
      if (!f) throw stwp::InputError(out, "--out", out, "cannot write the file");
    }
    std::printf("stwp-soak: %zu episodes, seed %llu, %d job(s), %.1f s\n", r.episodes.size(),
                static_cast<unsigned long long>(o.seed), o.jobs, r.wall_time_s);
    for (const auto& [status, n] : r.outcomes) std::printf("  %-22s %d\n", status.c_str(), n);
    int fallbacks = 0;
    for (const auto& [kind, n] : r.fallbacks) fallbacks += n;
    std::printf("fallbacks: %d", fallbacks);
    for (const auto& [kind, n] : r.fallbacks) std::printf("  %s %d", kind.c_str(), n);
    std::printf("\nexceptions: %d  planner errors: %d  without outcome: %d\n", r.exceptions,
                r.planner_errors, r.without_outcome);
    std::printf("memory (VmRSS / VmHWM, MiB):");
    for (const ex::MemorySample& m : r.memory) {
      std::printf("  %d: %.0f / %.0f", m.episodes_done, m.vm_rss_kb / 1024.0, m.vm_hwm_kb / 1024.0);
    }
    std::printf("\n%s\n", r.ok() ? "soak ok" : "soak FAILED");
    for (const ex::SoakEpisode& e : r.episodes) {
      if (e.status == "exception" || e.status == "planner_error" || e.status == "invalid_command") {
        std::printf("  episode %d (%s, %s + %s, %d obstacles at %.2f m/s%s%s): %s: %s\n", e.index,
                    e.kind.c_str(), e.arm.c_str(), e.local.c_str(), e.obstacles, e.speed,
                    e.fault.empty() ? "" : ", fault ", e.fault.c_str(), e.status.c_str(),
                    e.message.c_str());
      }
    }
    return r.ok() ? ex::kExitDone : ex::kExitRunFailed;
  } catch (const std::exception& e) {
    return ex::ExitCodeFor("stwp-soak", e);
  }
}
