#include "symx/envs/mujoco_handlers.h"

#include <mujoco/mujoco.h>

#include <mutex>

namespace symx {
namespace {

std::mutex warnings_mutex;
std::vector<std::string> warnings;

void OnMujocoError(const char* message) { throw MujocoError(std::string("MuJoCo error: ") + message); }

void OnMujocoWarning(const char* message) {
  std::lock_guard<std::mutex> lock(warnings_mutex);
  warnings.emplace_back(message);
}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = OnMujocoError;
    mju_user_warning = OnMujocoWarning;
  });
}

std::vector<std::string> TakeMujocoWarnings() {
  std::lock_guard<std::mutex> lock(warnings_mutex);
  std::vector<std::string> out;
  out.swap(warnings);
  return out;
}

}  // namespace symx
