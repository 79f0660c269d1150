#include "symx/runtime/plugin_loader.h"

#include <sys/stat.h>
#include <unistd.h>

#include <boost/dll/shared_library.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "symx/runtime/paths.h"
#include "symx/runtime/text_util.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

constexpr size_t kErrorSize = 512;

bool WritableByOthers(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && (st.st_mode & S_IWOTH) != 0;
}

// the first 4 bytes of an ELF file
bool LooksLikeSharedLibrary(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  unsigned char magic[4] = {0, 0, 0, 0};
  const size_t n = std::fread(magic, 1, 4, f);
  std::fclose(f);
  return n == 4 && magic[0] == 0x7f && magic[1] == 'E' && magic[2] == 'L' && magic[3] == 'F';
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

std::shared_ptr<PluginLibrary> PluginLibrary::Open(const std::string& library,
                                                   const std::vector<std::string>& search_path) {
  // 1. find the file
  std::string path;
  std::string expected_name = library;
  if (library.find('/') != std::string::npos) {
    fs::path p(library);
    if (p.is_relative() && !search_path.empty()) p = fs::path(search_path.front()) / p;
    path = p.lexically_normal().string();
    if (!fs::is_regular_file(path)) throw PluginError(path + ": plugin library not found");
    // libsymx_NAME.so names the plugin NAME; any other file name is taken as is
    std::string stem = p.filename().string();
    if (stem.rfind("libsymx_", 0) == 0) stem = stem.substr(8);
    expected_name = stem.substr(0, stem.find('.'));
  } else {
    std::string searched;
    for (const std::string& dir : search_path) {
      const std::string candidate = (fs::path(dir) / PluginFileName(library)).string();
      if (fs::is_regular_file(candidate)) {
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
  // 2. refuse files anybody could have replaced (checked on the real file, not a symlink to it)
  {
    std::error_code ec;
    const fs::path real = fs::canonical(path, ec);
    if (!ec) path = real.string();
  }
  const std::string dir = fs::path(path).parent_path().string();
  if (WritableByOthers(path)) {
    throw PluginError(path + ": refusing to load a plugin file writable by others (chmod o-w)");
  }
  if (WritableByOthers(dir.empty() ? "." : dir)) {
    throw PluginError(path + ": refusing to load a plugin from folder " + dir +
                      ", which is writable by others (chmod o-w)");
  }
  // 3. a shared library at all
  if (!LooksLikeSharedLibrary(path)) throw PluginError(path + ": not a shared library (no ELF header)");
  std::shared_ptr<PluginLibrary> out(new PluginLibrary());
  out->path_ = path;
  try {
    out->library_ = std::make_unique<boost::dll::shared_library>(
        path, boost::dll::load_mode::rtld_local | boost::dll::load_mode::rtld_now);
  } catch (const std::exception& e) {
    throw PluginError(path + ": cannot load shared library: " + std::string(e.what()));
  }
  // 4. the entry symbol
  if (!out->library_->has(SYMX_PLUGIN_ENTRY)) {
    throw PluginError(path + ": entry symbol '" SYMX_PLUGIN_ENTRY
                      "' not found (export the plugin with SYMX_PLUGIN(Class))");
  }
  symx_plugin_entry_fn entry = out->library_->get_alias<const symx_plugin*()>(SYMX_PLUGIN_ENTRY);
  const symx_plugin* d = entry();
  if (d == nullptr) throw PluginError(path + ": entry symbol '" SYMX_PLUGIN_ENTRY "' returned no descriptor");
  // 5. ABI version, then struct size, then name
  if (d->abi_version != SYMX_PLUGIN_ABI_VERSION) {
    throw PluginError(path + ": plugin ABI version " + std::to_string(d->abi_version) +
                      ", this runtime speaks version " + std::to_string(SYMX_PLUGIN_ABI_VERSION) +
                      " (rebuild the plugin against this SDK)");
  }
  if (d->struct_size != sizeof(symx_plugin)) {
    throw PluginError(path + ": plugin descriptor is " + std::to_string(d->struct_size) +
                      " bytes, expected " + std::to_string(sizeof(symx_plugin)) +
                      " (built against a mismatched plugin_abi.h)");
  }
  if (d->name == nullptr || expected_name != d->name) {
    throw PluginError(path + ": plugin calls itself '" + std::string(d->name ? d->name : "(null)") +
                      "', expected '" + expected_name + "'");
  }
  if (d->create == nullptr || d->destroy == nullptr || d->transform_obs == nullptr ||
      d->transform_action == nullptr) {
    throw PluginError(path + ": plugin descriptor has a null function pointer");
  }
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
                                     int obs_dim, int act_dim)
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
  std::vector<symx_param> c_params;
  for (const auto& [key, value] : params) c_params.push_back({key.c_str(), value.c_str()});
  char error[kErrorSize] = "";
  if (d.create(c_params.data(), static_cast<int32_t>(c_params.size()), obs_dim, act_dim, &instance_,
               error, sizeof(error)) != SYMX_OK) {
    throw PluginError(who + ": rejected its parameters: " + error);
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
  char error[kErrorSize] = "";
  if (library_->descriptor().transform_obs(instance_, obs, out, rows, obs_dim_, error,
                                           sizeof(error)) != SYMX_OK) {
    throw PluginError("plugin '" + name_ + "': transform_obs failed: " + error);
  }
  CheckFinite(out, rows, obs_dim_, "transform_obs");
}

void SymmetryTransform::TransformObsWith(const float* reference, const float* obs, float* out,
                                         int64_t rows) const {
  const auto with = library_->descriptor().transform_obs_with;
  if (with == nullptr) return TransformObs(obs, out, rows);
  char error[kErrorSize] = "";
  if (with(instance_, reference, obs, out, rows, obs_dim_, error, sizeof(error)) != SYMX_OK) {
    throw PluginError("plugin '" + name_ + "': transform_obs_with failed: " + error);
  }
  CheckFinite(out, rows, obs_dim_, "transform_obs_with");
}

void SymmetryTransform::TransformAction(const float* obs, const float* action, float* out,
                                        int64_t rows) const {
  char error[kErrorSize] = "";
  if (library_->descriptor().transform_action(instance_, obs, action, out, rows, obs_dim_, act_dim_,
                                              error, sizeof(error)) != SYMX_OK) {
    throw PluginError("plugin '" + name_ + "': transform_action failed: " + error);
  }
  CheckFinite(out, rows, act_dim_, "transform_action");
}

}  // namespace symx
