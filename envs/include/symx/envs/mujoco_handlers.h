// MuJoCo 2.2's default error handler prints, waits for Enter and exits; its
// warning handler prints. InstallMujocoHandlers() replaces both, once per
// process: errors become symx::MujocoError exceptions, warnings are counted
// and kept so that callers (and tests) can see them.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace symx {

class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void InstallMujocoHandlers();

// warnings MuJoCo reported since the last call (and clears them)
std::vector<std::string> TakeMujocoWarnings();

}  // namespace symx
