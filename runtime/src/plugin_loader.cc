#include "symx/runtime/plugin_loader.h"

#include <sys/stat.h>
#include <unistd.h>

#include <boost/dll/shared_library.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "symx/runtime/elf_check.h"
#include "symx/runtime/isolated_plugin.h"
#include "symx/common/paths.h"
#include "symx/runtime/plugin_checks.h"
#include "symx/runtime/plugin_probe.h"
#include "symx/runtime/secure_file.h"
#include "symx/common/text_util.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

constexpr size_t kErrorSize = 512;

// The library is loaded as /proc/self/fd/N, and the dynamic loader reuses a
// loaded library whose name matches. So a descriptor once loaded is never
// closed (its number is never reused for another file); one per distinct file,
// which also tells which files already passed the probe in this process.
class LoadedFiles {
 public:
  static LoadedFiles& Get() {
    static LoadedFiles* files = new LoadedFiles();  // never destroyed: its fds stay open
    return *files;
  }
  // the fd kept for the file behind fd, or -1
  int Find(int fd) {
    struct stat st;
    if (::fstat(fd, &st) != 0) return -1;
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = kept_.find({st.st_dev, st.st_ino});
    return it == kept_.end() ? -1 : it->second;
  }
  // keeps fd (or closes it if its file is already kept); returns the kept one
  int Keep(int fd) {
    struct stat st;
    if (::fstat(fd, &st) != 0) return fd;
    std::lock_guard<std::mutex> lock(mutex_);
    auto [it, inserted] = kept_.emplace(std::make_pair(st.st_dev, st.st_ino), fd);
    if (!inserted) ::close(fd);
    return it->second;
  }

 private:
  std::mutex mutex_;
  std::map<std::pair<dev_t, ino_t>, int> kept_;
};

// A plugin's error buffer after a call: always terminated, always one line.
std::string PluginMessage(char (&error)[kErrorSize]) {
  error[kErrorSize - 1] = '\0';
  return PluginText(error, kErrorSize);
}

}  // namespace

std::vector<std::string> PluginSearchPath(const std::vector<std::string>& config_dirs) {
  std::vector<std::string> out(config_dirs.begin(), config_dirs.end());
  if (const char* env = std::getenv("SYMX_PLUGIN_PATH")) {
    std::stringstream in(env);
    std::string dir;
    while (std::getline(in, dir, ':')) {
      if (!dir.empty()) out.push_back(dir);
    }
  }
  const std::string exe = ExecutableDir();
  if (!exe.empty()) out.push_back((fs::path(exe) / ".." / "lib" / "symx" / "plugins").lexically_normal().string());
  return out;
}

std::string PluginFileName(const std::string& library) { return "libsymx_" + library + ".so"; }

namespace {

// Whether path names a regular file (after symlinks). A path that exists but
// cannot be resolved (a symlink loop, a folder we cannot search) is an error
// saying why, not a filesystem_error from deep inside std::filesystem.
bool IsPluginFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory) {
    throw PluginError(path + ": cannot resolve the plugin file: " + ec.message());
  }
  return !ec && fs::is_regular_file(st);
}

}  // namespace

