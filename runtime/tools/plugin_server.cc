// symx_plugin_server: runs one symmetry plugin instance for IsolatedPlugin
// (runtime/src/isolated_plugin.cc), so that a plugin that crashes takes only
// this process with it. Started by the host with posix_spawn; the descriptors,
// messages and shared memory are described in runtime/src/isolation_protocol.h.
//   symx_plugin_server --library PATH
//   symx_plugin_server --library-fd 5 --path PATH   (loads the open file; PATH names it)
// No LibTorch here, and nothing but libc and the plugin.
#include <dirent.h>
#include <dlfcn.h>
#include <link.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "isolation_protocol.h"
#include "symx/plugin_abi.h"

namespace {

namespace wire = symx::isolation;

// Keeps 0-2 and the descriptors of the protocol; closes anything else that slipped through.
void CloseOtherDescriptors(int keep_up_to) {
  if (close_range(static_cast<unsigned>(keep_up_to) + 1, ~0u, 0) == 0) return;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return;
  std::vector<int> fds;
  while (dirent* e = readdir(dir)) {
    const int fd = std::atoi(e->d_name);
    if (fd > keep_up_to && fd != dirfd(dir)) fds.push_back(fd);
  }
  closedir(dir);
  for (int fd : fds) close(fd);
}

class Server {
 public:
  // The hello: loads the library and reports the descriptor's flags or why not.
  bool Load(const std::string& file) {
    wire::Reply r{};
    std::string error = Open(file);
    if (!error.empty()) {
      r.status = wire::kServerError;
      std::snprintf(r.message, sizeof(r.message), "%s", error.c_str());
    } else {
      r.status = wire::kOk;
      r.flags = d_->flags;
      r.state_dependent = d_->transform_obs_with != nullptr;
    }
    return Send(r) && error.empty();
  }

  // Serves requests until the host closes the socket; then destroys the instance.
  int Run() {
    for (;;) {
      wire::Request req;
      ssize_t n;
      do {
        n = recv(wire::kSocketFd, &req, sizeof(req), 0);
      } while (n < 0 && errno == EINTR);
      if (n == 0) break;  // the host is done (or gone)
      if (n != static_cast<ssize_t>(sizeof(req))) return 2;
      wire::Reply r{};
      Handle(req, &r);
      r.message[sizeof(r.message) - 1] = '\0';  // a plugin may fill the buffer without a NUL
      if (!Send(r)) return 1;
    }
    if (instance_ != nullptr) d_->destroy(instance_);
    return 0;
  }

 private:
  std::string Open(const std::string& file) {
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* e = dlerror();
      return std::string("cannot load shared library: ") + (e ? e : "unknown error");
    }
    void* sym = dlsym(handle, SYMX_PLUGIN_ENTRY);
    if (sym == nullptr) return "entry symbol '" SYMX_PLUGIN_ENTRY "' not found";
    // A plain function (the ABI header's wording) or a Boost.DLL alias: a
    // variable holding the function's address. The symbol's ELF type tells.
    symx_plugin_entry_fn entry = reinterpret_cast<symx_plugin_entry_fn>(sym);
    Dl_info info;
    void* extra = nullptr;
    const bool found = dladdr1(sym, &info, &extra, RTLD_DL_SYMENT) != 0;
    const auto* elf = static_cast<const ElfW(Sym)*>(extra);
    if (found && elf != nullptr &&
        ELF64_ST_TYPE(elf->st_info) == STT_OBJECT) {
      entry = *reinterpret_cast<symx_plugin_entry_fn*>(sym);
    }
    d_ = entry != nullptr ? entry() : nullptr;
    if (d_ == nullptr) return "entry symbol '" SYMX_PLUGIN_ENTRY "' returned no descriptor";
    if (d_->abi_version != SYMX_PLUGIN_ABI_VERSION) {
      return "plugin ABI version " + std::to_string(d_->abi_version) + ", this runtime speaks version " +
             std::to_string(SYMX_PLUGIN_ABI_VERSION);
    }
    if (d_->struct_size != sizeof(symx_plugin)) return "plugin descriptor has the wrong size";
    if (d_->create == nullptr || d_->destroy == nullptr || d_->transform_obs == nullptr ||
        d_->transform_action == nullptr) {
      return "plugin descriptor has a null function pointer";
    }
    return "";
  }

