// The symmetry exploitation policy with real plugins and real TorchScript
// models made by the project.
#include "symx/runtime/policy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "plugin_fixture.h"
#include "symx/envs/widowx_spec.h"
#include "symx/runtime/evaluator.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using testing::MakeTransform;

// critic prefers observations whose obs[1] is negative; the actor's action
// depends on obs[1] only through its sign-free constant part
std::unique_ptr<ActorCriticModel> MirrorLovingModel(const std::string& dir) {
  std::vector<float> value_w(15, 0.0f);
  value_w[1] = -1.0f;
  std::vector<float> act_w(6 * 15, 0.0f);
  const std::string path = dir + "/mirror_loving.pt";
  testing::SaveLinearModel(path, value_w, 0.0f, act_w, {1.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.25f});
  return ActorCriticModel::Load(path, 15, 6);
}

TEST(SymmetryPolicy, CriticThatPrefersMirroredViewsMakesThePolicyPickAndUnmirror) {
  const std::string dir = testing::MakeTempDir();
  auto model = MirrorLovingModel(dir);
  auto reflect = MakeTransform("reflection");
  SymmetryPolicy policy({{"reflect", {reflect.get()}}}, ChooseMode::kValue, 15, 6);
  std::vector<float> obs(2 * 15, 0.0f);
  obs[1] = 0.1f;        // row 0: mirrored view has obs[1] = -0.1, worth more
  obs[15 + 1] = -0.1f;  // row 1: identity already best
  std::vector<float> actions(12);
  std::vector<StepChoice> choices(2);
  policy.Act(*model, obs.data(), 2, actions.data(), choices.data());
  EXPECT_EQ(choices[0].winner, 1);
  EXPECT_NEAR(choices[0].value_gap, 0.2f, 1e-6);
  EXPECT_EQ(choices[1].winner, 0);
  EXPECT_EQ(choices[1].value_gap, 0.0f);
  EXPECT_THAT(std::vector<float>(actions.begin(), actions.begin() + 6),
              ::testing::ElementsAre(-1.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.25f));  // action 0 un-mirrored
  EXPECT_THAT(std::vector<float>(actions.begin() + 6, actions.end()),
              ::testing::ElementsAre(1.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.25f));
}

TEST(SymmetryPolicy, TiesGoToTheIdentity) {
  const std::string dir = testing::MakeTempDir();
  auto model = MirrorLovingModel(dir);
  auto reflect = MakeTransform("reflection");
  SymmetryPolicy policy({{"reflect", {reflect.get()}}}, ChooseMode::kValue, 15, 6);
  std::vector<float> obs(15, 0.0f);  // obs[1] = 0: both views are worth the same
  std::vector<float> actions(6);
  StepChoice choice;
  policy.Act(*model, obs.data(), 1, actions.data(), &choice);
  EXPECT_EQ(choice.winner, 0);
  EXPECT_EQ(actions[0], 1.0f);
}

TEST(SymmetryPolicy, AverageModeMeansTheMappedBackActions) {
  const std::string dir = testing::MakeTempDir();
  auto model = MirrorLovingModel(dir);
  auto reflect = MakeTransform("reflection");
  SymmetryPolicy policy({{"reflect", {reflect.get()}}}, ChooseMode::kAverage, 15, 6);
  std::vector<float> obs(15, 0.0f);
  obs[1] = 0.3f;
  std::vector<float> actions(6);
  StepChoice choice;
  policy.Act(*model, obs.data(), 1, actions.data(), &choice);
  EXPECT_EQ(choice.winner, kAllViews) << "every view acted: none is recorded as the winner";
  EXPECT_EQ(choice.value_gap, 0.0f);
  EXPECT_THAT(actions, ::testing::ElementsAre(0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.25f));
}

