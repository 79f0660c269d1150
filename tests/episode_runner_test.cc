// The one episode loop (envs/episode_runner.h) that symx run and the trainer's
// evaluation share: episodes that the task ends early (point_mass with
// terminate: true) stop counting at their end, whatever the other slots do,
// and a slot's tally does not depend on the batch it ran in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "symx/envs/episode_runner.h"
#include "symx/envs/task_registry.h"

namespace symx {
namespace {

// steps straight toward the goal: a = clamp((g - p) / 0.05), obs 2-3 are g - p
ActFn Greedy(const TaskBatch& batch) {
  return [&batch](int, const LiveSlots& live, float* actions) {
    for (int i = 0; i < batch.num_envs(); ++i) {
      const float* o = batch.observations() + i * 6;
      for (int j = 0; j < 2; ++j) {
        actions[i * 2 + j] = live[i] ? std::clamp(o[2 + j] / 0.05f, -1.0f, 1.0f) : NAN;
      }
    }
  };
}

// slot i: start at the origin, goal at (goals[i], 0)
std::vector<EpisodeTally> Play(const Task& task, const std::vector<double>& goals,
                               std::vector<LiveSlots>* trace = nullptr) {
  auto batch = task.MakeBatch(static_cast<int>(goals.size()));
  for (size_t i = 0; i < goals.size(); ++i) {
    const double s[4] = {0.0, 0.0, goals[i], 0.0};
    batch->SetState(static_cast<int>(i), s);
  }
  return PlayEpisodes(*batch, task.spec(), Greedy(*batch), [trace](int, const float*, const LiveSlots& live) {
    if (trace) trace->push_back(live);
  });
}

TEST(PlayEpisodes, EndsEachEpisodeWhereTheTaskEndsIt) {
  const auto task = MakeTask("point_mass", {{"terminate", "true"}});
  std::vector<LiveSlots> trace;
  // 0.12: d = 0.07, 0.02 (at the goal after 2 steps); 0.62: after 12 steps
  const std::vector<EpisodeTally> t = Play(*task, {0.12, 0.62}, &trace);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].steps, 2);
  EXPECT_EQ(t[1].steps, 12);
  EXPECT_FALSE(t[0].truncated);
  EXPECT_TRUE(t[0].success);
  EXPECT_NEAR(t[0].episode_return, -(0.07 + 0.02), 1e-6);  // nothing counted after its end
  double expected = 0.0;
  for (int k = 1; k <= 12; ++k) expected -= std::abs(0.62 - std::min(0.05 * k, 0.62));
  EXPECT_NEAR(t[1].episode_return, expected, 1e-5);
  ASSERT_EQ(t[0].metrics.size(), 2u);  // min_distance, final_distance at the episode's end
  EXPECT_NEAR(t[0].metrics[1], 0.02, 1e-9);
  // the loop stops when the last slot ends; slot 0 takes steps 0 and 1 only
  ASSERT_EQ(trace.size(), 12u);
  EXPECT_TRUE(trace[1][0]);
  EXPECT_FALSE(trace[2][0]);
  EXPECT_TRUE(trace[11][1]);
}

TEST(PlayEpisodes, RunsToTheTimeLimitWhenTheTaskDoesNotEndEarly) {
  const auto task = MakeTask("point_mass");
  const std::vector<EpisodeTally> t = Play(*task, {0.12});
  EXPECT_EQ(t[0].steps, task->spec().episode_steps);
  EXPECT_TRUE(t[0].truncated);
  EXPECT_TRUE(t[0].success);
}

TEST(PlayEpisodes, ASlotsTallyDoesNotDependOnItsBatch) {
  const auto task = MakeTask("point_mass", {{"terminate", "true"}});
  const std::vector<double> goals = {0.62, 0.12, 0.3, 0.75};
  const std::vector<EpisodeTally> together = Play(*task, goals);
  for (size_t i = 0; i < goals.size(); ++i) {
    const std::vector<EpisodeTally> alone = Play(*task, {goals[i]});
    EXPECT_EQ(together[i].steps, alone[0].steps) << i;
    EXPECT_EQ(together[i].episode_return, alone[0].episode_return) << i;
    EXPECT_EQ(together[i].metrics, alone[0].metrics) << i;
  }
}

TEST(PlayEpisodes, RecordsTheStartStateAndTheStepOfFirstSuccess) {
  const auto task = MakeTask("point_mass");  // runs on past the goal to the time limit
  // 0.12: within 0.05 after step 2; 0.62: after step 12; 3.0 lies beyond the
  // arena's wall at 1, out of reach: never
  const std::vector<EpisodeTally> t = Play(*task, {0.12, 0.62, 3.0});
  EXPECT_EQ(t[0].first_success_step, 2);
  EXPECT_EQ(t[1].first_success_step, 12);
  EXPECT_EQ(t[2].first_success_step, -1);
  EXPECT_FALSE(t[2].success);
  EXPECT_EQ(t[0].start, (std::vector<double>{0.0, 0.0, 0.12, 0.0}));
  EXPECT_EQ(t[2].start, (std::vector<double>{0.0, 0.0, 3.0, 0.0}));
  EXPECT_EQ(task->spec().StateNames(), (std::vector<std::string>{"x", "y", "goal_x", "goal_y"}));
}

TEST(PlayEpisodes, ATerminateOptionOtherThanTrueOrFalseIsRefused) {
  try {
    MakeTask("point_mass", {{"terminate", "yes"}});
    FAIL() << "accepted terminate: yes";
  } catch (const TaskOptionError& e) {
    EXPECT_EQ(e.key(), "terminate");
    EXPECT_STREQ(e.what(), "expected true or false, got 'yes'");
  }
}

}  // namespace
}  // namespace symx