  bool Send(const wire::Reply& r) {
    const size_t size = wire::kReplyHeader + strnlen(r.message, sizeof(r.message) - 1) + 1;
    ssize_t n;
    do {
      n = send(wire::kSocketFd, &r, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    return n == static_cast<ssize_t>(size);
  }

  // Maps the host's current size of the shared memory; false if it cannot.
  bool Map(uint64_t size) {
    if (size == size_ && base_ != nullptr) return true;
    if (base_ != nullptr) munmap(base_, size_);
    base_ = nullptr;
    size_ = 0;
    void* m = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, wire::kShmFd, 0);
    if (m == MAP_FAILED) return false;
    base_ = static_cast<char*>(m);
    size_ = size;
    return true;
  }

  // offset .. offset + floats * 4 inside the mapping
  float* At(uint64_t offset, int64_t rows, int32_t dim) {
    if (rows < 0 || dim < 0 || offset % alignof(float) != 0) return nullptr;
    const unsigned __int128 end =
        static_cast<unsigned __int128>(offset) + static_cast<unsigned __int128>(rows) * dim * sizeof(float);
    if (end > size_) return nullptr;
    return reinterpret_cast<float*>(base_ + offset);
  }

  void Handle(const wire::Request& req, wire::Reply* r) {
    const auto refuse = [r](const char* why) {
      r->status = wire::kServerError;
      std::snprintf(r->message, sizeof(r->message), "plugin server: %s", why);
    };
    if (!Map(req.shm_size)) return refuse("cannot map the shared memory");
    char* error = r->message;  // the plugin writes straight into the reply
    const size_t error_size = sizeof(r->message);
    if (req.op == wire::kCreate) {
      if (instance_ != nullptr) return refuse("instance created twice");
      std::vector<std::string> texts;
      size_t pos = 0;
      for (uint32_t i = 0; i < 2 * req.n_params; ++i) {
        const void* nul = pos < size_ ? std::memchr(base_ + pos, '\0', size_ - pos) : nullptr;
        if (nul == nullptr) return refuse("malformed parameters");
        texts.emplace_back(base_ + pos);
        pos = static_cast<size_t>(static_cast<const char*>(nul) - base_) + 1;
      }
      std::vector<symx_param> params;
      for (uint32_t i = 0; i < req.n_params; ++i) params.push_back({texts[2 * i].c_str(), texts[2 * i + 1].c_str()});
      r->status = d_->create(params.data(), static_cast<int32_t>(params.size()), req.obs_dim, req.act_dim,
                             &instance_, error, error_size) == SYMX_OK
                      ? wire::kOk
                      : wire::kError;
      if (r->status == wire::kOk && instance_ == nullptr) r->status = wire::kNoInstance;
      if (r->status != wire::kOk) instance_ = nullptr;
      return;
    }
    if (instance_ == nullptr) return refuse("no instance");
    const int32_t obs_dim = req.obs_dim, act_dim = req.act_dim;
    int rc = SYMX_ERROR;
    switch (req.op) {
      case wire::kTransformObs: {
        const float* obs = At(req.in0, req.rows, obs_dim);
        float* out = At(req.out, req.rows, obs_dim);
        if (obs == nullptr || out == nullptr) return refuse("request outside the shared memory");
        rc = d_->transform_obs(instance_, obs, out, req.rows, obs_dim, error, error_size);
        break;
      }
      case wire::kTransformObsWith: {
        const float* ref = At(req.in0, req.rows, obs_dim);
        const float* obs = At(req.in1, req.rows, obs_dim);
        float* out = At(req.out, req.rows, obs_dim);
        if (ref == nullptr || obs == nullptr || out == nullptr) return refuse("request outside the shared memory");
        if (d_->transform_obs_with == nullptr) return refuse("plugin has no transform_obs_with");
        rc = d_->transform_obs_with(instance_, ref, obs, out, req.rows, obs_dim, error, error_size);
        break;
      }
      case wire::kTransformAction: {
        const float* obs = At(req.in0, req.rows, obs_dim);
        const float* action = At(req.in1, req.rows, act_dim);
        float* out = At(req.out, req.rows, act_dim);
        if (obs == nullptr || action == nullptr || out == nullptr) return refuse("request outside the shared memory");
        rc = d_->transform_action(instance_, obs, action, out, req.rows, obs_dim, act_dim, error, error_size);
        break;
      }
      default:
        return refuse("unknown request");
    }
    r->status = rc == SYMX_OK ? wire::kOk : wire::kError;
  }

  const symx_plugin* d_ = nullptr;
  void* instance_ = nullptr;
  char* base_ = nullptr;
  uint64_t size_ = 0;
};

}  // namespace

// In the sanitizer build (SYMX_SANITIZE) ASan would catch a plugin's SIGSEGV and
// exit with status 1; let the signal kill us so that the host names it.
extern "C" __attribute__((visibility("default"), used)) const char* __asan_default_options() {
  return "handle_segv=0:handle_sigbus=0:handle_sigfpe=0:handle_sigill=0:handle_abort=0";
}

int main(int argc, char** argv) {
  // The host handles Ctrl-C and ends us by closing the socket; a dead socket is an error, not a signal.
  signal(SIGINT, SIG_IGN);
  signal(SIGPIPE, SIG_IGN);
  std::string file;
  bool from_fd = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--library") {
      file = argv[i + 1];
    } else if (key == "--library-fd") {
      // the open file itself, so that nothing can swap it between the host's check and this load
      file = std::string("/proc/self/fd/") + argv[i + 1];
      from_fd = true;
    } else if (key != "--path") {
      file.clear();
      break;
    }
  }
  if (file.empty()) {
    std::fprintf(stderr,
                 "symx_plugin_server: started by symx for isolated plugins, not by hand "
                 "(usage: symx_plugin_server --library PATH | --library-fd N --path PATH)\n");
    return 2;
  }
  CloseOtherDescriptors(from_fd ? wire::kLibraryFd : wire::kShmFd);
  Server server;
  if (!server.Load(file)) return 1;
  // _exit: the plugin's static destructors are not ours to run after destroy()
  _exit(server.Run());
}
