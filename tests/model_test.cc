// Contract 1: the model loader's checks, with real TorchScript files.
#include "symx/runtime/model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string LoadError(const std::string& path) {
  try {
    ActorCriticModel::Load(path, 15, 6);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ActorCriticModel, LoadsAndRunsAValidModel) {
  const std::string dir = testing::MakeTempDir();
  std::vector<float> value_w(15, 0.0f), act_w(90, 0.0f);
  value_w[0] = 2.0f;
  act_w[5 * 15 + 1] = 3.0f;
  testing::SaveLinearModel(dir + "/m.pt", value_w, 0.5f, act_w, {0, 0, 0, 0, 0, 1});
  auto model = ActorCriticModel::Load(dir + "/m.pt", 15, 6);
  std::vector<float> obs(30, 0.0f);
  obs[0] = 1.0f;
  obs[15 + 1] = 2.0f;
  std::vector<float> v(2), a(12);
  model->Value(obs.data(), 2, v.data());
  model->Act(obs.data(), 2, a.data());
  EXPECT_FLOAT_EQ(v[0], 2.5f);
  EXPECT_FLOAT_EQ(v[1], 0.5f);
  EXPECT_FLOAT_EQ(a[5], 1.0f);
  EXPECT_FLOAT_EQ(a[6 + 5], 7.0f);
}

TEST(ActorCriticModel, MissingFile) {
  EXPECT_THAT(LoadError("/nonexistent/model.pt"), HasSubstr("/nonexistent/model.pt: model file not found"));
}

TEST(ActorCriticModel, NotTorchScript) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteText(dir + "/junk.pt", "not a zip archive");
  EXPECT_THAT(LoadError(dir + "/junk.pt"), AllOf(HasSubstr("junk.pt"), HasSubstr("not a TorchScript file")));
}

TEST(ActorCriticModel, MissingValueOrAct) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/no_act.pt", "def value(self, obs):\n    return obs.sum(1)\n");
  EXPECT_THAT(LoadError(dir + "/no_act.pt"), HasSubstr("has no method 'act'"));
  testing::SaveScriptModel(dir + "/no_value.pt", "def act(self, obs):\n    return obs[:, 0:6]\n");
  EXPECT_THAT(LoadError(dir + "/no_value.pt"), HasSubstr("has no method 'value'"));
}

TEST(ActorCriticModel, WrongOutputShape) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/m.pt",
                           "def value(self, obs):\n    return obs[:, 0:1]\n"
                           "def act(self, obs):\n    return obs[:, 0:6]\n");
  EXPECT_THAT(LoadError(dir + "/m.pt"), HasSubstr("value() returned shape [2, 1], expected [2]"));
  testing::SaveScriptModel(dir + "/a.pt",
                           "def value(self, obs):\n    return obs[:, 0]\n"
                           "def act(self, obs):\n    return obs[:, 0:5]\n");
  EXPECT_THAT(LoadError(dir + "/a.pt"), HasSubstr("act() returned shape [2, 5], expected [2, 6]"));
}

TEST(ActorCriticModel, NanOutput) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/m.pt",
                           "def value(self, obs):\n    return obs[:, 0] / 0.0\n"
                           "def act(self, obs):\n    return obs[:, 0:6]\n");
  EXPECT_THAT(LoadError(dir + "/m.pt"), HasSubstr("value() returned NaN or Inf"));
  // NaN that appears only on some inputs is caught when it happens
  testing::SaveScriptModel(dir + "/late.pt",
                           "def value(self, obs):\n    return obs[:, 0]\n"
                           "def act(self, obs):\n    return torch.log(obs[:, 0:6] + 1.0)\n");
  auto model = ActorCriticModel::Load(dir + "/late.pt", 15, 6);
  std::vector<float> obs(15, -2.0f), a(6);
  EXPECT_THROW(model->Act(obs.data(), 1, a.data()), ModelError);
}

TEST(ActorCriticModel, MethodThatThrowsNamesItself) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/m.pt",
                           "def value(self, obs):\n    return obs[:, 0]\n"
                           "def act(self, obs):\n    return torch.matmul(obs, torch.zeros(3, 6))\n");
  EXPECT_THAT(LoadError(dir + "/m.pt"), HasSubstr("act() failed on a batch of 2"));
}

}  // namespace
}  // namespace symx