std::shared_ptr<PluginLibrary> PluginLibrary::Open(const std::string& library,
                                                   const std::vector<std::string>& search_path) {
  // 1. find the file
  std::string path;
  std::string expected_name = library;
  if (library.find('/') != std::string::npos) {
    fs::path p(library);
    if (p.is_relative() && !search_path.empty()) p = fs::path(search_path.front()) / p;
    path = p.lexically_normal().string();
    if (!IsPluginFile(path)) throw PluginError(path + ": plugin library not found");
    // libsymx_NAME.so names the plugin NAME; any other file name is taken as is
    std::string stem = p.filename().string();
    if (stem.rfind("libsymx_", 0) == 0) stem = stem.substr(8);
    expected_name = stem.substr(0, stem.find('.'));
  } else {
    std::string searched;
    for (const std::string& dir : search_path) {
      const std::string candidate = (fs::path(dir) / PluginFileName(library)).string();
      if (IsPluginFile(candidate)) {
        path = candidate;
        break;
      }
      searched += (searched.empty() ? "" : ", ") + candidate;
    }
    if (path.empty()) {
      throw PluginError("plugin library '" + library + "' not found; searched: " + searched +
                        " (add its folder to plugin_path or SYMX_PLUGIN_PATH)");
    }
  }
  // 2. open it once and refuse it if anybody but root or us could have replaced it
  TrustedFile file = OpenTrustedFile(path, "plugin file");
  if (file.fd < 0) throw PluginError(file.error);
  struct FdCloser {
    int fd;
    ~FdCloser() {
      if (fd >= 0) ::close(fd);
    }
  } owned{file.fd};
  path = file.real_path;
  // 3. a sound ELF shared library, checked on the opened file's bytes
  const ElfReport elf = CheckElfFile(file.fd, SYMX_PLUGIN_ENTRY);
  if (!elf.is_elf) throw PluginError(path + ": not a shared library (no ELF header)");
  if (!elf.ok) throw PluginError(path + ": not a valid shared library (" + elf.problem + ")");
  // 4. the entry point, a function
  if (elf.entry == EntrySymbol::kMissing) {
    throw PluginError(path + ": entry symbol '" SYMX_PLUGIN_ENTRY
                      "' not found (export the plugin with SYMX_PLUGIN(Class))");
  }
  if (elf.entry == EntrySymbol::kData) {
    throw PluginError(path + ": entry symbol '" SYMX_PLUGIN_ENTRY
                      "' is data, not a function (a Boost.DLL alias from an older SDK): rebuild the plugin "
                      "against this SDK");
  }
  // 5. load it in a short-lived child first: a crash there is a message here
  // (once per file and process: a file loaded before has passed already)
  if (LoadedFiles::Get().Find(file.fd) < 0) {
    const std::string probe = ProbePlugin(file.fd, path, expected_name);
    if (!probe.empty()) throw PluginError(probe);
  }
  // 6. now load exactly that file
  const int fd = LoadedFiles::Get().Keep(file.fd);
  owned.fd = -1;
  std::shared_ptr<PluginLibrary> out(new PluginLibrary());
  out->path_ = path;
  out->fd_ = fd;
  // Boost.DLL loads the checked descriptor itself, not the path (no race)
  try {
    out->library_ = std::make_unique<boost::dll::shared_library>(
        "/proc/self/fd/" + std::to_string(fd), boost::dll::load_mode::rtld_local | boost::dll::load_mode::rtld_now);
  } catch (const std::exception& e) {
    throw PluginError(path + ": cannot load shared library: " + PluginText(e.what()));
  }
  if (!out->library_->has(SYMX_PLUGIN_ENTRY)) {
    throw PluginError(path + ": entry symbol '" SYMX_PLUGIN_ENTRY
                      "' not found (export the plugin with SYMX_PLUGIN(Class))");
  }
  symx_plugin_entry_fn entry = &out->library_->get<const symx_plugin*()>(SYMX_PLUGIN_ENTRY);
  const symx_plugin* d = entry();
  // 7. ABI version, struct size, name, function pointers (the probe said the same)
  const std::string problem = CheckDescriptor(d, expected_name, path);
  if (!problem.empty()) throw PluginError(problem);
  out->descriptor_ = d;
  return out;
}

PluginLibrary::~PluginLibrary() = default;


std::vector<std::string> PluginLibrary::param_names() const {
  std::vector<std::string> out;
  for (const char* const* p = descriptor_->param_names; p != nullptr && *p != nullptr; ++p) {
    out.emplace_back(*p);
  }
  return out;
}

