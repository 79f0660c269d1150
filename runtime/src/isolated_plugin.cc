#include "symx/runtime/isolated_plugin.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "isolation_protocol.h"
#include "symx/common/paths.h"

extern char** environ;

namespace symx {
namespace {

namespace wire = isolation;
using Clock = std::chrono::steady_clock;

constexpr size_t kInitialShm = 64 * 1024;
constexpr size_t kAlign = 64;
constexpr double kExitGraceS = 5.0;  // for the child to finish after EOF or a crash
// Loading gets at least this long whatever the call timeout, so that a short
// timeout does not mistake a slow start (a loaded machine, ASan) for a hang.
constexpr double kMinLoadTimeoutS = 10.0;

size_t AlignUp(size_t n, size_t a) { return (n + a - 1) / a * a; }

std::string Errno(int e) { return std::strerror(e); }

// A plugin message on one line: control characters become spaces.
std::string Clean(const char* text) {
  std::string out(text);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  }
  return out;
}

std::string SignalName(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev != nullptr ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

// bytes of rows x dim floats, or throws on overflow
size_t ArrayBytes(int64_t rows, int dim, const std::string& name) {
  size_t floats = 0;
  if (rows < 0 || __builtin_mul_overflow(static_cast<uint64_t>(rows), static_cast<uint64_t>(dim), &floats) ||
      floats > (SIZE_MAX >> 3)) {
    throw PluginError("plugin '" + name + "': bad row count " + std::to_string(rows));
  }
  return floats * sizeof(float);
}

}  // namespace

std::string DefaultPluginServerPath() {
  const std::string exe = ExecutableDir();
  return (std::filesystem::path(exe.empty() ? "." : exe) / ".." / "libexec" / "symx" /
          "symx_plugin_server")
      .lexically_normal()
      .string();
}

std::unique_ptr<IsolatedPlugin> IsolatedPlugin::Start(
    const std::string& name, const std::string& library_path,
    const std::vector<std::pair<std::string, std::string>>& params, int obs_dim, int act_dim,
    const IsolatedPluginOptions& options) {
  std::unique_ptr<IsolatedPlugin> p(new IsolatedPlugin());
  p->name_ = name;
  p->path_ = library_path;
  p->obs_dim_ = obs_dim;
  p->act_dim_ = act_dim;
  p->timeout_s_ = options.timeout_s;
  p->Spawn(options);  // on a throw the destructor below cleans up what was made
  p->Create(params);
  return p;
}

void IsolatedPlugin::Spawn(const IsolatedPluginOptions& options) {
  const std::string who = "plugin '" + name_ + "' (" + path_ + ")";
  shm_fd_ = memfd_create("symx-plugin", MFD_CLOEXEC | MFD_ALLOW_SEALING);
  if (shm_fd_ < 0) throw PluginError(who + ": cannot create shared memory: " + Errno(errno));
  EnsureSize(kInitialShm);
  // the child may grow it but never shrink it under the host's mapping (SIGBUS)
  if (fcntl(shm_fd_, F_ADD_SEALS, F_SEAL_SHRINK) != 0) {
    throw PluginError(who + ": cannot seal shared memory: " + Errno(errno));
  }
  int sv[2];
  if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) {
    throw PluginError(who + ": cannot create a socket pair: " + Errno(errno));
  }
  socket_ = sv[0];
  // Copies at >= 10 (close-on-exec here), so that the dup2s onto 3, 4, 5 in the
  // child cannot overwrite a source that happens to sit there.
  int src[3] = {fcntl(sv[1], F_DUPFD_CLOEXEC, 10), fcntl(shm_fd_, F_DUPFD_CLOEXEC, 10),
                options.library_fd >= 0 ? fcntl(options.library_fd, F_DUPFD_CLOEXEC, 10) : -1};
  ::close(sv[1]);
  const auto close_sources = [&] {
    for (int fd : src) {
      if (fd >= 0) ::close(fd);
    }
  };
  if (src[0] < 0 || src[1] < 0 || (options.library_fd >= 0 && src[2] < 0)) {
    const int e = errno;
    close_sources();
    throw PluginError(who + ": cannot pass descriptors to the plugin server: " + Errno(e));
  }
  const std::string server = options.server_path.empty() ? DefaultPluginServerPath() : options.server_path;
  std::vector<std::string> args = {server};
  if (options.library_fd >= 0) {
    args.insert(args.end(), {"--library-fd", std::to_string(wire::kLibraryFd), "--path", path_});
  } else {
    args.insert(args.end(), {"--library", path_});
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&fa);
  posix_spawnattr_init(&attr);
  posix_spawn_file_actions_adddup2(&fa, src[0], wire::kSocketFd);
  posix_spawn_file_actions_adddup2(&fa, src[1], wire::kShmFd);
  if (src[2] >= 0) posix_spawn_file_actions_adddup2(&fa, src[2], wire::kLibraryFd);
  // nothing else crosses, even descriptors some library opened without O_CLOEXEC
  // (the server closes them too, for a libc without addclosefrom)
#if defined(__GLIBC__) && __GLIBC_PREREQ(2, 34)
  posix_spawn_file_actions_addclosefrom_np(&fa, src[2] >= 0 ? wire::kLibraryFd + 1 : wire::kLibraryFd);
#endif
  // a clean signal state: the host's worker threads may block or ignore signals
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGPIPE, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGCHLD, SIGTERM, SIGHUP}) {
    sigaddset(&defaults, sig);
  }
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const int rc = posix_spawn(&pid_, server.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close_sources();
  if (rc != 0) {
    pid_ = -1;
    throw PluginError("plugin '" + name_ + "': cannot start the plugin server " + server + ": " +
                      Errno(rc));
  }
  wire::Reply hello;
  Exchange(nullptr, 0, "loading", std::max(timeout_s_, kMinLoadTimeoutS), &hello);
  if (hello.status != wire::kOk) throw PluginError(who + ": " + Clean(hello.message));
  flags_ = hello.flags;
  state_dependent_ = hello.state_dependent != 0;
}

