// Built as libsymx_misnamed.so but calls itself "other_name".
#include "symx/plugin_sdk.h"

class Misnamed {
 public:
  static constexpr const char* kName = "other_name";
  static constexpr const char* kDescription = "name mismatch (a test plugin)";
  static constexpr const char* kParams[] = {nullptr};
  Misnamed(const symx::sdk::Params&, int, int) {}
  void TransformObs(const float*, float*, int64_t, int) const {}
  void TransformAction(const float*, const float*, float*, int64_t, int, int) const {}
};

SYMX_PLUGIN(Misnamed)
