// A pendulum reflection about an axis tilted by `tilt` rad (default 1e-5):
// theta -> tilt - theta, thetadot and the torque negated. Gravity is not
// symmetric about that axis, so it is NOT a symmetry, but one step shows the
// error only at ~0.75 * tilt (inside verify's tolerance); the upright
// pendulum's instability grows it over several steps (verify --steps).
#include <cmath>

#include "symx/plugin_sdk.h"

class TiltedReflection {
 public:
  static constexpr const char* kName = "tilted_reflection";
  static constexpr const char* kDescription = "pendulum reflection about a slightly tilted axis (a test plugin)";
  static constexpr const char* kParams[] = {"tilt", nullptr};

  TiltedReflection(const symx::sdk::Params& params, int obs_dim, int act_dim)
      : tilt_(params.GetDouble("tilt", 1e-5)) {
    if (obs_dim != 3 || act_dim != 1) throw symx::sdk::ParamError("tilted_reflection is for pendulum (3 obs, 1 action)");
  }
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      const float* o = obs + r * dim;
      const double theta = tilt_ - std::atan2(static_cast<double>(o[1]), static_cast<double>(o[0]));
      out[r * dim] = static_cast<float>(std::cos(theta));
      out[r * dim + 1] = static_cast<float>(std::sin(theta));
      out[r * dim + 2] = -o[2];
    }
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int, int act_dim) const {
    for (int64_t i = 0; i < rows * act_dim; ++i) out[i] = -action[i];
  }

 private:
  double tilt_;
};

SYMX_PLUGIN(TiltedReflection)
