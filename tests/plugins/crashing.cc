// A plugin that dies on purpose, for the tests of isolate: true. Otherwise a
// correct mirror (the reflection plugin's defaults: negate obs 1 4 7 9 and action 0).
//   fault: segv | abort | exit | hang | garbage | error   (default: none)
//   in:    obs | action | create | destroy                (default: obs)
//   after: how many calls of that kind succeed first      (default: 0)
// With SYMX_TEST_CRASH_ON_LOAD set, its static initializer segfaults (a library
// that dies while loading). garbage writes NaN bit patterns into the output; error reports a message that
// holds newlines and is longer than the error buffer.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "symx/plugin_sdk.h"

namespace {

// An address the compiler cannot see is invalid, so the store really happens (no trap instruction).
volatile uintptr_t g_bad_address = 16;

const bool g_loaded = [] {
  if (std::getenv("SYMX_TEST_CRASH_ON_LOAD") != nullptr) *reinterpret_cast<volatile int*>(g_bad_address) = 1;
  return true;
}();

class Crashing {
 public:
  static constexpr const char* kName = "crashing";
  static constexpr const char* kDescription = "segfaults, aborts or hangs as told (a test plugin)";
  static constexpr const char* kParams[] = {"fault", "in", "after", nullptr};
  static constexpr uint32_t kFlags = SYMX_PLUGIN_INVOLUTION;

  Crashing(const symx::sdk::Params& params, int, int)
      : fault_(params.GetString("fault", "none")),
        in_(params.GetString("in", "obs")),
        after_(params.GetInt("after", 0)) {
    if (fault_ != "none" && fault_ != "segv" && fault_ != "abort" && fault_ != "exit" && fault_ != "hang" &&
        fault_ != "garbage" && fault_ != "error") {
      throw symx::sdk::ParamError("parameter 'fault': expected segv, abort, exit, hang, garbage or error, got '" +
                                  fault_ + "'");
    }
    if (in_ != "obs" && in_ != "action" && in_ != "create" && in_ != "destroy") {
      throw symx::sdk::ParamError("parameter 'in': expected obs, action, create or destroy, got '" + in_ + "'");
    }
    if (in_ == "create") Fault(nullptr, 0);
  }
  ~Crashing() {
    if (in_ == "destroy") Fault(nullptr, 0);
  }

  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    for (int64_t i = 0; i < rows * dim; ++i) out[i] = obs[i];
    for (int64_t r = 0; r < rows; ++r) {
      for (int i : {1, 4, 7, 9}) out[r * dim + i] = -obs[r * dim + i];
    }
    if (in_ == "obs" && calls_++ >= after_) Fault(out, rows * dim);
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
    for (int64_t r = 0; r < rows; ++r) out[r * act_dim] = -action[r * act_dim];
    if (in_ == "action" && calls_++ >= after_) Fault(out, rows * act_dim);
  }

 private:
  void Fault(float* out, int64_t n) const {
    if (fault_ == "segv") *reinterpret_cast<volatile int*>(g_bad_address) = 1;
    if (fault_ == "abort") std::abort();
    if (fault_ == "exit") std::_Exit(3);
    if (fault_ == "hang") {
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    if (fault_ == "garbage") {
      const uint32_t nan_bits = 0x7fc00001u;
      for (int64_t i = 0; i < n; ++i) std::memcpy(&out[i], &nan_bits, sizeof(nan_bits));
    }
    if (fault_ == "error") {
      throw std::runtime_error("deliberate failure\nsecond line\r" + std::string(700, 'x'));
    }
  }

  std::string fault_, in_;
  int after_;
  mutable std::atomic<int> calls_{0};
};

}  // namespace

SYMX_PLUGIN(Crashing)
