// Regression tests of plugins/reflection against the spec's formulas.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "plugin_fixture.h"
#include "symx/envs/widowx_reach.h"

namespace symx {
namespace {

using testing::Act;
using testing::MakeTransform;
using testing::Obs;

const std::vector<float> kObs = {0.1f, 0.2f, 0.3f, -0.4f, 0.5f, -0.6f, 0.07f, -0.08f,
                                 0.29f, 0.4f, -1.2f, 1.0f, -1.3f, 0.25f, 0.0f};

// Plugins carry no task's layout: without indices they refuse to load, naming
// the parameter (widowx_reach's presets hold the paper's indices).
TEST(ReflectionPlugin, HasNoDefaultIndices) {
  for (const char* library : {"reflection", "rotation"}) {
    const auto lib = PluginLibrary::Open(library, {SYMX_TEST_PLUGIN_DIR, SYMX_PLUGIN_BUILD_DIR});
    try {
      SymmetryTransform t(library, lib, {}, 15, 6);
      FAIL() << library << " loaded without indices";
    } catch (const PluginError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("is required"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr(std::string(library) == "reflection" ? "'obs_negate'" : "'vectors'"));
    }
  }
}

TEST(ReflectionPlugin, PaperPresetNegatesYAndQ1AndActionZero) {
  auto t = MakeTransform("reflection");
  EXPECT_TRUE(t->claims_involution());
  const std::vector<float> expected = {0.1f, -0.2f, 0.3f, -0.4f, -0.5f, -0.6f, 0.07f, 0.08f,
                                       0.29f, -0.4f, -1.2f, 1.0f, -1.3f, 0.25f, 0.0f};
  EXPECT_EQ(Obs(*t, kObs), expected);
  EXPECT_EQ(Act(*t, kObs, {1, 2, 3, 4, 5, 6}), (std::vector<float>{-1, 2, 3, 4, 5, 6}));
}

TEST(ReflectionPlugin, FullMirrorAlsoNegatesQ5AndAction4) {
  auto t = MakeTransform("reflection", {{"obs_negate", "1 4 7 9 13"}, {"action_negate", "0 4"}});
  const auto out = Obs(*t, kObs);
  EXPECT_EQ(out[13], -0.25f);
  EXPECT_EQ(out[9], -0.4f);
  EXPECT_EQ(Act(*t, kObs, {1, 2, 3, 4, 5, 6}), (std::vector<float>{-1, 2, 3, 4, -5, 6}));
}

TEST(ReflectionPlugin, IsAnInvolutionOnObservationsAndActions) {
  auto t = MakeTransform("reflection");
  std::vector<float> batch = kObs;
  batch.insert(batch.end(), kObs.rbegin(), kObs.rend());  // two rows
  EXPECT_EQ(Obs(*t, Obs(*t, batch)), batch);
  const std::vector<float> a = {0.3f, -1.0f, 2.0f, 0.0f, 1.5f, -0.2f};
  EXPECT_EQ(Act(*t, kObs, Act(*t, kObs, a)), a);
}

TEST(ReflectionPlugin, MirroredStateIsOneTheEnvironmentProduces) {
  // reflect the state itself (q1 -> -q1, goal y -> -y) and compare observations
  WidowXReachBatch env(2);
  const double q[kNumJoints] = {0.6, -0.9, 1.1, -0.4, 0.3};
  const double goal[3] = {0.12, 0.07, 0.31};
  const double q_m[kNumJoints] = {-0.6, -0.9, 1.1, -0.4, 0.3};
  const double goal_m[3] = {0.12, -0.07, 0.31};
  env.SetState(0, q, goal);
  env.SetState(1, q_m, goal_m);
  auto t = MakeTransform("reflection");
  const std::vector<float> o(env.observation(0), env.observation(0) + kObsDim);
  const auto mirrored = Obs(*t, o);
  for (int i = 0; i < kObsDim; ++i) EXPECT_NEAR(mirrored[i], env.observation(1)[i], 1e-6) << "index " << i;
}

TEST(ReflectionPlugin, RejectsIndicesOutsideTheDimensions) {
  EXPECT_THROW(MakeTransform("reflection", {{"action_negate", "6"}}), PluginError);
  EXPECT_THROW(MakeTransform("reflection", {{"obs_negate", "1 1"}}), PluginError);
}

}  // namespace
}  // namespace symx
