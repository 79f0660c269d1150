// `symx import sb3`: runs the importer script (models/tools/sb3/import_sb3.py,
// installed at <prefix>/share/symx/sb3) with Debian's python3, the way
// figures.cc runs plot_results.py. The script's stdout passes through; its
// stderr is collected and its last line becomes the one-line error.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "symx/runtime/commands.h"
#include "symx/common/paths.h"
#include "symx/common/text_util.h"

extern char** environ;

namespace symx {
namespace fs = std::filesystem;

std::string Sb3ImportScriptPath() {
  const std::string exe = ExecutableDir();
  if (exe.empty()) return "";
  const fs::path script = fs::path(exe) / ".." / "share" / "symx" / "sb3" / "import_sb3.py";
  return fs::is_regular_file(script) ? script.lexically_normal().string() : "";
}

namespace {

constexpr const char* kPrefix = "symx import sb3: ";

int Fail(const std::string& message) {
  const std::string line = OneLine(message);
  std::fprintf(stderr, "%s%s\n", line.rfind(kPrefix, 0) == 0 ? "" : kPrefix, line.c_str());
  return 1;
}

std::string LastLine(const std::string& text) {
  const std::size_t end = text.find_last_not_of("\r\n \t");
  if (end == std::string::npos) return "";
  const std::size_t newline = text.find_last_of('\n', end);
  const std::size_t begin = newline == std::string::npos ? 0 : newline + 1;
  return text.substr(begin, end - begin + 1);
}

}  // namespace

int ImportSb3Command(const ImportSb3Options& options) {
  const std::string script = Sb3ImportScriptPath();
  if (script.empty()) return Fail("import_sb3.py not found next to the symx binary (share/symx/sb3)");
  // Debian's interpreter (python3-torch) ahead of any other python3 on PATH;
  // -I: no PYTHONPATH or user site can replace the modules it imports; -B: no .pyc files
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python, "-I", "-B", script, options.model, "-o", options.output};
  if (!options.vecnormalize.empty()) {
    args.push_back("--vecnormalize");
    args.push_back(options.vecnormalize);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return Fail(std::string("cannot start python3: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  pid_t pid;
  std::fflush(stdout);
  const int spawned = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (spawned != 0) {
    ::close(pipe_fds[0]);
    return Fail("cannot start " + python + ": " + std::strerror(spawned));
  }
  std::string errors;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buf, sizeof(buf));
    if (n > 0) {
      if (errors.size() < (1 << 20)) errors.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipe_fds[0]);
  int status = 0;
  pid_t waited;
  do {
    waited = waitpid(pid, &status, 0);
  } while (waited < 0 && errno == EINTR);
  if (waited == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  const std::string reason = OneLine(LastLine(errors));
  if (waited == pid && WIFSIGNALED(status)) {
    return Fail(script + " was killed by signal " + std::to_string(WTERMSIG(status)));
  }
  if (reason.empty()) return Fail(script + " failed with no message");
  Fail(reason);
  return waited == pid && WIFEXITED(status) && WEXITSTATUS(status) == 2 ? 2 : 1;
}

}  // namespace symx
