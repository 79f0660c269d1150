// symx verify: the paper's symmetries pass, the rotation breaks down at the
// joint clip, a wrong transform is rejected naming its worst index, a batch
// bug that single-row calls cannot show is caught, and views that leave the
// task's distribution are reported apart from equivariance.
#include "symx/runtime/verifier.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "plugin_fixture.h"
#include "symx/envs/task_registry.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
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

const CheckResult& Batch(const VerifyReport& r) { return Check(r.interior, "batch consistency"); }

TEST(Verifier, ShippedPluginsAreBatchConsistentOnEveryBatchSize) {
  VerifyOptions o = Small();
  o.run_batch = 250;
  EXPECT_EQ(VerifyBatchSizes(o), (std::vector<int>{1, 7, 13, 250}));
  auto rotation = MakeTransform("rotation");
  auto reflection = MakeTransform("reflection");
  const VerifyReport r = VerifySymmetry("rotate+reflect", {rotation.get(), reflection.get()}, o);
  EXPECT_TRUE(r.passed) << FormatReport(r, o);
  // per size: each link's transform_obs and transform_action, the rotation's
  // transform_obs_with, and the chain's forward and action maps
  EXPECT_EQ(Batch(r).states, (1 + 7 + 13 + 250) * 7);
  EXPECT_EQ(Batch(r).within, Batch(r).states);
  EXPECT_EQ(Batch(r).max_residual, 0.0) << "row by row and batched agree bitwise here";
}

// each bug passes every single-row check and must fail batch consistency, naming the call, size and row
TEST(Verifier, RejectsAPluginThatIgnoresTheRowOffset) {
  auto row0 = MakeTransform("batch_bugs", {{"bug", "row0"}}, "row0");
  const VerifyReport r = VerifySymmetry("row0", {row0.get()}, Small());
  EXPECT_FALSE(r.passed);
  for (const char* name : {"realizable", "equivariance", "reward"}) {
    EXPECT_EQ(Check(r.interior, name).within, 300) << name << ": single rows are right";
  }
  EXPECT_LT(Batch(r).within, Batch(r).states);
  const std::string text = FormatReport(r, Small());
  EXPECT_THAT(text, HasSubstr("row0: FAIL"));
  EXPECT_THAT(text, ::testing::ContainsRegex(
                        "worst batch consistency row: transform_obs of 'row0' on a batch of [0-9]+ shuffled rows: "
                        "row [1-9][0-9]* differs from its single-row result"));
}

TEST(Verifier, RejectsAnActionMapThatWritesOnlyTheFirstRow) {
  auto first = MakeTransform("batch_bugs", {{"bug", "first_row"}}, "first_row");
  const VerifyReport r = VerifySymmetry("first_row", {first.get()}, Small());
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(Check(r.interior, "equivariance").within, 300);
  EXPECT_GE(Batch(r).worst_index, kObsDim) << "an action index";
  EXPECT_THAT(Batch(r).worst_detail, HasSubstr("transform_action of 'first_row' on a batch of"));
  EXPECT_THAT(FormatReport(r, Small()), HasSubstr("at action["));
}

TEST(Verifier, RejectsAPluginThatWritesNanIntoOneRowOfABatch) {
  auto nan = MakeTransform("batch_bugs", {{"bug", "nan_row"}}, "nan_row");
  VerifyOptions o = Small();
  o.run_batch = 7;  // sizes 1, 7, 13
  const VerifyReport r = VerifySymmetry("nan_row", {nan.get()}, o);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(Check(r.interior, "realizable").within, 300);
  const CheckResult& b = Batch(r);
  EXPECT_FALSE(std::isfinite(b.max_residual));
  // the first failing call names itself: the batch of 7 rows, NaN at its middle row 3
  EXPECT_THAT(b.worst_detail, HasSubstr("transform_obs of 'nan_row' on a batch of 7 shuffled rows"));
  EXPECT_THAT(b.worst_detail, HasSubstr("row 3"));
  EXPECT_THAT(FormatReport(r, o), HasSubstr("nan_row: FAIL"));
}

TEST(Verifier, ZeroNearClipStatesSkipsThatCheck) {
  VerifyOptions o = Small();
  o.clip_states = 0;
  auto rotation = MakeTransform("rotation");
  const VerifyReport r = VerifySymmetry("rotate_base", {rotation.get()}, o);
  EXPECT_TRUE(r.passed);
  EXPECT_TRUE(r.near_clip.empty());
  EXPECT_THAT(FormatReport(r, o), HasSubstr("near the +-3.2 joint clip: skipped (--clip-states 0)"));
  EXPECT_THAT(ReportJson(r, o.task->spec()), HasSubstr("\"name\": \"near the +-3.2 joint clip\", \"judged\": false, \"skipped\": true"));
}

