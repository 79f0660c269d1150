// symx_plugin_probe FD PATH NAME: loads the plugin file open on descriptor FD
// (already checked by the host), calls its entry point, checks the
// descriptor, and writes one line to descriptor 4: "ok", or the reason it is
// unusable (exit 1). A crash, abort or hang here is seen by the host as this
// process's fate, so the host itself never meets it. No LibTorch, no threads.
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <typeinfo>

#include "symx/plugin_abi.h"
#include "symx/runtime/plugin_checks.h"

namespace {

constexpr int kReportFd = 4;

void Report(const std::string& line) {
  const std::string text = line + "\n";
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(kReportFd, text.data() + done, text.size() - done);
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

// a static initializer that throws ends here: say what it threw, then abort
[[noreturn]] void OnTerminate() {
  std::string what = "uncaught exception";
  if (std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& ex) {
      what += ": " + symx::PluginText(ex.what(), 512);
    } catch (...) {
    }
  }
  Report(what);
  std::abort();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    Report("usage: symx_plugin_probe FD PATH NAME");
    return 2;
  }
  std::set_terminate(OnTerminate);
  const std::string path = argv[2];
  const std::string handle_path = std::string("/proc/self/fd/") + argv[1];
  void* handle = ::dlopen(handle_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = ::dlerror();
    Report(path + ": cannot load shared library: " + symx::PluginText(err ? err : "unknown error"));
    ::_exit(1);
  }
  void* sym = ::dlsym(handle, SYMX_PLUGIN_ENTRY);
  if (sym == nullptr) {
    Report(path + ": entry symbol '" SYMX_PLUGIN_ENTRY "' not found (export the plugin with SYMX_PLUGIN(Class))");
    ::_exit(1);
  }
  symx_plugin_entry_fn entry;
  std::memcpy(&entry, &sym, sizeof(entry));
  const symx_plugin* d = entry();
  const std::string problem = symx::CheckDescriptor(d, argv[3], path);
  if (!problem.empty()) {
    Report(problem);
    ::_exit(1);
  }
  // touch every string the host will read, so a wild pointer crashes here
  (void)symx::PluginText(d->description);
  for (const char* const* p = d->param_names; p != nullptr && *p != nullptr; ++p) (void)symx::PluginText(*p);
  Report("ok");
  ::_exit(0);  // no static destructors, no leak checks: the verdict is in
}
