// Files written by `symx import sb3` from real SB3 models (tests/data/sb3)
// load through symx::ActorCriticModel::Load, the runtime's own loader, with
// their sizes; and a model of another size is refused naming both.
// (tests/sb3_import_test.py checks their numbers against NumPy.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "run_shell.h"
#include "symx/runtime/model.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

std::string Import(const std::string& dir, const std::string& model, const std::string& extra = "") {
  const std::string out = dir + "/imported.pt";
  const testing::ShellResult r = testing::RunShell(std::string(SYMX_BINARY) + " import sb3 " + SYMX_SB3_DATA + "/" +
                                                   model + " " + extra + " -o " + out + " 2>&1");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/imported.json"));
  return out;
}

// runs act and value on a batch and checks every number is finite (Load checks the shapes)
void ExpectRuns(const ActorCriticModel& model, int rows) {
  std::vector<float> obs(static_cast<std::size_t>(rows) * model.obs_dim());
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = std::sin(0.37f * static_cast<float>(i));
  std::vector<float> values(rows), actions(static_cast<std::size_t>(rows) * model.act_dim());
  model.Value(obs.data(), rows, values.data());
  model.Act(obs.data(), rows, actions.data());
  for (float v : values) EXPECT_TRUE(std::isfinite(v));
  for (float a : actions) EXPECT_TRUE(std::isfinite(a));
}

TEST(Sb3ImportLoader, RlReachPpoLoadsWith9ObservationsAnd6Actions) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = Import(dir, "rl_reach_widowx_reach-v1_ppo_sb3-0.10.0a.zip");
  const auto model = ActorCriticModel::Load(path, 9, 6);
  EXPECT_EQ(model->obs_dim(), 9);
  ExpectRuns(*model, 64);
  // WidowX v28 gives 15 observations: the loader names both sizes
  try {
    ActorCriticModel::Load(path, 15, 6, "widowx_reach");
    ADD_FAILURE() << "a 9-input model loaded for 15 observations";
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("model expects 9 inputs, task widowx_reach gives 15"));
  }
  std::filesystem::remove_all(dir);
}

TEST(Sb3ImportLoader, RlZooA2cWithVecNormalizeLoadsWith3ObservationsAnd1Action) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = Import(dir, "rl_zoo_a2c_Pendulum-v1/Pendulum-v1.zip",
                                  std::string("--vecnormalize ") + SYMX_SB3_DATA + "/rl_zoo_a2c_Pendulum-v1/vecnormalize.pkl");
  ExpectRuns(*ActorCriticModel::Load(path, 3, 1, "pendulum"), 64);
  std::filesystem::remove_all(dir);
}

TEST(Sb3ImportLoader, RlZooSacLoadsWith3ObservationsAnd1ActionAndActsInsideTheBounds) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = Import(dir, "rl_zoo_sac_Pendulum-v1/Pendulum-v1.zip");
  const auto model = ActorCriticModel::Load(path, 3, 1, "pendulum");
  ExpectRuns(*model, 64);
  std::vector<float> obs = {1.0f, 0.0f, 8.0f, -1.0f, 0.0f, -8.0f, 0.0f, 1.0f, 0.0f};
  std::vector<float> actions(3);
  model->Act(obs.data(), 3, actions.data());
  for (float a : actions) EXPECT_LE(std::fabs(a), 2.0f);  // tanh squash rescaled to [-2, 2]
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace symx
