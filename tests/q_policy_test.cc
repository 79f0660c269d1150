// choose: q: the optional q(obs, act) method of the model contract
// (ActorCriticModel) and the policy that scores each view by
// Q(g.o, pi(g.o)) (ChooseMode::kQ), with real TorchScript files and the real
// reflection plugin; and `symx run` refusing choose: q on a model without q.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "plugin_fixture.h"
#include "run_shell.h"
#include "symx/runtime/policy.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

// obs (cos, sin, thetadot) as the pendulum's; act = 3 sin (past the +-2
// bounds where |sin| > 2/3); V prefers nothing (ties: the identity); Q =
// 4 thetadot + act^3, so it depends on the action it is given, clipped or not.
constexpr const char* kQModel = R"(
def value(self, obs):
    return obs[:, 0] * 0.0

def act(self, obs):
    return 3.0 * obs[:, 1:2]

def q(self, obs, act):
    return 4.0 * obs[:, 2] + act[:, 0] ** 3
)";

float Clip2(float a) { return std::clamp(a, -2.0f, 2.0f); }

// the pendulum's reflection preset, for 3 observations and 1 action
std::unique_ptr<SymmetryTransform> PendulumReflection() {
  return std::make_unique<SymmetryTransform>(
      "reflect", PluginLibrary::Open("reflection", {SYMX_TEST_PLUGIN_DIR, SYMX_PLUGIN_BUILD_DIR}),
      std::vector<std::pair<std::string, std::string>>{{"obs_negate", "1 2"}, {"action_negate", "0"}}, 3, 1);
}

TEST(QModel, LoadsTheOptionalQAndChecksIt) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/q.pt", kQModel);
  auto model = ActorCriticModel::Load(dir + "/q.pt", 3, 1, "pendulum");
  ASSERT_TRUE(model->has_q());
  const float obs[6] = {1, 0.5f, 0.25f, 0, -1, 2}, act[2] = {1, -2};
  float q[2];
  model->Q(obs, act, 2, q);
  EXPECT_FLOAT_EQ(q[0], 2.0f);
  EXPECT_FLOAT_EQ(q[1], 0.0f);

  testing::SaveScriptModel(dir + "/noq.pt", "def value(self, obs):\n    return obs[:, 0]\n\n"
                                           "def act(self, obs):\n    return obs[:, 1:2]\n");
  auto plain = ActorCriticModel::Load(dir + "/noq.pt", 3, 1, "pendulum");
  EXPECT_FALSE(plain->has_q());
  EXPECT_THROW(plain->Q(obs, act, 2, q), ModelError);

  // q of the wrong shape, and a q that takes one argument: one line at load
  testing::SaveScriptModel(dir + "/qshape.pt", "def value(self, obs):\n    return obs[:, 0]\n\n"
                                              "def act(self, obs):\n    return obs[:, 1:2]\n\n"
                                              "def q(self, obs, act):\n    return obs\n");
  try {
    ActorCriticModel::Load(dir + "/qshape.pt", 3, 1, "pendulum");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/qshape.pt: q() returned shape [2, 3], expected [2]");
  }
  testing::SaveScriptModel(dir + "/qone.pt", "def value(self, obs):\n    return obs[:, 0]\n\n"
                                            "def act(self, obs):\n    return obs[:, 1:2]\n\n"
                                            "def q(self, obs):\n    return obs[:, 0]\n");
  try {
    ActorCriticModel::Load(dir + "/qone.pt", 3, 1, "pendulum");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("q(obs) takes 1 arguments; a model's q takes two, obs: Tensor[B, 3] and "
                                    "act: Tensor[B, 1]"));
  }
  std::filesystem::remove_all(dir);
}

TEST(QPolicy, ActsOnTheViewOfHighestQOfItsOwnClippedAction) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/q.pt", kQModel);
  auto model = ActorCriticModel::Load(dir + "/q.pt", 3, 1, "pendulum");
  auto reflect = PendulumReflection();
  SymmetryPolicy policy({{"reflect", {reflect.get()}}}, ChooseMode::kQ, 3, 1, {-2.0f}, {2.0f});
  const int rows = 400;
  std::vector<float> obs(rows * 3), actions(rows);
  std::vector<StepChoice> choices(rows);
  for (int r = 0; r < rows; ++r) {
    const double theta = -3.1 + 6.2 * r / rows, w = std::sin(37.0 * r) * 8.0;
    obs[r * 3] = static_cast<float>(std::cos(theta));
    obs[r * 3 + 1] = static_cast<float>(std::sin(theta));
    obs[r * 3 + 2] = static_cast<float>(w);
  }
  policy.Act(*model, obs.data(), rows, actions.data(), choices.data());
  int reflected = 0, clip_decided = 0;
  for (int r = 0; r < rows; ++r) {
    const float s = obs[r * 3 + 1], w = obs[r * 3 + 2];
    // identity view (c, s, w), reflected view (c, -s, -w); each scored with its own clipped action
    const float a0 = Clip2(3.0f * s), a1 = Clip2(3.0f * -s);
    const float q0 = 4 * w + a0 * a0 * a0, q1 = -4 * w + a1 * a1 * a1;
    const int expected = q1 > q0 ? 1 : 0;
    EXPECT_EQ(choices[r].winner, expected) << "row " << r;
    EXPECT_NEAR(choices[r].value_gap, std::max(q0, q1) - q0, 1e-4);
    EXPECT_FLOAT_EQ(actions[r], expected == 1 ? -a1 : a0);  // the reflected action mapped back
    reflected += expected;
    // unclipped actions would choose otherwise here
    const float u0 = 3.0f * s, u1 = -3.0f * s;
    clip_decided += ((-4 * w + u1 * u1 * u1 > 4 * w + u0 * u0 * u0) ? 1 : 0) != expected;
  }
  EXPECT_GT(reflected, 50);
  EXPECT_LT(reflected, rows - 50);
  EXPECT_GT(clip_decided, 0) << "some rows must depend on the clip";
  std::filesystem::remove_all(dir);
}

