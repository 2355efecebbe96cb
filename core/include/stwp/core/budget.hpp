#pragma once
// Termination condition passed into every search and solve (OMPL style).
#include <chrono>
#include <cstdint>
#include <limits>

namespace stwp {

/// A wall-clock and iteration budget. Results are reproducible only when the iteration
/// limit, not the clock, ends a search: experiments set both and report which one fired.
class Budget {
 public:
  explicit Budget(double max_seconds = std::numeric_limits<double>::infinity(),
                  std::int64_t max_iterations = std::numeric_limits<std::int64_t>::max())
      : max_seconds_(max_seconds), max_iterations_(max_iterations),
        start_(std::chrono::steady_clock::now()) {}

  /// True when either limit has been reached after `iterations` iterations. Without a wall
  /// clock limit (max_seconds = +infinity) the clock is not read: searches call this at every
  /// expansion, and reading the clock there cost more than some expansions.
  bool Exhausted(std::int64_t iterations) const {
    return iterations >= max_iterations_ ||
           (max_seconds_ != std::numeric_limits<double>::infinity() &&
            ElapsedSeconds() >= max_seconds_);
  }
  bool IterationsExhausted(std::int64_t iterations) const { return iterations >= max_iterations_; }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  double max_seconds() const { return max_seconds_; }
  std::int64_t max_iterations() const { return max_iterations_; }

 private:
  double max_seconds_;
  std::int64_t max_iterations_;
  std::chrono::steady_clock::time_point start_;
};

/// Simple stopwatch for reporting timings.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void Restart() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// CPU time of the calling thread [s] (CLOCK_THREAD_CPUTIME_ID): what a benchmark on a shared
/// machine reports as "on one core".
double ThreadCpuSeconds();

}  // namespace stwp
