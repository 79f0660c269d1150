// The WidowX episode the render tests draw (render_test.cc, render_egl_test.cc):
// a linear model whose critic is V = -obs[1] (EE y), so the mirrored view wins
// once the arm is at y > 0, and whose constant action turns the base (q1) and
// bends the arm, so the picture changes; and a config with base and reflection.
// Needs SYMX_PLUGIN_BUILD_DIR (SYMX_TEST_DEFINITIONS).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "symx/envs/widowx_spec.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx::testing {

// Writes dir/models/m0.pt and dir/render.yaml; returns the config's path.
inline std::string WriteRenderFixture(const std::string& dir) {
  std::filesystem::create_directories(dir + "/models");
  std::vector<float> value_w(kObsDim, 0.0f);
  value_w[1] = -1.0f;
  SaveLinearModel(dir + "/models/m0.pt", value_w, 0.0f, std::vector<float>(kActDim * kObsDim, 0.0f),
                  {2.0f, 1.0f, -1.0f, 0.5f, 0.0f, 0.0f});
  return WriteText(dir + "/render.yaml",
                   "env: {task: widowx_reach, start: fixed, episodes: 5, seed: 7}\n"
                   "models: {set: models/*.pt}\n"
                   "plugin_path: [" SYMX_PLUGIN_BUILD_DIR "]\n"
                   "plugins: [{name: reflect_y, library: reflection, "
                   "params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}]\n"
                   "policies: {base: {candidates: []}, reflection: {candidates: [reflect_y]}}\n"
                   "output: out\n");
}

}  // namespace symx::testing