TEST(SymmetryPolicy, AverageModeClipsEachViewsActionUnlessUnclipped) {
  const std::string dir = testing::MakeTempDir();
  std::vector<float> value_w(15, 0.0f), act_w(6 * 15, 0.0f);
  act_w[0 * 15 + 1] = 100.0f;  // a0 = 100 * obs[1] + 1: far out of range
  testing::SaveLinearModel(dir + "/m.pt", value_w, 0.0f, act_w, {1, 0, 0, 0, 0, 0});
  auto model = ActorCriticModel::Load(dir + "/m.pt", 15, 6);
  // 180 degrees maps obs[1] to -obs[1] and leaves actions alone
  auto half_turn = MakeTransform("rotation", {{"angle_deg", "180"}});
  std::vector<float> obs(15, 0.0f);
  obs[1] = 0.3f;  // identity view: a0 = 31; turned view: a0 = -29
  std::vector<float> actions(6);
  StepChoice choice;
  SymmetryPolicy clipped({{"turn", {half_turn.get()}}}, ChooseMode::kAverage, 15, 6, -2.0f, 2.0f);
  clipped.Act(*model, obs.data(), 1, actions.data(), &choice);
  EXPECT_NEAR(actions[0], 0.0f, 1e-5);  // (clip(31) + clip(-29)) / 2 = (2 - 2) / 2
  SymmetryPolicy raw({{"turn", {half_turn.get()}}}, ChooseMode::kAverageUnclipped, 15, 6, -2.0f, 2.0f);
  raw.Act(*model, obs.data(), 1, actions.data(), &choice);
  EXPECT_NEAR(actions[0], 1.0f, 1e-4);  // (31 - 29) / 2
}

TEST(SymmetryPolicy, CompositionAppliesLeftToRightAndMapsBackRightToLeft) {
  const std::string dir = testing::MakeTempDir();
  // critic: always prefers the transformed view (value = obs[14], which the swap sets to 1)
  std::vector<float> value_w(15, 0.0f);
  value_w[14] = 1.0f;
  std::vector<float> act_w(6 * 15, 0.0f);
  act_w[0 * 15 + 0] = 1.0f;  // a0 = obs[0]
  act_w[1 * 15 + 1] = 1.0f;  // a1 = obs[1]
  testing::SaveLinearModel(dir + "/m.pt", value_w, 0.0f, act_w, {0, 0, 0, 0, 0, 0});
  auto model = ActorCriticModel::Load(dir + "/m.pt", 15, 6);
  // swap: obs 0<->1 and 13<->14 (obs[13] = 1 moves to 14); action 0<->1 on the way back
  auto swap = MakeTransform("permutation", {{"obs_permutation", "1 0 2 3 4 5 6 7 8 9 10 11 12 14 13"},
                                            {"action_permutation", "1 0 2 3 4 5"}}, "swap");
  auto negate0 = MakeTransform("reflection", {{"obs_negate", "0"}, {"action_negate", "0"}}, "neg0");
  SymmetryPolicy policy({{"swap+neg0", {swap.get(), negate0.get()}}}, ChooseMode::kValue, 15, 6);
  std::vector<float> obs(15, 0.0f);
  obs[0] = 2.0f;
  obs[1] = 3.0f;
  obs[13] = 1.0f;
  std::vector<float> actions(6);
  StepChoice choice;
  policy.Act(*model, obs.data(), 1, actions.data(), &choice);
  ASSERT_EQ(choice.winner, 1);
  // view: swap -> (3, 2), then negate 0 -> (-3, 2); actor: a = (-3, 2)
  // back: undo neg0 first -> (3, 2), then undo swap -> (2, 3)
  EXPECT_FLOAT_EQ(actions[0], 2.0f);
  EXPECT_FLOAT_EQ(actions[1], 3.0f);
  // the other order gives another view: negate 0 -> (-2, 3), swap -> (3, -2)
  SymmetryPolicy reversed({{"neg0+swap", {negate0.get(), swap.get()}}}, ChooseMode::kValue, 15, 6);
  reversed.Act(*model, obs.data(), 1, actions.data(), &choice);
  // actor on (3, -2) -> a = (3, -2); undo swap -> (-2, 3); undo neg0 -> (2, 3)
  EXPECT_FLOAT_EQ(actions[0], 2.0f);
  EXPECT_FLOAT_EQ(actions[1], 3.0f);
}