TEST(Verifier, ReportsViewsOutsideTheGoalBoxApartFromEquivariance) {
  auto reflection = MakeTransform("reflection");
  auto rotation = MakeTransform("rotation");
  auto turn = MakeTransform("turn_to");
  const VerifyReport kept = VerifySymmetry("reflect_y", {reflection.get()}, Small());
  EXPECT_EQ(Check(kept.interior, "in distribution").within, 300) << "the goal box is symmetric in y";
  for (const auto* t : {rotation.get(), turn.get()}) {
    const VerifyReport r = VerifySymmetry(t->name(), {t}, Small());
    EXPECT_TRUE(r.passed) << "exact, so it passes: " << FormatReport(r, Small());
    const CheckResult& in = Check(r.interior, "in distribution");
    EXPECT_FALSE(in.judged);
    EXPECT_LT(in.within, 270) << t->name() << ": many turned goals leave the box";
    EXPECT_TRUE(in.worst_index == 6 || in.worst_index == 7) << in.worst_index;  // goal x or y
    const std::string text = FormatReport(r, Small());
    EXPECT_THAT(text, HasSubstr("views outside the task's distribution"));
    EXPECT_THAT(text, ::testing::ContainsRegex("in distribution +[0-9]+/300 .*obs\\[[67]\\] goal [xy]  \\(WARNING, not judged\\)"));
    VerifyOptions strict = Small();
    strict.judge_distribution = true;
    const VerifyReport judged = VerifySymmetry(t->name(), {t}, strict);
    EXPECT_FALSE(judged.passed) << "--require-in-distribution judges it";
    EXPECT_THAT(FormatReport(judged, strict), HasSubstr("worst in distribution state"));
  }
  // turn_to's goals leave the box, but not its equivariance
  const VerifyReport r = VerifySymmetry("turn_to", {turn.get()}, Small());
  EXPECT_EQ(Check(r.interior, "equivariance").within, 300);
  EXPECT_EQ(Check(r.interior, "realizable").within, 300);
}

TEST(Verifier, ChecksTheTasksOwnStartStates) {
  auto reflection = MakeTransform("reflection");
  auto rotation = MakeTransform("rotation");
  WidowXReachOptions random_options;
  random_options.start = StartMode::kRandomBase;
  const auto fixed = std::make_shared<const WidowXReachTask>();
  const auto random_base = std::make_shared<const WidowXReachTask>(random_options);
  const TaskStateSet fixed_starts = StartStates(*fixed, 3, 50), random_starts = StartStates(*random_base, 3, 50);
  ASSERT_EQ(fixed_starts.states.size(), 50u);
  EXPECT_EQ(fixed_starts.states[0].state[0], kStartPose[0]);  // q1
  EXPECT_NE(random_starts.states[0].state[0], random_starts.states[1].state[0]);
  VerifyOptions o = Small();
  o.clip_states = 0;

  // the reflection of a fixed start has q1 = -0.0153: no start the fixed reset produces
  VerifyReport r = VerifySymmetry("reflect_y", {reflection.get()}, o, {fixed_starts});
  ASSERT_EQ(r.task_sets.size(), 1u);
  EXPECT_TRUE(r.passed) << FormatReport(r, o);
  EXPECT_EQ(Check(r.task_sets[0].checks, "equivariance").within, 50);
  const CheckResult& start = Check(r.task_sets[0].checks, "in distribution");
  EXPECT_EQ(start.within, 0);
  EXPECT_EQ(start.worst_index, 9);
  EXPECT_NEAR(start.max_residual, 2 * kStartPose[0], 1e-6);
  EXPECT_THAT(FormatReport(r, o), HasSubstr("start states (fixed, seed 3, episodes 0-49)"));
  // with random_base over [-pi, pi] it is one
  o.task = random_base;
  r = VerifySymmetry("reflect_y", {reflection.get()}, o, {random_starts});
  EXPECT_EQ(Check(r.task_sets[0].checks, "in distribution").within, 50);
  // the rotation turns every random_base start to q1 = 0, a start of that reset, but its goals leave the box
  r = VerifySymmetry("rotate_base", {rotation.get()}, o, {random_starts});
  EXPECT_TRUE(r.passed);
  const CheckResult& rot = Check(r.task_sets[0].checks, "in distribution");
  EXPECT_LT(rot.within, 50);
  EXPECT_TRUE(rot.worst_index == 6 || rot.worst_index == 7) << rot.worst_index;
  // a wrong transform fails on the start states too, where it is judged
  auto wrong = MakeTransform("mirror_x", {{"indices", "0 3 6"}});
  r = VerifySymmetry("mirror_x", {wrong.get()}, o, {random_starts});
  EXPECT_LT(Check(r.task_sets[0].checks, "realizable").within, 50);
  EXPECT_THAT(FormatReport(r, o), HasSubstr("worst realizable state (start states (random_base"));
}

// --- several consecutive steps (VerifyOptions::steps) ---

