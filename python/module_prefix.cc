#include <dlfcn.h>

#include <filesystem>

#include "py_common.h"

namespace symx::python {
namespace fs = std::filesystem;

std::string ModuleBinDir() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&ModuleBinDir), &info) == 0 || info.dli_fname == nullptr) return "";
  std::error_code ec;
  const fs::path here = fs::canonical(info.dli_fname, ec).parent_path();
  if (ec) return "";
  // the first tree above the module that holds the plugin probe: the build
  // tree (build/python) or an install prefix (<prefix>/lib/python3/dist-packages)
  for (fs::path root = here; !root.empty(); root = root.parent_path()) {
    if (fs::exists(root / "libexec" / "symx" / "symx_plugin_probe", ec)) return (root / "bin").string();
    if (root == root.parent_path()) break;
  }
  return "";
}

}  // namespace symx::python