// The docs' plain-PyTorch example (tests/support/export_q_example.py): the
// chosen view is the argmax over views of Q(view, clip(act(view))), each view
// scored here by its own model calls.
TEST(QPolicy, PlainPyTorchExampleChoosesArgmaxQ) {
  const std::string dir = testing::MakeTempDir();
  const std::string path = dir + "/td3_like.pt";
  const testing::ShellResult exported = testing::RunShell(
      "/usr/bin/python3 " SYMX_SOURCE_DIR "/tests/support/export_q_example.py " + path + " 3 2>&1");
  ASSERT_EQ(exported.status, 0) << exported.output;
  auto model = ActorCriticModel::Load(path, 3, 1, "pendulum");
  ASSERT_TRUE(model->has_q());
  auto reflect = PendulumReflection();
  SymmetryPolicy policy({{"reflect", {reflect.get()}}}, ChooseMode::kQ, 3, 1, {-2.0f}, {2.0f});
  const int rows = 500;
  std::vector<float> obs(rows * 3), actions(rows);
  std::vector<StepChoice> choices(rows);
  for (int r = 0; r < rows; ++r) {
    const double theta = std::sin(11.0 * r) * 3.14159, w = std::cos(7.0 * r) * 8.0;
    obs[r * 3] = static_cast<float>(std::cos(theta));
    obs[r * 3 + 1] = static_cast<float>(std::sin(theta));
    obs[r * 3 + 2] = static_cast<float>(w);
  }
  policy.Act(*model, obs.data(), rows, actions.data(), choices.data());
  int reflected = 0;
  for (int r = 0; r < rows; ++r) {
    const float view[2][3] = {{obs[r * 3], obs[r * 3 + 1], obs[r * 3 + 2]},
                              {obs[r * 3], -obs[r * 3 + 1], -obs[r * 3 + 2]}};
    float a[2], q[2];
    for (int k = 0; k < 2; ++k) {
      model->Act(view[k], 1, &a[k]);
      a[k] = Clip2(a[k]);
      model->Q(view[k], &a[k], 1, &q[k]);
    }
    const int expected = q[1] > q[0] ? 1 : 0;
    if (std::abs(q[1] - q[0]) > 1e-5f) {  // a batch of 1000 and of 1 may round apart
      EXPECT_EQ(choices[r].winner, expected) << "row " << r;
      EXPECT_NEAR(actions[r], expected == 1 ? -a[1] : a[0], 1e-5);
    }
    reflected += choices[r].winner;
  }
  EXPECT_GT(reflected, 0);
  EXPECT_LT(reflected, rows);
  std::filesystem::remove_all(dir);
}

TEST(QPolicy, ChooseModeNamesIncludeQ) {
  ChooseMode mode = ChooseMode::kValue;
  ASSERT_TRUE(ParseChooseMode("q", &mode));
  EXPECT_EQ(mode, ChooseMode::kQ);
  EXPECT_STREQ(ChooseModeName(ChooseMode::kQ), "q");
  EXPECT_TRUE(ChoosesOneView(ChooseMode::kQ));
  EXPECT_FALSE(ChoosesOneView(ChooseMode::kAverage));
}

TEST(QPolicyEndToEnd, RunRefusesChooseQOnAModelWithoutQAndRunsOneWithIt) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/noq.pt", "def value(self, obs):\n    return obs[:, 0]\n\n"
                                           "def act(self, obs):\n    return obs[:, 1:2]\n");
  testing::SaveScriptModel(dir + "/q.pt", kQModel);
  const std::string head = "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
                           "env: {task: pendulum, episodes: 4, seed: 0}\n"
                           "plugins: [{name: reflect, preset: reflection}]\n"
                           "output: out\nfigures: false\n";
  const std::string bad = testing::WriteText(dir + "/bad.yaml", head +
                                                 "models: {plain: noq.pt}\n"
                                                 "policies:\n  base: {candidates: []}\n"
                                                 "  by_q: {candidates: [reflect], choose: q}\n");
  const testing::ShellResult r = testing::RunShell(std::string(SYMX_BINARY) + " run --no-progress " + bad + " 2>&1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(bad + ": policies.by_q: model " + dir + "/noq.pt has no q(obs, act) method; "
                                  "choose: q needs one"));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/summary.json"));

  const std::string good = testing::WriteText(dir + "/good.yaml", head +
                                                  "models: {critic: q.pt}\n"
                                                  "policies:\n  base: {candidates: []}\n"
                                                  "  by_q: {candidates: [reflect], choose: q}\n");
  const testing::ShellResult ok = testing::RunShell(std::string(SYMX_BINARY) + " run --no-progress " + good + " 2>&1");
  ASSERT_EQ(ok.status, 0) << ok.output;
  std::ifstream in(dir + "/out/summary.json");
  const std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(summary, HasSubstr("\"choose\": \"q\""));
  EXPECT_THAT(summary, HasSubstr("\"win_fraction\": [")) << "q records which view won, as value does";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace symx
