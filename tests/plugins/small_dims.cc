// Declares that it only works on 7-dimensional observations.
#include "symx/plugin_sdk.h"

class SmallDims {
 public:
  static constexpr const char* kName = "small_dims";
  static constexpr const char* kDescription = "needs obs_dim 7 (a test plugin)";
  static constexpr const char* kParams[] = {nullptr};
  static constexpr int32_t kObsDim = 7;
  SmallDims(const symx::sdk::Params&, int, int) {}
  void TransformObs(const float*, float*, int64_t, int) const {}
  void TransformAction(const float*, const float*, float*, int64_t, int, int) const {}
};

SYMX_PLUGIN(SmallDims)
