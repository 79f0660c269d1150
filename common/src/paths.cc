#include "symx/common/paths.h"

#include <glob.h>

#include <algorithm>
#include <filesystem>

namespace symx {
namespace fs = std::filesystem;

std::string ResolvePath(const std::string& path, const std::string& dir) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(dir) / p;
  return p.lexically_normal().string();
}

std::vector<std::string> ExpandGlob(const std::string& pattern, const std::string& dir) {
  const std::string full = ResolvePath(pattern, dir);
  std::error_code ec;
  // a file named exactly is taken literally, glob characters and all (model[1].pt)
  if (fs::is_regular_file(full, ec)) return {full};
  std::vector<std::string> out;
  glob_t g;
  if (::glob(full.c_str(), 0, nullptr, &g) == 0) {
    for (size_t i = 0; i < g.gl_pathc; ++i) {
      if (fs::is_regular_file(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
    }
  }
  ::globfree(&g);
  std::sort(out.begin(), out.end());
  return out;
}

std::string GlobEscape(const std::string& path) {
  std::string out;
  for (char c : path) {
    if (c == '*' || c == '?' || c == '[' || c == ']' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

namespace {
std::string& ExecutableDirOverride() {
  static std::string dir;
  return dir;
}
}  // namespace

void SetExecutableDir(const std::string& dir) { ExecutableDirOverride() = dir; }

std::string ExecutableDir() {
  if (!ExecutableDirOverride().empty()) return ExecutableDirOverride();
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

}  // namespace symx
