#include "symx/runtime/figures.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <vector>

#include "symx/runtime/paths.h"

extern char** environ;

namespace symx {
namespace fs = std::filesystem;

std::string PlotScriptPath() {
  const std::string exe = ExecutableDir();
  if (exe.empty()) return "";
  const fs::path script = fs::path(exe) / ".." / "share" / "symx" / "plot_results.py";
  return fs::is_regular_file(script) ? script.lexically_normal().string() : "";
}

bool DrawFigures(const std::string& results_dir, std::string* message) {
  const std::string script = PlotScriptPath();
  if (script.empty()) {
    *message = "plot_results.py not found next to the symx binary (share/symx)";
    return false;
  }
  // Debian's interpreter, which has python3-matplotlib, ahead of any other python3 on PATH
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python, script, results_dir, "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid;
  if (posix_spawnp(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    *message = "cannot start python3";
    return false;
  }
  int status = 0;
  pid_t waited;
  do {
    waited = waitpid(pid, &status, 0);
  } while (waited < 0 && errno == EINTR);
  if (waited != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *message = script + " failed (is python3-matplotlib installed?)";
    return false;
  }
  *message = "fig2_success.png, fig3_reward.png in " + results_dir;
  return true;
}

}  // namespace symx