void IsolatedPlugin::Create(const std::vector<std::pair<std::string, std::string>>& params) {
  const std::string who = "plugin '" + name_ + "' (" + path_ + ")";
  std::string blob;
  for (const auto& [key, value] : params) {
    blob.append(key).push_back('\0');
    blob.append(value).push_back('\0');
  }
  std::lock_guard<std::mutex> lock(mutex_);
  EnsureSize(blob.size());
  std::memcpy(shm_, blob.data(), blob.size());
  wire::Request req{};
  req.op = wire::kCreate;
  req.n_params = static_cast<uint32_t>(params.size());
  req.obs_dim = obs_dim_;
  req.act_dim = act_dim_;
  req.shm_size = shm_size_;
  wire::Reply r;
  Exchange(&req, sizeof(req), "create", timeout_s_, &r);
  switch (r.status) {
    case wire::kOk:
      created_ = true;
      return;
    case wire::kError:
      throw PluginError(who + ": rejected its parameters: " + Clean(r.message));
    case wire::kNoInstance:
      throw PluginError(who + ": create() returned no instance");
    default:
      throw PluginError(who + ": " + Clean(r.message));
  }
}

IsolatedPlugin::~IsolatedPlugin() {
  // EOF tells the child to destroy the instance and exit
  if (socket_ >= 0) ::close(socket_);
  if (pid_ > 0) {
    Reap(kExitGraceS);
    if (created_ && dead_.empty() && reaped_status_known_ &&
        (WIFSIGNALED(wait_status_) || (WIFEXITED(wait_status_) && WEXITSTATUS(wait_status_) != 0))) {
      // a destructor cannot throw; one line, as a crash in destroy() would otherwise say nothing
      const std::string how = WIFSIGNALED(wait_status_)
                                  ? "crashed in destroy (" + SignalName(WTERMSIG(wait_status_)) + ")"
                                  : "exited with status " + std::to_string(WEXITSTATUS(wait_status_)) +
                                        " in destroy";
      std::fprintf(stderr, "symx: plugin '%s': %s\n", name_.c_str(), how.c_str());
    }
  }
  if (shm_ != nullptr) munmap(shm_, shm_size_);
  if (shm_fd_ >= 0) ::close(shm_fd_);
}

void IsolatedPlugin::EnsureSize(size_t bytes) {
  if (bytes <= shm_size_ && shm_ != nullptr) return;
  size_t size = std::max({bytes, shm_size_ * 2, kInitialShm});
  size = AlignUp(size, 4096);
  if (ftruncate(shm_fd_, static_cast<off_t>(size)) != 0) {
    throw PluginError("plugin '" + name_ + "': cannot grow shared memory to " +
                      std::to_string(size) + " bytes: " + Errno(errno));
  }
  void* map = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, shm_fd_, 0);
  if (map == MAP_FAILED) {
    throw PluginError("plugin '" + name_ + "': cannot map " + std::to_string(size) +
                      " bytes of shared memory: " + Errno(errno));
  }
  if (shm_ != nullptr) munmap(shm_, shm_size_);
  shm_ = map;
  shm_size_ = size;
}

void IsolatedPlugin::Exchange(const void* req, size_t req_size, const char* call, double timeout_s,
                              void* reply) {
  if (req != nullptr) {
    ssize_t n;
    do {
      n = ::send(socket_, req, req_size, MSG_NOSIGNAL);  // a dead child: EPIPE, no SIGPIPE
    } while (n < 0 && errno == EINTR);
    if (n != static_cast<ssize_t>(req_size)) Die(call, -1);
  }
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) Die(call, timeout_s);
    pollfd pfd{socket_, POLLIN, 0};
    const int rc = ::poll(&pfd, 1, static_cast<int>(std::min<int64_t>(left + 1, 1 << 30)));
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) Die(call, -1);
    if (rc == 0) continue;  // the deadline check above decides
    break;
  }
  auto* r = static_cast<wire::Reply*>(reply);
  ssize_t n;
  do {
    n = ::recv(socket_, r, sizeof(wire::Reply), 0);
  } while (n < 0 && errno == EINTR);
  if (n < static_cast<ssize_t>(wire::kReplyHeader)) Die(call, -1);  // EOF: the child is gone
  const size_t text = static_cast<size_t>(n) - wire::kReplyHeader;
  r->message[std::min(text, wire::kErrorSize - 1)] = '\0';
}

