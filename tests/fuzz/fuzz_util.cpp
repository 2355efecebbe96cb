#include "fuzz_util.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

namespace stwp::fuzz {

namespace fs = std::filesystem;

namespace {
std::string g_dir;  // NOLINT: process-wide scratch directory

void RemoveScratch() {
  std::error_code ec;
  if (!g_dir.empty()) fs::remove_all(g_dir, ec);
}
}  // namespace

const std::string& ScratchDir() {
  if (g_dir.empty()) {
    std::string templ = (fs::temp_directory_path() / "stwp_fuzz_scratch.XXXXXX").string();
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    if (::mkdtemp(buf.data()) == nullptr) Broken("cannot create a scratch directory");
    g_dir = buf.data();
    std::atexit(RemoveScratch);
  }
  return g_dir;
}

std::string WriteScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (fs::path(ScratchDir()) / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) Broken("cannot write " + path);
  return path;
}

std::string WriteScratch(const std::string& name, const std::string& text) {
  return WriteScratch(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

void Broken(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}

}  // namespace stwp::fuzz
