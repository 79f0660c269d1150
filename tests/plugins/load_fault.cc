// A plugin that dies while being loaded, in its static initializer, the way
// its compile definition says: SYMX_TEST_FAULT_THROW (an uncaught exception,
// so std::terminate), _SEGV (a wild write), _ABORT, _HANG (never returns).
// Its name is SYMX_TEST_FAULT_NAME. The host must survive all four.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <stdexcept>

#include "symx/plugin_sdk.h"

namespace {

struct DieWhileLoading {
  DieWhileLoading() {
#if defined(SYMX_TEST_FAULT_THROW)
    throw std::runtime_error("deliberate failure in a static initializer");
#elif defined(SYMX_TEST_FAULT_SEGV)
    volatile uintptr_t wild = 8;  // volatile: the compiler cannot see it coming
    *reinterpret_cast<volatile int*>(wild) = 1;
#elif defined(SYMX_TEST_FAULT_ABORT)
    std::abort();
#elif defined(SYMX_TEST_FAULT_HANG)
    for (;;) ::pause();
#endif
  }
};
const DieWhileLoading kDie;

}  // namespace

class LoadFault {
 public:
  static constexpr const char* kName = SYMX_TEST_FAULT_NAME;
  static constexpr const char* kDescription = "dies while loading (a test plugin)";
  static constexpr const char* kParams[] = {nullptr};
  LoadFault(const symx::sdk::Params&, int, int) {}
  void TransformObs(const float*, float*, int64_t, int) const {}
  void TransformAction(const float*, const float*, float*, int64_t, int, int) const {}
};

SYMX_PLUGIN(LoadFault)
