// Regression tests of plugins/permutation (signed permutations as data).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "plugin_fixture.h"

namespace symx {
namespace {

using testing::Act;
using testing::MakeTransform;
using testing::Obs;

std::vector<float> Iota() {
  std::vector<float> o(15);
  for (int i = 0; i < 15; ++i) o[i] = static_cast<float>(i + 1);
  return o;
}

TEST(PermutationPlugin, DefaultsAreTheIdentity) {
  auto t = MakeTransform("permutation");
  EXPECT_EQ(Obs(*t, Iota()), Iota());
  EXPECT_EQ(Act(*t, Iota(), {1, 2, 3, 4, 5, 6}), (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(PermutationPlugin, ReproducesThePapersReflectionAsData) {
  auto data = MakeTransform("permutation", {{"obs_signs", "1 -1 1 1 -1 1 1 -1 1 -1 1 1 1 1 1"},
                                            {"action_signs", "-1 1 1 1 1 1"}});
  auto reflection = MakeTransform("reflection");
  const std::vector<float> o = {0.1f, 0.2f, 0.3f, -0.4f, 0.5f, -0.6f, 0.07f, -0.08f,
                                0.29f, 0.4f, -1.2f, 1.0f, -1.3f, 0.25f, 0.0f};
  EXPECT_EQ(Obs(*data, o), Obs(*reflection, o));
  EXPECT_EQ(Act(*data, o, {1, 2, 3, 4, 5, 6}), Act(*reflection, o, {1, 2, 3, 4, 5, 6}));
}

TEST(PermutationPlugin, PermutesAndSigns) {
  auto t = MakeTransform("permutation", {{"obs_permutation", "1 0 2 3 4 5 6 7 8 9 10 11 12 14 13"},
                                         {"action_permutation", "5 4 3 2 1 0"},
                                         {"action_signs", "1 1 1 1 1 -1"}});
  const auto out = Obs(*t, Iota());
  EXPECT_EQ(out[0], 2.0f);
  EXPECT_EQ(out[1], 1.0f);
  EXPECT_EQ(out[13], 15.0f);
  EXPECT_EQ(out[14], 14.0f);
  EXPECT_EQ(Act(*t, Iota(), {1, 2, 3, 4, 5, 6}), (std::vector<float>{6, 5, 4, 3, 2, -1}));
}

TEST(PermutationPlugin, RejectsWhatIsNotASignedPermutation) {
  EXPECT_THROW(MakeTransform("permutation", {{"action_permutation", "0 1 2"}}), PluginError);      // length
  EXPECT_THROW(MakeTransform("permutation", {{"action_permutation", "0 0 2 3 4 5"}}), PluginError);  // repeat
  EXPECT_THROW(MakeTransform("permutation", {{"action_permutation", "0 1 2 3 4 6"}}), PluginError);  // range
  EXPECT_THROW(MakeTransform("permutation", {{"action_signs", "1 1 1 1 1 0.5"}}), PluginError);
}

}  // namespace
}  // namespace symx
