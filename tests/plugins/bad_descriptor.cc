// Hand-made descriptors that break the ABI: built twice, once with
// SYMX_TEST_BAD_ABI (wrong version) and once with SYMX_TEST_BAD_SIZE.
#include "symx/plugin_abi.h"

namespace {

int Create(const symx_param*, int32_t, int32_t, int32_t, void** instance, char*, size_t) {
  static int dummy;
  *instance = &dummy;
  return SYMX_OK;
}
void Destroy(void*) {}
int Obs(void*, const float*, float*, int64_t, int32_t, char*, size_t) { return SYMX_OK; }
int Act(void*, const float*, const float*, float*, int64_t, int32_t, int32_t, char*, size_t) {
  return SYMX_OK;
}
const char* const kNoParams[] = {nullptr};

const symx_plugin* Descriptor() {
#ifdef SYMX_TEST_BAD_ABI
  static const symx_plugin d = {SYMX_PLUGIN_ABI_VERSION + 1, sizeof(symx_plugin), "wrong_abi", "", kNoParams,
                                0, 0, 0, &Create, &Destroy, &Obs, &Act, nullptr};
#else
  static const symx_plugin d = {SYMX_PLUGIN_ABI_VERSION, sizeof(symx_plugin) - 8, "wrong_size", "", kNoParams,
                                0, 0, 0, &Create, &Destroy, &Obs, &Act, nullptr};
#endif
  return &d;
}

}  // namespace

extern "C" const symx_plugin* symx_plugin_entry(void) { return Descriptor(); }
