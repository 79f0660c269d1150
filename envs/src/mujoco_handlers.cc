#include "symx/envs/mujoco_handlers.h"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <mutex>

namespace symx {
namespace {

std::mutex warnings_mutex;
std::vector<std::string> warnings;

// The innermost active guard of this thread (null: none) and the message of
// the error that jumped to it. Plain data only: the handler runs in C frames.
thread_local std::jmp_buf* active_guard = nullptr;
thread_local char error_message[1024];

// Copies msg into out as one line (control characters become spaces).
void CopyOneLine(const char* msg, char* out, size_t size) {
  size_t n = 0;
  for (; msg != nullptr && msg[n] != '\0' && n + 1 < size; ++n) {
    const unsigned char c = static_cast<unsigned char>(msg[n]);
    out[n] = c < 0x20 || c == 0x7f ? ' ' : msg[n];
  }
  out[n] = '\0';
}

// Never returns (MuJoCo does not expect it to) and never throws.
[[noreturn]] void OnMujocoError(const char* message) {
  CopyOneLine(message, error_message, sizeof(error_message));
  if (active_guard != nullptr) std::longjmp(*active_guard, 1);
  // No guard on this thread: a MuJoCo call outside CallMujoco (mj_loadXML's
  // parser, which MuJoCo runs in C++ frames we must not jump over).
  char line[1200];
  const int len = std::snprintf(line, sizeof(line),
                                "symx: fatal MuJoCo error outside a guarded call: %s\n",
                                error_message);
  if (len > 0) {
    const ssize_t ignored = ::write(STDERR_FILENO, line, std::strlen(line));
    (void)ignored;
  }
  ::_exit(1);
}

void OnMujocoWarning(const char* message) noexcept {
  try {
    std::lock_guard<std::mutex> lock(warnings_mutex);
    warnings.emplace_back(message);
  } catch (...) {
    // out of memory while keeping a warning: drop it rather than unwind C
  }
}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = OnMujocoError;
    mju_user_warning = OnMujocoWarning;
  });
}

// Between the setjmp below and MuJoCo there are only this frame (a jmp_buf
// and a pointer) and fn's: nothing that a longjmp would fail to destroy.
void CallMujoco(const char* what, void (*fn)(void* arg), void* arg) {
  InstallMujocoHandlers();
  std::jmp_buf guard;
  std::jmp_buf* const previous = active_guard;
  if (setjmp(guard) != 0) {
    active_guard = previous;
    throw MujocoError(std::string(what) + ": MuJoCo error: " + error_message);
  }
  active_guard = &guard;
  fn(arg);
  active_guard = previous;
}

std::vector<std::string> TakeMujocoWarnings() {
  std::lock_guard<std::mutex> lock(warnings_mutex);
  std::vector<std::string> out;
  out.swap(warnings);
  return out;
}

namespace {

struct VfsFileCall {
  mjVFS* vfs;
  const char* name;
  int size;
  int result;
};
void MakeVfsFile(void* p) {
  auto* c = static_cast<VfsFileCall*>(p);
  c->result = mj_makeEmptyFileVFS(c->vfs, c->name, c->size);
}

}  // namespace

mjModel* LoadBuiltinMjcf(const char* name, const char* text) {
  const std::string where = std::string("built-in ") + name;
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  VfsFileCall call{&vfs, name, static_cast<int>(std::strlen(text)), 0};
  try {
    CallMujoco(where.c_str(), MakeVfsFile, &call);
  } catch (...) {
    mj_deleteVFS(&vfs);
    throw;
  }
  if (call.result != 0) {
    mj_deleteVFS(&vfs);
    throw MujocoError(where + ": cannot create MuJoCo VFS entry");
  }
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name)], text, call.size);
  // mj_loadXML is not guarded: MuJoCo runs it in C++ frames (a lock on its
  // global model, strings) that a longjmp must not skip. It reports model
  // errors by returning NULL with a message, and catches mju_error inside
  // its compiler with its own thread-local handler; only its parser's
  // out-of-memory paths reach ours, which then print one line and exit.
  char error[1024] = "";
  mjModel* model = mj_loadXML(name, &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (model == nullptr) throw MujocoError(where + ": MuJoCo could not load the model: " + error);
  return model;
}

}  // namespace symx
