#pragma once
// Helpers shared by the fuzz harnesses: a private scratch directory per process (removed at
// exit) for the readers that take file paths, and a loud failure for a broken invariant.
#include <cstddef>
#include <cstdint>
#include <string>

namespace stwp::fuzz {

/// The harness's scratch directory (created under $TMPDIR on first use, removed at exit).
const std::string& ScratchDir();
/// Writes `size` bytes to ScratchDir()/name and returns the full path.
std::string WriteScratch(const std::string& name, const std::uint8_t* data, std::size_t size);
std::string WriteScratch(const std::string& name, const std::string& text);
/// Prints `what` and aborts, so libFuzzer records the input as a crash.
[[noreturn]] void Broken(const std::string& what);

}  // namespace stwp::fuzz
