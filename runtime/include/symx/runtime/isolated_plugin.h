// One symmetry plugin instance run in a child process (symx_plugin_server),
// so that a plugin that segfaults, aborts, exits or hangs inside a call becomes
// a PluginError naming the plugin, the call and the signal, and the host lives:
//   plugin 'reflect_y': crashed in transform_action (SIGSEGV)
//   plugin 'reflect_y': hung in transform_obs (killed after 30 s)
// Data travels through shared memory (a memfd both sides map), control through
// a socket pair, one small message per call. The child is started with
// posix_spawn (never fork(): the host runs LibTorch and worker threads) and
// gets only descriptors 0-2, the socket, the memfd and (optionally) the library.
// docs/isolation.md describes the design and its cost.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "symx/runtime/plugin_loader.h"  // PluginError

namespace symx {

struct IsolatedPluginOptions {
  // A call (or create) that takes longer kills the child. Loading the library
  // gets at least 10 s.
  double timeout_s = 30.0;
  // When >= 0: an open descriptor of the library file, already checked by the
  // host; the child loads exactly that file (library_path then only names it).
  int library_fd = -1;
  // The server executable; empty: <dir of the running executable>/../libexec/symx/symx_plugin_server.
  std::string server_path;
};

// The server executable's default place (see IsolatedPluginOptions::server_path).
std::string DefaultPluginServerPath();

// One instance in one child process. Calls are serialised by a mutex, but the
// class is meant for one thread: give each worker its own.
class IsolatedPlugin {
 public:
  // Spawns the server for the library file (which the host has already
  // checked), creates the instance there with these parameters and
  // dimensions. Throws PluginError: with the plugin's own message if create()
  // refuses (as SymmetryTransform words it), or naming the crash, hang or
  // load failure.
  static std::unique_ptr<IsolatedPlugin> Start(
      const std::string& name, const std::string& library_path,
      const std::vector<std::pair<std::string, std::string>>& params, int obs_dim, int act_dim,
      const IsolatedPluginOptions& options = {});
  ~IsolatedPlugin();  // destroys the instance, ends and reaps the child
  IsolatedPlugin(const IsolatedPlugin&) = delete;
  IsolatedPlugin& operator=(const IsolatedPlugin&) = delete;

  // As SymmetryTransform's: rows x obs_dim / act_dim, row-major. Throw
  // PluginError for a plugin error, NaN/Inf output, a crash or a hang; after a
  // crash or hang every later call throws the same message at once.
  void TransformObs(const float* obs, float* out, int64_t rows);
  void TransformObsWith(const float* reference, const float* obs, float* out, int64_t rows);
  void TransformAction(const float* obs, const float* action, float* out, int64_t rows);

  // Changes the call timeout from now on (IsolatedPluginOptions::timeout_s).
  void set_timeout(double seconds) {
    std::lock_guard<std::mutex> lock(mutex_);
    timeout_s_ = seconds;
  }

  bool state_dependent() const { return state_dependent_; }  // from the descriptor, read in the child
  uint32_t flags() const { return flags_; }
  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }  // the child, or -1 once it has been reaped

 private:
  IsolatedPlugin() = default;
  struct Slot {  // one array of a call in the shared memory
    const float* data;
    size_t floats;
  };
  void Spawn(const IsolatedPluginOptions& options);
  void Create(const std::vector<std::pair<std::string, std::string>>& params);
  // Copies the inputs in, runs op, copies the result out; throws as above.
  void Call(uint32_t op, const char* call, Slot in0, Slot in1, float* out, size_t out_floats,
            int64_t rows, int out_dim);
  void EnsureSize(size_t bytes);
  // Sends req and waits up to timeout_s for the reply; on a dead or hung child records and throws.
  void Exchange(const void* req, size_t req_size, const char* call, double timeout_s, void* reply);
  // hung_after_s >= 0: the call passed that deadline; otherwise the child died by itself.
  [[noreturn]] void Die(const char* call, double hung_after_s);
  void Reap(double grace_s);  // waits for the child, killing it after grace_s

  std::string name_, path_;
  int obs_dim_ = 0, act_dim_ = 0;
  double timeout_s_ = 30.0;
  uint32_t flags_ = 0;
  bool state_dependent_ = false;
  pid_t pid_ = -1;
  int wait_status_ = 0;  // of the reaped child
  bool reaped_status_known_ = false;
  bool created_ = false;  // the child holds an instance (so its exit status is destroy()'s)
  int socket_ = -1, shm_fd_ = -1;
  void* shm_ = nullptr;
  size_t shm_size_ = 0;
  std::string dead_;  // once the child died: the message every call repeats
  std::mutex mutex_;
};

}  // namespace symx
