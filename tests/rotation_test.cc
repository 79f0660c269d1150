// Regression tests of plugins/rotation against the spec's formulas.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "plugin_fixture.h"
#include "symx/envs/widowx_reach.h"

namespace symx {
namespace {

using testing::Act;
using testing::MakeTransform;
using testing::Obs;

std::vector<float> EnvObs(const double* q, const double* goal) {
  WidowXReachBatch env(1);
  env.SetState(0, q, goal);
  return std::vector<float>(env.observation(0), env.observation(0) + kObsDim);
}

TEST(RotationPlugin, RotatesTheThreeVectorsByMinusQ1AndZeroesIt) {
  auto t = MakeTransform("rotation");
  EXPECT_FALSE(t->claims_involution());
  const double theta = 0.7;
  const std::vector<float> o = {0.1f, 0.2f, 0.3f, -0.4f, 0.5f, -0.6f, 0.07f, -0.08f,
                                0.29f, static_cast<float>(theta), -1.2f, 1.0f, -1.3f, 0.25f, 0.0f};
  const auto m = Obs(*t, o);
  const double c = std::cos(-theta), s = std::sin(-theta);
  for (int v : {0, 3, 6}) {
    EXPECT_NEAR(m[v], c * o[v] - s * o[v + 1], 1e-6) << "index " << v;
    EXPECT_NEAR(m[v + 1], s * o[v] + c * o[v + 1], 1e-6) << "index " << v + 1;
    EXPECT_EQ(m[v + 2], o[v + 2]) << "z untouched at " << v + 2;
  }
  EXPECT_EQ(m[9], 0.0f);
  for (int i = 10; i < 15; ++i) EXPECT_EQ(m[i], o[i]) << "index " << i;
  EXPECT_EQ(Act(*t, o, {1, -2, 0.5f, 0, 2, -1}), (std::vector<float>{1, -2, 0.5f, 0, 2, -1}));
}

TEST(RotationPlugin, KeepsTheEeGoalDistanceAndMatchesTheRotatedState) {
  auto t = MakeTransform("rotation");
  const double theta = -2.1;
  const double q[kNumJoints] = {theta, -0.8, 0.9, -0.5, 0.2};
  const double goal[3] = {-0.15, 0.09, 0.33};
  const auto o = EnvObs(q, goal);
  const auto m = Obs(*t, o);
  EXPECT_NEAR(std::hypot(m[3], m[4], m[5]), std::hypot(o[3], o[4], o[5]), 1e-6);
  // the rotated observation is the one of the state with q1 = 0 and the goal rotated by -theta
  const double q0[kNumJoints] = {0.0, -0.8, 0.9, -0.5, 0.2};
  const double goal_r[3] = {std::cos(-theta) * goal[0] - std::sin(-theta) * goal[1],
                            std::sin(-theta) * goal[0] + std::cos(-theta) * goal[1], goal[2]};
  const auto expected = EnvObs(q0, goal_r);
  for (int i = 0; i < kObsDim; ++i) EXPECT_NEAR(m[i], expected[i], 1e-5) << "index " << i;
}

TEST(RotationPlugin, FixedAnglesComposeToTheIdentity) {
  auto r90 = MakeTransform("rotation", {{"angle_deg", "90"}}, "r90");
  const double q[kNumJoints] = {0.4, -0.8, 0.9, -0.5, 0.2};
  const double goal[3] = {0.1, -0.05, 0.3};
  const auto o = EnvObs(q, goal);
  const auto once = Obs(*r90, o);
  EXPECT_NEAR(once[9], 0.4 + M_PI / 2, 1e-6);
  EXPECT_NEAR(once[6], -o[7], 1e-6);  // goal (x, y) -> (-y, x)
  EXPECT_NEAR(once[7], o[6], 1e-6);
  const auto four = Obs(*r90, Obs(*r90, Obs(*r90, once)));
  for (int i = 0; i < kObsDim; ++i) EXPECT_NEAR(four[i], o[i], 1e-5) << "index " << i;

  // 180 degrees wraps q1 into [-pi, pi)
  auto r180 = MakeTransform("rotation", {{"angle_deg", "180"}}, "r180");
  EXPECT_NEAR(Obs(*r180, o)[9], 0.4 - M_PI, 1e-6);
}

TEST(RotationPlugin, IndexLayoutIsConfigurable) {
  auto t = MakeTransform("rotation", {{"vectors", "3"}, {"angle_index", "12"}});
  std::vector<float> o(15, 0.0f);
  o[0] = 1.0f;  // not listed: untouched
  o[3] = 1.0f;
  o[12] = static_cast<float>(M_PI / 2);
  const auto m = Obs(*t, o);
  EXPECT_EQ(m[0], 1.0f);
  EXPECT_NEAR(m[3], 0.0, 1e-6);
  EXPECT_NEAR(m[4], -1.0, 1e-6);
  EXPECT_EQ(m[12], 0.0f);
}

TEST(RotationPlugin, RejectsLayoutsThatDoNotFit) {
  EXPECT_THROW(MakeTransform("rotation", {{"vectors", "13"}}), PluginError);
  EXPECT_THROW(MakeTransform("rotation", {{"vectors", "0 1"}}), PluginError);  // overlapping
  EXPECT_THROW(MakeTransform("rotation", {{"angle_index", "20"}}), PluginError);
  EXPECT_THROW(MakeTransform("rotation", {{"angle_deg", "ninety"}}), PluginError);
}

}  // namespace
}  // namespace symx
