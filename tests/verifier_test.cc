// symx verify: the paper's symmetries pass, the rotation breaks down at the
// joint clip, and a wrong transform is rejected naming its worst index.
#include "symx/runtime/verifier.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "plugin_fixture.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
using testing::MakeTransform;

VerifyOptions Small() {
  VerifyOptions o;
  o.states = 300;
  o.clip_states = 200;
  return o;
}

const CheckResult& Check(const std::vector<CheckResult>& checks, const std::string& name) {
  for (const auto& c : checks) {
    if (c.name == name) return c;
  }
  throw std::runtime_error("no check " + name);
}

TEST(Verifier, AcceptsThePapersReflectionAndTheFullMirror) {
  auto paper = MakeTransform("reflection");
  auto full = MakeTransform("reflection", {{"obs_negate", "1 4 7 9 13"}, {"action_negate", "0 4"}});
  for (const auto* t : {paper.get(), full.get()}) {
    const VerifyReport r = VerifySymmetry("reflection", {t}, Small());
    EXPECT_TRUE(r.passed) << FormatReport(r, Small());
    EXPECT_EQ(Check(r.interior, "involution").within, 300);
    // reflection is exact at the clip too: the clip is symmetric
    for (const auto& c : r.near_clip) EXPECT_EQ(c.within, c.states) << c.name;
  }
}

TEST(Verifier, AcceptsTheRotationAwayFromTheClipAndShowsItsBreakdownNearIt) {
  auto rotation = MakeTransform("rotation");
  const VerifyReport r = VerifySymmetry("rotate_base", {rotation.get()}, Small());
  EXPECT_TRUE(r.passed) << FormatReport(r, Small());
  EXPECT_TRUE(r.state_dependent);
  const CheckResult& eq = Check(r.near_clip, "equivariance");
  EXPECT_LT(eq.within, eq.states);
  EXPECT_GT(eq.max_residual, 1e-3);
  EXPECT_EQ(eq.worst_index, 9) << "the base angle is where the clip bites";
  EXPECT_LT(Check(r.near_clip, "reward").within, eq.states);
  EXPECT_THAT(FormatReport(r, Small()), HasSubstr("near the +-3.2 joint clip"));
}

TEST(Verifier, RejectsNegatingXNamingTheWorstIndex) {
  auto wrong = MakeTransform("mirror_x", {{"indices", "0 3 6"}});
  const VerifyReport r = VerifySymmetry("mirror_x", {wrong.get()}, Small());
  EXPECT_FALSE(r.passed);
  const CheckResult& real = Check(r.interior, "realizable");
  EXPECT_LT(real.within, real.states / 10);
  EXPECT_TRUE(real.worst_index == 0 || real.worst_index == 3) << real.worst_index;
  const std::string text = FormatReport(r, Small());
  EXPECT_THAT(text, HasSubstr("mirror_x: FAIL"));
  EXPECT_THAT(text, HasSubstr("worst realizable state"));
  EXPECT_THAT(text, ::testing::ContainsRegex("at obs\\[[03]\\] ee-(shoulder|goal) x"));
}

TEST(Verifier, RejectsAReflectionThatForgetsTheAction) {
  // mirrors the state but not the action: realizable, yet the dynamics do not commute
  auto half = MakeTransform("reflection", {{"action_negate", ""}});
  const VerifyReport r = VerifySymmetry("half", {half.get()}, Small());
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(Check(r.interior, "realizable").within, 300);
  const CheckResult& eq = Check(r.interior, "equivariance");
  EXPECT_EQ(eq.worst_index, 9);
}

TEST(Verifier, ChecksCompositionsAsOneTransform) {
  auto rotation = MakeTransform("rotation");
  auto reflection = MakeTransform("reflection");
  const VerifyReport r = VerifySymmetry("rotate+reflect", {rotation.get(), reflection.get()}, Small());
  EXPECT_TRUE(r.passed) << FormatReport(r, Small());
  auto data = MakeTransform("permutation", {{"obs_signs", "1 -1 1 1 -1 1 1 -1 1 -1 1 1 1 1 1"},
                                            {"action_signs", "-1 1 1 1 1 1"}});
  EXPECT_TRUE(VerifySymmetry("as_data", {data.get()}, Small()).passed);
}

}  // namespace
}  // namespace symx
