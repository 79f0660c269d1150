#include "symx/common/share_script.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "symx/common/paths.h"
#include "symx/common/text_util.h"

extern char** environ;

namespace symx {
namespace fs = std::filesystem;

namespace {

// the last non-empty line of a text
std::string LastLine(const std::string& text) {
  std::size_t end = text.find_last_not_of("\r\n \t");
  if (end == std::string::npos) return "";
  const std::size_t begin = text.find_last_of('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

}  // namespace

std::string ShareScriptPath(const std::string& name) {
  const std::string exe = ExecutableDir();
  if (exe.empty()) return "";
  const fs::path script = fs::path(exe) / ".." / "share" / "symx" / name;
  return fs::is_regular_file(script) ? script.lexically_normal().string() : "";
}

PythonExit RunPython(const std::vector<std::string>& python_args) {
  PythonExit run;
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python};
  args.insert(args.end(), python_args.begin(), python_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // the script's stderr comes back through a pipe: its last line is the reason for a failure
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    run.error = std::string("cannot start python3: ") + std::strerror(errno);
    return run;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  pid_t pid;
  std::fflush(stdout);  // the child writes to the same stdout
  const int spawned = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (spawned != 0) {
    ::close(pipe_fds[0]);
    run.error = "cannot start " + python + ": " + std::strerror(spawned);
    return run;
  }
  run.started = true;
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
  if (waited == pid && WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  if (waited == pid && WIFSIGNALED(status)) run.signal = WTERMSIG(status);
  run.last_line = OneLine(LastLine(errors));
  return run;
}

bool RunPythonScript(const std::string& script, const std::vector<std::string>& script_args, std::string* error) {
  std::vector<std::string> args = {script};
  args.insert(args.end(), script_args.begin(), script_args.end());
  const PythonExit run = RunPython(args);
  if (run.ok()) return true;
  if (!run.started) {
    *error = run.error;
  } else if (!run.last_line.empty()) {
    *error = run.last_line;
  } else if (run.signal != 0) {
    *error = script + " was killed by signal " + std::to_string(run.signal);
  } else {
    *error = script + " failed with no message";
  }
  return false;
}

}  // namespace symx
