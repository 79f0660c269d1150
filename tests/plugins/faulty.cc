// A plugin that fails on purpose, as its parameters say: fail (obs|action)
// reports an error, nan (obs|action) writes NaN, throw_in_create throws.
#include <cmath>
#include <stdexcept>
#include <string>

#include "symx/plugin_sdk.h"

class Faulty {
 public:
  static constexpr const char* kName = "faulty";
  static constexpr const char* kDescription = "fails as told (a test plugin)";
  static constexpr const char* kParams[] = {"fail", "nan", "threshold", nullptr};

  Faulty(const symx::sdk::Params& params, int, int)
      : fail_(params.GetString("fail", "")),
        nan_(params.GetString("nan", "")),
        threshold_(params.GetDouble("threshold", 0.0)) {
    if (threshold_ < 0) throw symx::sdk::ParamError("parameter 'threshold': must be >= 0");
  }
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    if (fail_ == "obs") throw std::runtime_error("deliberate failure in transform_obs");
    for (int64_t i = 0; i < rows * dim; ++i) out[i] = obs[i];
    if (nan_ == "obs") out[rows * dim - 1] = std::nanf("");
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int,
                       int act_dim) const {
    if (fail_ == "action") throw std::runtime_error("deliberate failure in transform_action");
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = action[i];
    if (nan_ == "action") out[0] = INFINITY;
  }

 private:
  std::string fail_, nan_;
  double threshold_;
};

SYMX_PLUGIN(Faulty)