void IsolatedPlugin::Die(const char* call, double hung_after_s) {
  const std::string where = std::strcmp(call, "loading") == 0 ? "while loading" : std::string("in ") + call;
  ::close(socket_);
  socket_ = -1;
  if (hung_after_s >= 0) {
    ::kill(pid_, SIGKILL);
    Reap(kExitGraceS);
    dead_ = "plugin '" + name_ + "': hung " + where + " (killed after " + Seconds(hung_after_s) + " s)";
  } else {
    Reap(kExitGraceS);
    if (!reaped_status_known_) {
      dead_ = "plugin '" + name_ + "': died " + where;
    } else if (WIFSIGNALED(wait_status_)) {
      dead_ = "plugin '" + name_ + "': crashed " + where + " (" + SignalName(WTERMSIG(wait_status_)) + ")";
    } else {
      dead_ = "plugin '" + name_ + "': exited with status " + std::to_string(WEXITSTATUS(wait_status_)) +
              " " + where;
    }
  }
  throw PluginError(dead_);
}

void IsolatedPlugin::Reap(double grace_s) {
  if (pid_ <= 0) return;
  const auto deadline = Clock::now() + std::chrono::duration<double>(grace_s);
  auto nap = std::chrono::microseconds(50);
  int status = 0;
  for (;;) {
    pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      wait_status_ = status;
      reaped_status_known_ = true;
      break;
    }
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;  // ECHILD: someone else reaped it (SIGCHLD ignored); status unknown
    if (Clock::now() >= deadline) {
      ::kill(pid_, SIGKILL);
      while ((r = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
      }
      if (r == pid_) {
        wait_status_ = status;
        reaped_status_known_ = true;
      }
      break;
    }
    std::this_thread::sleep_for(nap);
    nap = std::min(nap * 2, std::chrono::microseconds(20000));
  }
  pid_ = -1;
}

void IsolatedPlugin::Call(uint32_t op, const char* call, Slot in0, Slot in1, float* out,
                          size_t out_floats, int64_t rows, int out_dim) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!dead_.empty()) throw PluginError(dead_);
  const size_t b0 = in0.floats * sizeof(float), b1 = in1.floats * sizeof(float);
  const size_t off1 = AlignUp(b0, kAlign), off_out = off1 + AlignUp(b1, kAlign);
  EnsureSize(off_out + out_floats * sizeof(float));
  char* base = static_cast<char*>(shm_);
  if (b0 != 0) std::memcpy(base, in0.data, b0);
  if (b1 != 0) std::memcpy(base + off1, in1.data, b1);
  wire::Request req{};
  req.op = op;
  req.obs_dim = obs_dim_;
  req.act_dim = act_dim_;
  req.rows = rows;
  req.shm_size = shm_size_;
  req.in0 = 0;
  req.in1 = off1;
  req.out = off_out;
  wire::Reply r;
  Exchange(&req, sizeof(req), call, timeout_s_, &r);
  if (r.status == wire::kError) {
    throw PluginError("plugin '" + name_ + "': " + call + " failed: " + Clean(r.message));
  }
  if (r.status != wire::kOk) throw PluginError("plugin '" + name_ + "': " + call + ": " + Clean(r.message));
  const float* result = reinterpret_cast<const float*>(base + off_out);
  if (out_floats != 0) std::memcpy(out, result, out_floats * sizeof(float));
  for (size_t i = 0; i < out_floats; ++i) {
    if (!std::isfinite(out[i])) {
      throw PluginError("plugin '" + name_ + "': " + call + " produced NaN or Inf at row " +
                        std::to_string(i / out_dim) + ", index " + std::to_string(i % out_dim));
    }
  }
}

void IsolatedPlugin::TransformObs(const float* obs, float* out, int64_t rows) {
  const size_t n = ArrayBytes(rows, obs_dim_, name_) / sizeof(float);
  Call(wire::kTransformObs, "transform_obs", {obs, n}, {nullptr, 0}, out, n, rows, obs_dim_);
}

void IsolatedPlugin::TransformObsWith(const float* reference, const float* obs, float* out,
                                      int64_t rows) {
  if (!state_dependent_) return TransformObs(obs, out, rows);  // as SymmetryTransform does
  const size_t n = ArrayBytes(rows, obs_dim_, name_) / sizeof(float);
  Call(wire::kTransformObsWith, "transform_obs_with", {reference, n}, {obs, n}, out, n, rows, obs_dim_);
}

void IsolatedPlugin::TransformAction(const float* obs, const float* action, float* out, int64_t rows) {
  const size_t n_obs = ArrayBytes(rows, obs_dim_, name_) / sizeof(float);
  const size_t n_act = ArrayBytes(rows, act_dim_, name_) / sizeof(float);
  Call(wire::kTransformAction, "transform_action", {obs, n_obs}, {action, n_act}, out, n_act, rows,
       act_dim_);
}

}  // namespace symx