SymmetryTransform::SymmetryTransform(std::string name, std::shared_ptr<PluginLibrary> library,
                                     const std::vector<std::pair<std::string, std::string>>& params,
                                     int obs_dim, int act_dim, const TransformOptions& options)
    : name_(std::move(name)), library_(std::move(library)), obs_dim_(obs_dim), act_dim_(act_dim) {
  const symx_plugin& d = library_->descriptor();
  const std::string who = "plugin '" + name_ + "' (" + library_->path() + ")";
  // 6. every parameter is one the plugin declares
  const std::vector<std::string> declared = library_->param_names();
  for (const auto& [key, value] : params) {
    bool known = false;
    for (const auto& p : declared) known = known || p == key;
    if (!known) {
      throw PluginError(who + ": unknown parameter '" + key + "' (accepted: " +
                        (declared.empty() ? std::string("none") : JoinNames(declared)) + ")");
    }
  }
  // 7. dimensions
  if ((d.obs_dim != 0 && d.obs_dim != obs_dim) || (d.act_dim != 0 && d.act_dim != act_dim)) {
    throw PluginError(who + ": plugin needs obs_dim " + std::to_string(d.obs_dim) + ", act_dim " +
                      std::to_string(d.act_dim) + "; the environment has " +
                      std::to_string(obs_dim) + ", " + std::to_string(act_dim));
  }
  if (options.isolate) {
    IsolatedPluginOptions isolated;
    isolated.timeout_s = options.isolate_timeout_s;
    isolated.library_fd = library_->fd();
    isolated_ = IsolatedPlugin::Start(name_, library_->path(), params, obs_dim, act_dim, isolated);
    return;
  }
  std::vector<symx_param> c_params;
  for (const auto& [key, value] : params) c_params.push_back({key.c_str(), value.c_str()});
  char error[kErrorSize] = "";
  if (d.create(c_params.data(), static_cast<int32_t>(c_params.size()), obs_dim, act_dim, &instance_,
               error, sizeof(error)) != SYMX_OK) {
    throw PluginError(who + ": rejected its parameters: " + PluginMessage(error));
  }
  if (instance_ == nullptr) throw PluginError(who + ": create() returned no instance");
}

SymmetryTransform::~SymmetryTransform() {
  if (instance_ != nullptr) library_->descriptor().destroy(instance_);
}

void SymmetryTransform::CheckFinite(const float* out, int64_t rows, int dim, const char* what) const {
  for (int64_t i = 0; i < rows * dim; ++i) {
    if (!std::isfinite(out[i])) {
      throw PluginError("plugin '" + name_ + "': " + what + " produced NaN or Inf at row " +
                        std::to_string(i / dim) + ", index " + std::to_string(i % dim));
    }
  }
}

void SymmetryTransform::TransformObs(const float* obs, float* out, int64_t rows) const {
  if (isolated_) return isolated_->TransformObs(obs, out, rows);
  char error[kErrorSize] = "";
  if (library_->descriptor().transform_obs(instance_, obs, out, rows, obs_dim_, error,
                                           sizeof(error)) != SYMX_OK) {
    throw PluginError("plugin '" + name_ + "': transform_obs failed: " + PluginMessage(error));
  }
  CheckFinite(out, rows, obs_dim_, "transform_obs");
}

void SymmetryTransform::TransformObsWith(const float* reference, const float* obs, float* out,
                                         int64_t rows) const {
  const auto with = library_->descriptor().transform_obs_with;
  if (isolated_ && with != nullptr) return isolated_->TransformObsWith(reference, obs, out, rows);
  if (with == nullptr) return TransformObs(obs, out, rows);
  char error[kErrorSize] = "";
  if (with(instance_, reference, obs, out, rows, obs_dim_, error, sizeof(error)) != SYMX_OK) {
    throw PluginError("plugin '" + name_ + "': transform_obs_with failed: " + PluginMessage(error));
  }
  CheckFinite(out, rows, obs_dim_, "transform_obs_with");
}

void SymmetryTransform::TransformAction(const float* obs, const float* action, float* out,
                                        int64_t rows) const {
  if (isolated_) return isolated_->TransformAction(obs, action, out, rows);
  char error[kErrorSize] = "";
  if (library_->descriptor().transform_action(instance_, obs, action, out, rows, obs_dim_, act_dim_,
                                              error, sizeof(error)) != SYMX_OK) {
    throw PluginError("plugin '" + name_ + "': transform_action failed: " + PluginMessage(error));
  }
  CheckFinite(out, rows, act_dim_, "transform_action");
}

}  // namespace symx