TEST(SymmetryPolicy, WithNoCandidatesItIsTheBasePolicyStepForStep) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveRandomMlpModel(dir + "/mlp.pt", 7);
  auto model = ActorCriticModel::Load(dir + "/mlp.pt", 15, 6);
  EnvConfig env;
  env.episodes = 6;
  env.seed = 3;
  SymmetryPolicy base({}, ChooseMode::kValue, 15, 6);
  const auto results = EvaluateJob(*model, base, env);

  // the plain loop: act on the observation, step
  WidowXReachBatch sim(6);
  sim.ResetAll(3, 0);
  std::vector<std::vector<double>> starts(6, std::vector<double>(8));
  for (int i = 0; i < 6; ++i) sim.GetState(i, starts[i].data());
  std::vector<float> a(6 * 6), r(6);
  std::vector<double> returns(6, 0.0);
  std::vector<int> first_within_50mm(6, -1);
  for (int t = 0; t < kEpisodeSteps; ++t) {
    model->Act(sim.observations(), 6, a.data());
    sim.Step(a.data(), r.data());
    for (int i = 0; i < 6; ++i) {
      returns[i] += r[i];
      if (first_within_50mm[i] < 0 && sim.distance(i) <= 0.05) first_within_50mm[i] = t + 1;
    }
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(results[i].episode_return, returns[i]) << "episode " << i;
    EXPECT_EQ(results[i].metrics.at(1), sim.distance(i));  // final_distance
    EXPECT_EQ(results[i].wins, std::vector<int>{kEpisodeSteps});
    EXPECT_EQ(results[i].steps, kEpisodeSteps);
    EXPECT_EQ(results[i].start, starts[i]) << "q1..q5, goal xyz at the start of episode " << i;
    EXPECT_EQ(results[i].first_success_step, first_within_50mm[i]) << "episode " << i;
  }
}

TEST(SymmetryPolicy, ACandidateThatNeverWinsChangesNothing) {
  const std::string dir = testing::MakeTempDir();
  // critic ignores obs[1] and obs[9], so reflected views always tie
  testing::SaveScriptModel(dir + "/m.pt", R"(
def value(self, obs):
    return obs[:, 0] * 0.0 + obs[:, 2]

def act(self, obs):
    return torch.stack([obs[:, 3] * -20.0, obs[:, 5] * 20.0, obs[:, 5] * 20.0, obs[:, 4] * 0.0,
                        obs[:, 4] * 0.0, obs[:, 4] * 0.0], 1)
)");
  auto model = ActorCriticModel::Load(dir + "/m.pt", 15, 6);
  auto reflect = MakeTransform("reflection");
  EnvConfig env;
  env.episodes = 5;
  SymmetryPolicy base({}, ChooseMode::kValue, 15, 6);
  SymmetryPolicy with({{"reflect", {reflect.get()}}}, ChooseMode::kValue, 15, 6);
  const auto a = EvaluateJob(*model, base, env);
  const auto b = EvaluateJob(*model, with, env);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a[i].episode_return, b[i].episode_return);
    EXPECT_EQ(b[i].wins, (std::vector<int>{kEpisodeSteps, 0}));
  }
}

TEST(Evaluator, EpisodesArePairedAcrossPoliciesAndBatchSizes) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveRandomMlpModel(dir + "/mlp.pt", 1);
  auto model = ActorCriticModel::Load(dir + "/mlp.pt", 15, 6);
  auto rotate = MakeTransform("rotation");
  EnvConfig env;
  env.episodes = 7;
  WidowXReachOptions random_base;
  random_base.start = StartMode::kRandomBase;
  env.task = std::make_shared<const WidowXReachTask>(random_base);
  SymmetryPolicy policy({{"rotate", {rotate.get()}}}, ChooseMode::kValue, 15, 6);
  const auto all = EvaluateJob(*model, policy, env);
  env.batch = 3;  // batches of 3, 3 and 1
  const auto batched = EvaluateJob(*model, policy, env);
  ASSERT_EQ(batched.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(all[i].episode_return, batched[i].episode_return, 1e-4) << "episode " << i;
    EXPECT_EQ(batched[i].episode, i);
  }
}

