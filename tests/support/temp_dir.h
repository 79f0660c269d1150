// A fresh private folder per test (mode 0700, so the plugin loader's
// "writable by others" check does not fire on /tmp itself).
#pragma once

#include <stdlib.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace symx::testing {

inline std::string MakeTempDir() {
  std::string pattern = "/tmp/symx_test_XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

inline std::string WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

}  // namespace symx::testing
