// The summary in the paper's terms, and the job files that make runs resumable.
#include "symx/runtime/results.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "symx/runtime/atomic_file.h"
#include "symx/runtime/csv.h"
#include "symx/runtime/sha256.h"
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

TEST(JobFiles, KeepEveryDigitSoAResumedRunIsExact) {
  const std::string dir = testing::MakeTempDir();
  JobResult job = Job("/models/m0.pt", "mirror", 1, 2, 0.0);
  job.episodes[0].episode_return = -12.345678901234567;  // 17 significant digits
  job.episodes[0].min_distance = 0.1 + 0.2;
  job.episodes[1].final_distance = 1.0 / 3.0;
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->episodes[0].episode_return, job.episodes[0].episode_return);  // bit for bit
  EXPECT_EQ(back->episodes[0].min_distance, job.episodes[0].min_distance);
  EXPECT_EQ(back->episodes[1].final_distance, job.episodes[1].final_distance);
  // so the summary of a resumed run is the same text as an uninterrupted one
  EXPECT_EQ(SummaryJson(Summarize({*back}, "")), SummaryJson(Summarize({job}, "")));
}

TEST(JobFiles, AModelPathWithCommasQuotesAndNewlinesRoundTrips) {
  const std::string dir = testing::MakeTempDir();
  const JobResult job = Job("/models/a,b \"c\"\nd.pt", "mirror", 1, 2, -1.0);
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp");
  ASSERT_TRUE(back.has_value()) << ReadFile(dir + "/j.csv");
  EXPECT_EQ(back->model_file, job.model_file);
  const auto rows = ParseCsv(EpisodesCsv({job}));
  ASSERT_TRUE(rows.has_value());
  ASSERT_EQ(rows->size(), 3u);
  for (const auto& row : *rows) EXPECT_EQ(row.size(), 11u);
  EXPECT_EQ((*rows)[1][1], job.model_file);
}

TEST(Csv, QuotesPerRfc4180AndReadsBack) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b \"c\""), "\"a,b \"\"c\"\"\"");
  EXPECT_EQ(CsvRow({"x", "", "y\nz"}), "x,,\"y\nz\"");
  const auto rows = ParseCsv("a,\"b,\"\"c\"\"\"\r\n,\n\"multi\nline\",z\n");
  ASSERT_TRUE(rows.has_value());
  EXPECT_EQ(*rows, (std::vector<std::vector<std::string>>{{"a", "b,\"c\""}, {"", ""}, {"multi\nline", "z"}}));
  EXPECT_FALSE(ParseCsv("\"unterminated\n").has_value());
  EXPECT_FALSE(ParseCsv("\"a\"b\n").has_value());
  EXPECT_FALSE(ParseCsv("a\"b\n").has_value());
}

TEST(Sha256, KnownDigests) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string dir = testing::MakeTempDir();
  const std::string million(1000000, 'a');
  testing::WriteText(dir + "/a", million);
  EXPECT_EQ(Sha256FileHex(dir + "/a"), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_THROW(Sha256FileHex(dir + "/none"), std::runtime_error);
}

TEST(Summarize, AverageModesReportNoWinnerAndNoValueGap) {
  JobResult job = Job("m0", "avg", 1, 2, -1.0);
  job.choose = ChooseMode::kAverage;
  for (auto& e : job.episodes) {
    e.wins.clear();
    e.mean_value_gap = std::nan("");
  }
  const RunSummary s = Summarize({job}, "");
  EXPECT_TRUE(s.groups[0].win_fraction.empty());
  const std::string json = SummaryJson(s);
  EXPECT_THAT(json, HasSubstr("\"choose\": \"average\""));
  EXPECT_THAT(json, HasSubstr("\"win_fraction\": null"));
  EXPECT_THAT(json, HasSubstr("\"mean_value_gap\": null"));
  EXPECT_THAT(SummaryTable(s), HasSubstr("all views averaged"));
  const std::string csv = EpisodesCsv({job});
  EXPECT_THAT(csv, HasSubstr(",1,,\n"));  // success, empty wins, empty value gap
  const std::string dir = testing::MakeTempDir();
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp");
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(back->episodes[0].wins.empty());
  EXPECT_TRUE(std::isnan(back->episodes[0].mean_value_gap));
}

TEST(TempFiles, StaleOnesOfDeadWritersAreRemovedLiveOnesKept) {
  const std::string dir = testing::MakeTempDir();
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a pid that no longer runs
  const std::string dead = dir + "/episodes.csv.tmp." + std::to_string(child) + ".1.0";
  const std::string live = dir + "/summary.json.tmp." + std::to_string(::getpid()) + ".1.0";
  const std::string other = dir + "/notes.tmp.txt";
  for (const auto& f : {dead, live, other}) testing::WriteText(f, "x");
  EXPECT_EQ(RemoveStaleTempFiles(dir), 1);
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(other));
}

// A full disk while writing the results set used to leave the new config
// beside the previous run's episodes: nothing is replaced until all are written.
TEST(FileSets, AFileThatCannotBeWrittenLeavesThePreviousSetWholeAndNoTemporaries) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteText(dir + "/config.resolved.yaml", "old config");
  testing::WriteText(dir + "/episodes.csv", "old episodes");
  {
    FileSet set;
    set.Add(dir + "/config.resolved.yaml", "new config");
    EXPECT_THROW(set.Add(dir + "/no such folder/episodes.csv", "new episodes"), std::runtime_error);
  }
  EXPECT_EQ(ReadFile(dir + "/config.resolved.yaml"), "old config");
  EXPECT_EQ(ReadFile(dir + "/episodes.csv"), "old episodes");
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2);  // no temporary left

  FileSet set;
  set.Add(dir + "/config.resolved.yaml", "new config");
  set.Add(dir + "/episodes.csv", "new episodes");
  EXPECT_EQ(ReadFile(dir + "/config.resolved.yaml"), "old config");  // not before Commit
  set.Commit();
  EXPECT_EQ(ReadFile(dir + "/config.resolved.yaml"), "new config");
  EXPECT_EQ(ReadFile(dir + "/episodes.csv"), "new episodes");
}

}  // namespace
}  // namespace symx