TEST(Evaluator, StopsWhenAskedTo) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveRandomMlpModel(dir + "/mlp.pt", 1);
  auto model = ActorCriticModel::Load(dir + "/mlp.pt", 15, 6);
  SymmetryPolicy base({}, ChooseMode::kValue, 15, 6);
  std::atomic<bool> stop{true};
  EXPECT_THROW(EvaluateJob(*model, base, EnvConfig{}, &stop), Interrupted);
}

// The mixer's action map mixes components and reads obs[2]: a[i] - w a[i+1].
// Clipping only after mapping back (as the environment does) is wrong for it.
class MixingActionMap : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    std::vector<float> value_w(15, 0.0f), act_w(6 * 15, 0.0f);
    value_w[0] = 1.0f;  // the critic prefers the mixer's view (obs[0] + 1)
    testing::SaveLinearModel(dir_ + "/m.pt", value_w, 0.0f, act_w, {3, -1, 0, 0, 0, 0});
    model_ = ActorCriticModel::Load(dir_ + "/m.pt", 15, 6);
    mixer_ = MakeTransform("mixer");
    obs_.assign(15, 0.0f);
    obs_[2] = 0.5f;  // w
  }
  std::vector<float> Act(ChooseMode mode) {
    SymmetryPolicy policy({{"mixer", {mixer_.get()}}}, mode, 15, 6, kActionLow, kActionHigh);
    std::vector<float> actions(6);
    StepChoice choice;
    policy.Act(*model_, obs_.data(), 1, actions.data(), &choice);
    return actions;
  }
  std::string dir_;
  std::unique_ptr<ActorCriticModel> model_;
  std::unique_ptr<SymmetryTransform> mixer_;
  std::vector<float> obs_;
};

TEST_F(MixingActionMap, ValueModeClipsInTheViewsFrameThenMapsBackAndClipsAgain) {
  // view action (3, -1, 0, 0, 0, 0) -> clipped (2, -1, 0, 0, 0, 0) -> mapped (2.5, -1, 0, 0, 0, -1)
  // -> clipped (2, -1, 0, 0, 0, -1). Mapping the unclipped action gives a5 = -1.5 instead.
  EXPECT_THAT(Act(ChooseMode::kValue), ::testing::ElementsAre(2.0f, -1.0f, 0.0f, 0.0f, 0.0f, -1.0f));
}

TEST_F(MixingActionMap, AverageModeClipsEachViewTheSameWayUnclippedModeNot) {
  // identity (2, -1, 0, 0, 0, 0) and mixer (2, -1, 0, 0, 0, -1), averaged
  EXPECT_THAT(Act(ChooseMode::kAverage), ::testing::ElementsAre(2.0f, -1.0f, 0.0f, 0.0f, 0.0f, -0.5f));
  // raw: identity (3, -1, ...) and mixer (3.5, -1, 0, 0, 0, -1.5), averaged; the env clips
  EXPECT_THAT(Act(ChooseMode::kAverageUnclipped),
              ::testing::ElementsAre(3.25f, -1.0f, 0.0f, 0.0f, 0.0f, -0.75f));
}

TEST(Evaluator, AverageModesRecordNoWinsAndNoValueGap) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveRandomMlpModel(dir + "/mlp.pt", 2);
  auto model = ActorCriticModel::Load(dir + "/mlp.pt", 15, 6);
  auto rotate = MakeTransform("rotation");
  EnvConfig env;
  env.episodes = 2;
  SymmetryPolicy policy({{"rotate", {rotate.get()}}}, ChooseMode::kAverage, 15, 6, kActionLow, kActionHigh);
  for (const auto& e : EvaluateJob(*model, policy, env)) {
    EXPECT_TRUE(e.wins.empty());
    EXPECT_TRUE(std::isnan(e.mean_value_gap));
  }
}

