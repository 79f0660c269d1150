#include "symx/runtime/plugin_probe.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>
#include <vector>

#include "symx/common/paths.h"
#include "symx/runtime/plugin_checks.h"

extern char** environ;

namespace symx {
namespace {

constexpr double kDefaultTimeoutS = 10.0;
constexpr int kChildPluginFd = 3;  // must match tools/plugin_probe.cc
constexpr int kChildReportFd = 4;

double TimeoutSeconds() {
  if (const char* env = std::getenv("SYMX_PLUGIN_PROBE_TIMEOUT")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && *end == '\0' && v > 0 && v <= 3600) return v;
  }
  return kDefaultTimeoutS;
}

std::string SignalName(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

// the child's environment: ours, with sanitizers told to let fatal signals
// kill the probe (so the host sees the signal, not ASan's exit status)
std::vector<std::string> ChildEnvironment() {
  std::vector<std::string> env;
  std::string asan = "ASAN_OPTIONS=";
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    if (std::strncmp(*e, "ASAN_OPTIONS=", 13) == 0) {
      asan = std::string(*e) + ":";
    } else {
      env.emplace_back(*e);
    }
  }
  env.push_back(asan + "handle_segv=0:handle_sigbus=0:handle_abort=0:handle_sigfpe=0:handle_sigill=0");
  return env;
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string PluginProbePath() {
  const std::string exe = ExecutableDir();
  return (std::filesystem::path(exe.empty() ? "." : exe) / ".." / "libexec" / "symx" / "symx_plugin_probe")
      .lexically_normal()
      .string();
}

std::string ProbePlugin(int fd, const std::string& path, const std::string& name) {
  const std::string who = path + ": plugin '" + name + "': ";
  const std::string probe = PluginProbePath();
  if (::access(probe.c_str(), X_OK) != 0) {
    return who + "cannot check it: the plugin probe " + probe + " is missing (reinstall symx)";
  }
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return who + "cannot check it: pipe: " + std::strerror(errno);
  Fd read_end{pipe_fds[0]}, write_end{pipe_fds[1]};
  // copies above the child's target numbers, so the dup2s below cannot clobber each other
  Fd plugin_hi{::fcntl(fd, F_DUPFD_CLOEXEC, 10)}, report_hi{::fcntl(write_end.fd, F_DUPFD_CLOEXEC, 10)};
  if (plugin_hi.fd < 0 || report_hi.fd < 0) return who + "cannot check it: dup: " + std::strerror(errno);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, plugin_hi.fd, kChildPluginFd);
  posix_spawn_file_actions_adddup2(&actions, report_hi.fd, kChildReportFd);
  posix_spawn_file_actions_addclosefrom_np(&actions, kChildReportFd + 1);
  const std::string fd_arg = std::to_string(kChildPluginFd);
  std::vector<char*> argv = {const_cast<char*>(probe.c_str()), const_cast<char*>(fd_arg.c_str()),
                             const_cast<char*>(path.c_str()), const_cast<char*>(name.c_str()), nullptr};
  std::vector<std::string> env = ChildEnvironment();
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, probe.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  // every copy of the write end closes here, so that the report reads to EOF
  // as soon as the child exits (a copy left open made each probe wait out a
  // 100 ms poll)
  for (Fd* f : {&write_end, &report_hi, &plugin_hi}) {
    ::close(f->fd);
    f->fd = -1;
  }
  if (rc != 0) return who + "cannot check it: cannot start " + probe + ": " + std::strerror(rc);

  // read the report until EOF and reap the child, all before the deadline
  const double timeout = TimeoutSeconds();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  std::string report;
  bool eof = false;
  int status = 0;
  bool reaped = false;
  while (!reaped) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    if (!eof) {
      pollfd p{read_end.fd, POLLIN, 0};
      const int n = ::poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 100)));
      if (n > 0) {
        char buf[1024];
        const ssize_t got = ::read(read_end.fd, buf, sizeof(buf));
        if (got > 0 && report.size() < 4096) report.append(buf, static_cast<size_t>(got));
        if (got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN)) eof = true;
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    reaped = w == pid || (w < 0 && errno == ECHILD);
  }
  // the child may exit between a poll that found nothing and waitpid: what it
  // wrote is in the pipe, so read what is there (without blocking) before judging
  while (reaped && !eof && report.size() < 4096) {
    pollfd p{read_end.fd, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0) break;
    char buf[1024];
    const ssize_t got = ::read(read_end.fd, buf, sizeof(buf));
    if (got > 0) {
      report.append(buf, static_cast<size_t>(got));
    } else if (got == 0 || errno != EINTR) {
      eof = true;
    }
  }
  if (!reaped) {
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return who + "hung while loading (killed after " + Seconds(timeout) + " s)";
  }
  const std::string line = PluginText(report.substr(0, report.find('\n')).c_str());
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const std::string what = sig == SIGABRT ? "aborted" : "crashed";
    return who + what + " while loading (" + SignalName(sig) + ")" + (line.empty() ? "" : ": " + line);
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0 && line == "ok") return "";
  if (code == 1 && !line.empty()) return line;  // the probe's own verdict, already "PATH: ..."
  return who + "exited with status " + std::to_string(code) + " while loading" + (line.empty() ? "" : ": " + line);
}

}  // namespace symx
