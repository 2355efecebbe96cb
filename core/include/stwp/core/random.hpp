#pragma once
// Seeded randomness: one seed in, per-component generators derived by hashing
// (docs/core-model.md#seeds-corerandomhpp).
#include <cstdint>
#include <random>
#include <string_view>

namespace stwp {

/// SplitMix64 finaliser; a good 64-bit mixing function.
std::uint64_t Mix64(std::uint64_t x);

/// Derives the seed of one component of one episode, e.g. DeriveSeed(seed, 3, "scenario").
/// Never depends on the clock or on call order.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t episode, std::string_view component);

/// A generator for (seed, episode, component).
inline std::mt19937_64 MakeRng(std::uint64_t seed, std::uint64_t episode,
                               std::string_view component) {
  return std::mt19937_64(DeriveSeed(seed, episode, component));
}

/// Uniform double in [lo, hi) from the raw 64-bit output (portable across standard libraries,
/// unlike std::uniform_real_distribution).
inline double UniformReal(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

/// Uniform integer in [0, n) (n > 0), portable.
inline std::uint64_t UniformIndex(std::mt19937_64& rng, std::uint64_t n) { return rng() % n; }

}  // namespace stwp