// a plugin for pendulum (3 observations, 1 action) through the real loader
std::unique_ptr<SymmetryTransform> PendulumTransform(const std::string& library,
                                                     const std::vector<std::pair<std::string, std::string>>& params) {
  return std::make_unique<SymmetryTransform>(
      library, PluginLibrary::Open(library, {SYMX_TEST_PLUGIN_DIR, SYMX_PLUGIN_BUILD_DIR}), params, 3, 1);
}

VerifyOptions Pendulum(int steps) {
  VerifyOptions o;
  o.states = 300;
  o.clip_states = 100;
  o.steps = steps;
  o.task = MakeTask("pendulum");
  return o;
}

TEST(VerifierSteps, OneStepIsTodaysCheckAndReportsNoStep) {
  auto paper = MakeTransform("reflection");
  VerifyOptions one = Small();
  one.steps = 1;
  const VerifyReport r = VerifySymmetry("reflection", {paper.get()}, one);
  EXPECT_EQ(Check(r.interior, "equivariance").worst_step, -1);
  EXPECT_THAT(FormatReport(r, one), Not(HasSubstr("(step ")));
  EXPECT_THAT(FormatReport(r, one), Not(HasSubstr("steps from each state")));
  EXPECT_THAT(ReportJson(r, one.task->spec()), Not(HasSubstr("worst_step")));
  EXPECT_THAT(VerifyJson("c.yaml", one, {r}, 0), Not(HasSubstr("\"steps\"")));
}

TEST(VerifierSteps, TheShippedWidowXSymmetriesHoldOverTenSteps) {
  VerifyOptions ten = Small();
  ten.steps = 10;
  auto paper = MakeTransform("reflection");
  auto full = MakeTransform("reflection", {{"obs_negate", "1 4 7 9 13"}, {"action_negate", "0 4"}});
  auto rotation = MakeTransform("rotation");
  for (const auto* t : {paper.get(), full.get(), rotation.get()}) {
    const VerifyReport r = VerifySymmetry(t->name(), {t}, ten);
    EXPECT_TRUE(r.passed) << FormatReport(r, ten);
    const CheckResult& eq = Check(r.interior, "equivariance");
    EXPECT_GE(eq.worst_step, 1);
    EXPECT_LE(eq.worst_step, 10);
    EXPECT_THAT(FormatReport(r, ten), HasSubstr("10 steps from each state"));
    EXPECT_THAT(ReportJson(r, ten.task->spec()), HasSubstr("\"worst_step\": "));
  }
  // the rotation's q1 drifts toward the clip over many steps: the run stops
  // before a step where the clip may bite, so interior states still pass
  VerifyOptions many = Small();
  many.steps = 60;
  EXPECT_TRUE(VerifySymmetry("rotation", {rotation.get()}, many).passed);
}

TEST(VerifierSteps, PendulumReflectionHoldsOverTwentyStepsVelocitiesIncluded) {
  auto reflect = PendulumTransform("reflection", {{"obs_negate", "1 2"}, {"action_negate", "0"}});
  const VerifyReport r = VerifySymmetry("reflect", {reflect.get()}, Pendulum(20));
  EXPECT_TRUE(r.passed) << FormatReport(r, Pendulum(20));
}

TEST(VerifierSteps, CatchesAWrongVelocitySignOnPendulumAtTheVelocity) {
  // theta negated, thetadot kept: a reflection that forgets the velocity
  auto wrong = PendulumTransform("permutation", {{"obs_signs", "1 -1 1"}, {"action_signs", "-1"}});
  for (int steps : {1, 5}) {
    const VerifyReport r = VerifySymmetry("no_velocity", {wrong.get()}, Pendulum(steps));
    EXPECT_FALSE(r.passed) << steps;
    EXPECT_EQ(Check(r.interior, "realizable").within, 300) << "every (theta, thetadot) is a state";
    const CheckResult& eq = Check(r.interior, "equivariance");
    EXPECT_LT(eq.within, 300);
    EXPECT_EQ(eq.worst_index, 2) << "obs[2] thetadot";
  }
}

TEST(VerifierSteps, ATransformRightForOneStepButWrongOverSeveralFailsOnlyWithSteps) {
  // a reflection about an axis tilted by 1e-5 rad: one step shows ~1e-5, inside
  // the tolerance; the upright pendulum's instability grows it past 1e-4
  auto tilted = PendulumTransform("tilted_reflection", {});
  const VerifyReport one = VerifySymmetry("tilted", {tilted.get()}, Pendulum(1));
  EXPECT_TRUE(one.passed) << FormatReport(one, Pendulum(1));
  const VerifyReport twenty = VerifySymmetry("tilted", {tilted.get()}, Pendulum(20));
  EXPECT_FALSE(twenty.passed);
  const CheckResult& eq = Check(twenty.interior, "equivariance");
  EXPECT_LT(eq.within, 300);
  EXPECT_GT(eq.worst_step, 1);
  EXPECT_THAT(FormatReport(twenty, Pendulum(20)), HasSubstr("(step " + std::to_string(eq.worst_step) + ")"));
}

}  // namespace
}  // namespace symx
