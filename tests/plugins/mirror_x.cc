// A "new symmetry" written the way a user would: one file, built with
// symx_add_plugin, named in YAML. Negates chosen indices (default: the x
// components, which is NOT a symmetry of the WidowX task; tests use it as the
// deliberately wrong transform too).
#include <vector>

#include "symx/plugin_sdk.h"

class MirrorX {
 public:
  static constexpr const char* kName = "mirror_x";
  static constexpr const char* kDescription = "negates observation x components (a test plugin)";
  static constexpr const char* kParams[] = {"indices", nullptr};
  static constexpr uint32_t kFlags = SYMX_PLUGIN_INVOLUTION;

  MirrorX(const symx::sdk::Params& params, int obs_dim, int)
      : indices_(params.GetInts("indices", {0, 3, 6})) {
    symx::sdk::CheckIndices("indices", indices_, obs_dim);
  }
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    for (int64_t i = 0; i < rows * dim; ++i) out[i] = obs[i];
    for (int64_t r = 0; r < rows; ++r) {
      for (int i : indices_) out[r * dim + i] = -obs[r * dim + i];
    }
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
  }

 private:
  std::vector<int> indices_;
};

SYMX_PLUGIN(MirrorX)
