// The summary in the paper's terms, and the job files that make runs resumable.
#include "symx/runtime/results.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "symx/runtime/atomic_file.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

// a job whose episodes succeed `successes` times out of `n`, each returning `ret`
JobResult Job(const std::string& model, const std::string& policy, int successes, int n, double ret) {
  JobResult job{"set", model, policy, {"identity", "mirror"}, {}};
  for (int i = 0; i < n; ++i) {
    EpisodeResult e;
    e.episode = i;
    e.seed = 9;
    e.episode_return = ret;
    e.success = i < successes;
    e.min_distance = e.success ? 0.01 : 0.2;
    e.final_distance = 0.3;
    e.wins = {75, 25};
    e.mean_value_gap = 0.5;
    job.episodes.push_back(e);
  }
  return job;
}

TEST(Summarize, PaperTermsAgainstTheBaseline) {
  const std::vector<JobResult> jobs = {
      Job("m0", "base", 5, 10, -5.0), Job("m0", "mirror", 10, 10, -4.0),  // better in both
      Job("m1", "base", 9, 10, -3.0), Job("m1", "mirror", 9, 10, -3.5),   // success equal, reward lower
      Job("m2", "base", 2, 10, -9.0), Job("m2", "mirror", 1, 10, -8.0),   // reward up, success down
  };
  const RunSummary s = Summarize(jobs, "base");
  ASSERT_EQ(s.groups.size(), 2u);
  const GroupSummary& base = s.groups[0];
  const GroupSummary& mirror = s.groups[1];
  EXPECT_EQ(base.policy, "base");
  EXPECT_EQ(base.models, 3);
  EXPECT_DOUBLE_EQ(base.success_mean, (50.0 + 90.0 + 20.0) / 3);
  EXPECT_NEAR(base.success_std, 28.674417556808756, 1e-9);  // population std of 50, 90, 20
  EXPECT_EQ(base.reward_improved, -1) << "the baseline is not compared with itself";
  EXPECT_EQ(mirror.reward_improved, 2);
  EXPECT_EQ(mirror.success_at_least, 2);
  EXPECT_EQ(mirror.above_90, 1) << "100 % is above 90 %, exactly 90 % is not";
  EXPECT_EQ(mirror.return_quantiles, (std::vector<double>{-8.0, -6.0, -4.0, -3.75, -3.5}));
  EXPECT_DOUBLE_EQ(mirror.win_fraction[1], 0.25);
  EXPECT_DOUBLE_EQ(mirror.mean_value_gap, 0.5);

  const std::string json = SummaryJson(s);
  EXPECT_THAT(json, HasSubstr("\"models_reward_improved_vs_baseline\": 2"));
  EXPECT_THAT(json, HasSubstr("\"models_reward_improved_vs_baseline\": null"));
  EXPECT_THAT(json, HasSubstr("\"model_success_percent\": [100, 90, 10]"));
  const std::string table = SummaryTable(s);
  EXPECT_THAT(table, HasSubstr("2/3"));
  EXPECT_THAT(table, HasSubstr("identity 75.0% mirror 25.0%"));
}

TEST(JobFiles, RoundTripAndRejectAnotherFingerprint) {
  const std::string dir = testing::MakeTempDir();
  const JobResult job = Job("/models/m0.pt", "mirror", 3, 4, -2.5);
  const std::string path = dir + "/" + JobFileName(job);
  EXPECT_THAT(path, HasSubstr("set__m0__mirror.csv"));
  WriteFileAtomically(path, JobCsv(job, "abc"));
  const auto back = ReadJobCsv(path, "abc");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->candidate_labels, job.candidate_labels);
  ASSERT_EQ(back->episodes.size(), 4u);
  EXPECT_EQ(back->episodes[2].wins, (std::vector<int>{75, 25}));
  EXPECT_DOUBLE_EQ(back->episodes[1].episode_return, -2.5);
  EXPECT_FALSE(ReadJobCsv(path, "other").has_value());
  testing::WriteText(path, ReadFile(path).substr(0, 120));  // a truncated file is not reused
  EXPECT_FALSE(ReadJobCsv(path, "abc").has_value());
}

}  // namespace
}  // namespace symx