TEST(Evaluator, ANanActionNamesTheModelPolicyEpisodeAndStep) {
  const std::string dir = testing::MakeTempDir();
  // finite on the loader's all-zero check batch, NaN once the arm has moved
  testing::SaveScriptModel(dir + "/nan.pt", R"(
def value(self, obs):
    return obs[:, 0] * 0.0

def act(self, obs):
    return torch.sqrt(0.0 - torch.abs(obs[:, 0:6]))
)");
  auto model = ActorCriticModel::Load(dir + "/nan.pt", 15, 6);
  SymmetryPolicy base({}, ChooseMode::kValue, 15, 6, kActionLow, kActionHigh);
  base.set_name("base");
  EnvConfig env;
  env.episodes = 1;
  try {
    EvaluateJob(*model, base, env);
    FAIL() << "a NaN action was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(::testing::HasSubstr("policy 'base', episode 0, step 0: "),
                                           ::testing::HasSubstr(dir + "/nan.pt"),
                                           ::testing::HasSubstr("NaN")));
  }
  // a plugin that writes NaN: named by the loader, placed by the evaluator
  auto faulty = MakeTransform("faulty", {{"nan", "action"}}, "bad");
  testing::SaveLinearModel(dir + "/m.pt", std::vector<float>(15, 0.0f), 1.0f, std::vector<float>(90, 0.0f),
                           {0, 0, 0, 0, 0, 0});
  auto fine = ActorCriticModel::Load(dir + "/m.pt", 15, 6);
  SymmetryPolicy bad({{"bad", {faulty.get()}}}, ChooseMode::kAverage, 15, 6, kActionLow, kActionHigh);
  bad.set_name("with_bad");
  env.episodes = 3;
  env.batch = 1;
  try {
    EvaluateJob(*fine, bad, env);
    FAIL() << "a NaN action was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(::testing::HasSubstr("policy 'with_bad', episode 0, step 0: "),
                                           ::testing::HasSubstr("plugin 'bad'")));
  }
}

// Real episodes of a shipped trained model against an independent step loop:
// min distance over the steps, final distance, and success = min within 50 mm
// (some of these episodes come within 50 mm and end outside it).
TEST(Evaluator, SuccessAndDistancesOfRealEpisodesMatchAPlainStepLoop) {
  const std::string file = SYMX_SOURCE_DIR "/models/exp1/a2c_seed002.pt";
  auto model = ActorCriticModel::Load(file, 15, 6);
  EnvConfig env;
  env.episodes = 20;
  env.seed = 1000;  // Experiment 1's episodes
  env.batch = 1;    // one row per call in both loops: the same numbers to the bit
  SymmetryPolicy base({}, ChooseMode::kValue, 15, 6, kActionLow, kActionHigh);
  const auto results = EvaluateJob(*model, base, env);
  ASSERT_EQ(results.size(), 20u);
  int successes = 0, passed_by = 0;
  for (int k = 0; k < 20; ++k) {
    WidowXReachBatch sim(1);
    sim.Reset(0, 1000, k);
    std::vector<float> a(6);
    float reward = 0;
    double min_distance = std::numeric_limits<double>::infinity(), ret = 0;
    for (int t = 0; t < kEpisodeSteps; ++t) {
      model->Act(sim.observation(0), 1, a.data());
      sim.Step(a.data(), &reward);
      ret += reward;
      min_distance = std::min(min_distance, sim.distance(0));
    }
    const bool success = min_distance <= 0.05;
    ASSERT_EQ(results[k].metrics.size(), 2u);
    EXPECT_EQ(results[k].metrics[0], min_distance) << "episode " << k;  // min_distance
    EXPECT_EQ(results[k].metrics[1], sim.distance(0)) << "episode " << k;  // final_distance
    EXPECT_EQ(results[k].success, success) << "episode " << k;
    EXPECT_EQ(results[k].episode_return, ret) << "episode " << k;
    successes += success;
    passed_by += success && sim.distance(0) > 0.05;
  }
  // the data can tell success from "ends within 50 mm", and success from failure
  EXPECT_GT(passed_by, 0);
  EXPECT_GT(successes, passed_by);
  EXPECT_LT(successes, 20);
}

}  // namespace
}  // namespace symx
