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
  // installed: <prefix>/SYMX_PYTHON_INSTALL_DIR (lib/python3/dist-packages) -> <prefix>/bin
  fs::path prefix = here;
  bool installed = true;
  const fs::path install_dir = fs::path(SYMX_PYTHON_INSTALL_DIR).lexically_normal();
  for (auto part = install_dir.end(); part != install_dir.begin();) {
    --part;
    if (part->empty()) continue;
    if (prefix.filename() != *part) {
      installed = false;
      break;
    }
    prefix = prefix.parent_path();
  }
  if (installed) return (prefix / "bin").string();
  // the build tree: <build>/python -> <build>/bin
  return (here.parent_path() / "bin").string();
}

}  // namespace symx::python
