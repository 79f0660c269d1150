// Loading a plugin in a short-lived child first (the symx_plugin_probe
// executable), so that a library that crashes, aborts, throws or hangs while
// loading is a message naming it instead of the end of the host.
#pragma once

#include <string>

namespace symx {

// <dir of the running executable>/../libexec/symx/symx_plugin_probe (the
// build and install trees share that layout).
std::string PluginProbePath();

// Spawns the probe (posix_spawn, never fork: the host runs LibTorch and worker
// threads) with the open, checked plugin file `fd` as its descriptor 3, so
// it loads exactly that file. Returns "" when the probe loaded it cleanly,
// else one line starting with `path`, e.g.
//   PATH: plugin 'cut': crashed while loading (SIGSEGV)
// The probe is killed after $SYMX_PLUGIN_PROBE_TIMEOUT seconds (default 10).
std::string ProbePlugin(int fd, const std::string& path, const std::string& name);

}  // namespace symx
