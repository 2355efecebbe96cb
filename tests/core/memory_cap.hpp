#pragma once
// Runs a reader in a child process whose address space may grow by at most `cap_bytes`, so a
// test can prove that a malformed header is rejected before the reader allocates what the
// header promises (an allocation beyond the cap fails: std::bad_alloc, or a sanitizer abort).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <fstream>
#include <functional>
#include <new>
#include <string>

#include "stwp/core/types.hpp"

namespace stwp::testing_support {

/// Child exit codes of RunWithMemoryCap.
enum CapOutcome { kInputError = 0, kNoError = 1, kOutOfMemory = 2, kOtherError = 3 };

/// Runs `fn` in a forked child limited to its current virtual size plus `cap_bytes`; returns
/// how it ended (kOutOfMemory also for a signal, e.g. a sanitizer's abort).
inline int RunWithMemoryCap(std::size_t cap_bytes, const std::function<void()>& fn) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return kOtherError;
  if (pid == 0) {
    long pages = 0;
    std::ifstream("/proc/self/statm") >> pages;
    const rlim_t limit = static_cast<rlim_t>(pages) * ::sysconf(_SC_PAGESIZE) + cap_bytes;
    const rlimit rl{limit, limit};
    if (::setrlimit(RLIMIT_AS, &rl) != 0) ::_exit(kOtherError);
    int code = kNoError;
    try {
      fn();
    } catch (const InputError&) {
      code = kInputError;
    } catch (const std::bad_alloc&) {
      code = kOutOfMemory;
    } catch (...) {
      code = kOtherError;
    }
    ::_exit(code);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return kOtherError;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return kOutOfMemory;
}

/// The message of the InputError `fn` throws ("" when it throws none).
inline std::string InputErrorMessage(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace stwp::testing_support
