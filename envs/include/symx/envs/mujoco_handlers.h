// MuJoCo errors without unwinding through C. MuJoCo 2.2 reports an error by
// calling mju_user_error, and expects it never to return; its default prints,
// waits for Enter and exits. InstallMujocoHandlers() replaces it, once per
// process: inside CallMujoco (a thread-local setjmp guard) an error longjmps
// back to the guard, which then throws symx::MujocoError in C++; anywhere else
// it prints one line to stderr and _exits(1). Throwing a C++ exception from
// the handler itself would unwind MuJoCo's C frames: undefined behaviour.
// Warnings are counted and kept so that callers (and tests) can see them.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

struct mjModel_;

namespace symx {

class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void InstallMujocoHandlers();

// Runs fn(arg) with MuJoCo errors on this thread turned into MujocoError
// ("<what>: MuJoCo error: <message>"). fn must be a plain function (or a
// captureless lambda) that only calls MuJoCo's C API: every frame between the
// guard and MuJoCo must hold only trivially destructible objects (no
// std::string, no locks), and must not throw. Objects fn writes may be left
// half-updated by an error (an mjData's stack, for one): discard or reset them.
// Guards nest. The cost is one setjmp (a few ns).
void CallMujoco(const char* what, void (*fn)(void* arg), void* arg);

// Compiles an MJCF built into the library (`text`, named `name`, e.g.
// "widowx.xml") through MuJoCo's virtual file system. Throws MujocoError
// "built-in NAME: ..." if MuJoCo cannot load it. The caller owns the model.
mjModel_* LoadBuiltinMjcf(const char* name, const char* text);

// warnings MuJoCo reported since the last call (and clears them)
std::vector<std::string> TakeMujocoWarnings();

}  // namespace symx
