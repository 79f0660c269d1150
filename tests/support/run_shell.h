// Runs a shell command line for the tests that drive the real symx binary.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace symx::testing {

struct ShellResult {
  int status;          // exit status; 128 + signal if the command died by one
  std::string output;  // what it wrote to stdout (redirect stderr in the command to capture it)
};

inline ShellResult RunShell(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  std::string output;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) output.append(buf, n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), output};
}

}  // namespace symx::testing
