// Loading symmetry plugins (plugin_abi.h), and the checks the host makes, in
// order, each with its own message: file found (listing the searched paths),
// opened once and not replaceable by others (the descriptor and every folder
// up to /, see secure_file.h), a sound ELF shared library (elf_check.h), entry
// function exported, loads cleanly in a child probe (plugin_probe.h), ABI
// version, struct size, name, parameters declared, dimensions.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "symx/plugin_abi.h"

namespace boost::dll {
class shared_library;
}

namespace symx {

class IsolatedPlugin;

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The folders searched for `library: NAME` (file libsymx_NAME.so), in order:
// the given folders (config folder, its plugin_path), then $SYMX_PLUGIN_PATH
// (colon-separated), then <executable>/../lib/symx/plugins (the install and
// build trees share that layout).
std::vector<std::string> PluginSearchPath(const std::vector<std::string>& config_dirs);

// File name of library NAME: libsymx_NAME.so.
std::string PluginFileName(const std::string& library);

// One loaded plugin library. Shared by every instance made from it, so that
// the code stays mapped until the last instance is destroyed.
class PluginLibrary {
 public:
  // `library` is a bare name (searched for) or a path containing '/'
  // (absolute, or relative to the first search folder). Throws PluginError.
  static std::shared_ptr<PluginLibrary> Open(const std::string& library,
                                             const std::vector<std::string>& search_path);
  ~PluginLibrary();

  const symx_plugin& descriptor() const { return *descriptor_; }
  const std::string& path() const { return path_; }
  // the open, checked descriptor of the file (kept for the process's life):
  // an isolated instance's child loads exactly this file
  int fd() const { return fd_; }
  std::vector<std::string> param_names() const;

 private:
  PluginLibrary() = default;
  std::unique_ptr<boost::dll::shared_library> library_;  // unloaded with the last reference
  int fd_ = -1;
  const symx_plugin* descriptor_ = nullptr;
  std::string path_;
};

// How an instance runs: in the host process (fast), or isolated in a child
// process (YAML `isolate: true`), where a crash or hang inside the plugin is
// an error naming the plugin, the call and the signal (docs/isolation.md).
struct TransformOptions {
  bool isolate = false;
  double isolate_timeout_s = 30.0;  // per call, isolated instances only
};

// An instance of a plugin with its parameters: one symmetry transform.
// In-process instances are as reentrant as the plugin is; the runtime gives
// each job its own instances anyway. Isolated ones serialise their calls.
class SymmetryTransform {
 public:
  // params: (name, value text) pairs as from YAML. Throws PluginError for an
  // undeclared parameter, a dimension mismatch or a refused create().
  SymmetryTransform(std::string name, std::shared_ptr<PluginLibrary> library,
                    const std::vector<std::pair<std::string, std::string>>& params, int obs_dim,
                    int act_dim, const TransformOptions& options = {});
  ~SymmetryTransform();
  SymmetryTransform(const SymmetryTransform&) = delete;
  SymmetryTransform& operator=(const SymmetryTransform&) = delete;

  // rows x obs_dim -> rows x obs_dim. Throws PluginError if the plugin
  // reports an error or writes NaN/Inf.
  void TransformObs(const float* obs, float* out, int64_t rows) const;
  // The transform chosen for each reference row, applied to obs (for
  // state-independent plugins this is TransformObs(obs)).
  void TransformObsWith(const float* reference, const float* obs, float* out, int64_t rows) const;
  bool state_dependent() const { return library_->descriptor().transform_obs_with != nullptr; }
  // action chosen for T(obs) -> action for obs (rows x act_dim).
  void TransformAction(const float* obs, const float* action, float* out, int64_t rows) const;

  const std::string& name() const { return name_; }  // the YAML name of this instance
  const PluginLibrary& library() const { return *library_; }
  bool claims_involution() const { return library_->descriptor().flags & SYMX_PLUGIN_INVOLUTION; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  bool isolated() const { return isolated_ != nullptr; }

 private:
  void CheckFinite(const float* out, int64_t rows, int dim, const char* what) const;

  std::string name_;
  std::shared_ptr<PluginLibrary> library_;  // outlives instance_
  void* instance_ = nullptr;                  // in-process instance, or
  std::unique_ptr<IsolatedPlugin> isolated_;  // the instance in its child process
  int obs_dim_;
  int act_dim_;
};

}  // namespace symx
