#pragma once
// The exit status of every experiment binary (docs/reliability.md#exit-codes):
//   0  done (results may still contain failed episodes: they are data, not a failed run)
//   1  a run failed: a query, problem or scene the binary was asked for failed, or an
//      unexpected exception ended it
//   2  bad input or usage: an unknown or malformed flag, a missing or malformed input file,
//      an invalid value (stwp::InputError)
// Header-only, for the binaries' main() functions.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <optional>

#include "stwp/core/types.hpp"

namespace stwp::experiments {

enum ExitCode : int { kExitDone = 0, kExitRunFailed = 1, kExitBadInput = 2 };

/// Parses the command line. nullopt: go on. Otherwise main returns the value: kExitDone after
/// --help (printed on stdout), kExitBadInput after a parse error (CLI11's message and the
/// hint to --help on stderr). Stands in for CLI11_PARSE, whose codes are CLI11's own.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitDone : kExitBadInput;
  }
  return std::nullopt;
}

/// The exit code for an exception that ended the run, after printing "<program>: <what>" on
/// stderr: kExitBadInput for an InputError, kExitRunFailed for anything else.
inline int ExitCodeFor(const char* program, const std::exception& e) {
  std::fprintf(stderr, "%s: %s\n", program, e.what());
  return dynamic_cast<const InputError*>(&e) != nullptr ? kExitBadInput : kExitRunFailed;
}

}  // namespace stwp::experiments
