// The summary in the paper's terms, and the job files that make runs resumable.
#include "symx/runtime/results.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <regex>

#include "symx/common/atomic_file.h"
#include "symx/common/csv.h"
#include "symx/runtime/provenance.h"
#include "symx/common/sha256.h"
#include "symx/common/yaml_reader.h"
#include "run_shell.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

// widowx_reach's metrics
const std::vector<std::string> kMetrics = {"min_distance", "final_distance"};
const std::vector<std::string> kStart = {"q1", "goal_x"};

// a job whose episodes succeed `successes` times out of `n`, each returning `ret`
JobResult Job(const std::string& model, const std::string& policy, int successes, int n, double ret) {
  JobResult job;
  job.model_set = "set";
  job.model_file = model;
  job.policy = policy;
  job.candidate_labels = {"identity", "mirror"};
  job.metric_names = kMetrics;
  job.start_names = kStart;
  for (int i = 0; i < n; ++i) {
    EpisodeResult e;
    e.episode = i;
    e.seed = 9;
    e.episode_return = ret;
    e.success = i < successes;
    e.metrics = {e.success ? 0.01 : 0.2, 0.3};
    e.wins = {75, 25};
    e.mean_value_gap = 0.5;
    e.steps = 100;
    e.first_success_step = e.success ? 10 + i : -1;
    e.start = {0.25 * i, -0.125};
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

// Statistics against the baseline, paired by model: every number below is
// worked out by hand (or by enumeration here) from the per-model success rates.
TEST(Summarize, PairedStatisticsAgainstTheBaseline) {
  const int base_k[] = {5, 9, 2, 6, 3, 7}, mirror_k[] = {10, 9, 4, 8, 5, 9}, rot_k[] = {4, 9, 3, 6, 1, 7};
  std::vector<JobResult> jobs;
  for (int m = 0; m < 6; ++m) {
    const std::string model = "m" + std::to_string(m);
    jobs.push_back(Job(model, "base", base_k[m], 10, -base_k[m]));
    jobs.push_back(Job(model, "mirror", mirror_k[m], 10, -mirror_k[m]));
    jobs.push_back(Job(model, "rot", rot_k[m], 10, -rot_k[m]));
  }
  const RunSummary s = Summarize(jobs, "base", stats::BootstrapOptions{500, 7, 0.9});
  ASSERT_EQ(s.comparisons.size(), 2u) << "the baseline is not compared with itself";
  const Comparison& mirror = s.comparisons[0];
  const Comparison& rot = s.comparisons[1];
  EXPECT_EQ(mirror.policy, "mirror");
  EXPECT_EQ(mirror.paired_models, 6);
  // d = 50, 0, 20, 20, 20, 20 (percentage points)
  EXPECT_NEAR(mirror.success.difference.mean, 130.0 / 6, 1e-9);
  EXPECT_LE(mirror.success.difference.mean_ci.lo, 130.0 / 6);
  EXPECT_GE(mirror.success.difference.mean_ci.hi, 130.0 / 6);
  EXPECT_GE(mirror.success.difference.mean_ci.lo, 0.0) << "every resample of d has a mean >= 0";
  // all 5 nonzero d positive: of the 2^6 sign flips (zeros included) 2 reach R+ = 15
  EXPECT_EQ(mirror.success.wilcoxon.method, stats::WilcoxonMethod::kFlips);
  EXPECT_NEAR(mirror.success.wilcoxon.p, 2.0 * 2 / 64, 1e-12);
  EXPECT_NEAR(mirror.success.sign.p, 2.0 / 32, 1e-12);
  // rot: d = -10, 0, 10, 0, -20, 0: R+ = 1.5 of {1.5, 1.5, 3}; 3 of 8 subsets sum to <= 1.5
  EXPECT_NEAR(rot.success.wilcoxon.p, 2.0 * 3 / 8, 1e-12);
  // Holm over the two policies: 2 x 0.0625, then max(0.125, 0.75)
  EXPECT_NEAR(mirror.success.wilcoxon_p_holm, 0.125, 1e-12);
  EXPECT_NEAR(rot.success.wilcoxon_p_holm, 0.75, 1e-12);
  // P(mirror > base) by its definition, over all 36 pairs
  double u = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) u += (mirror_k[i] > base_k[j]) + 0.5 * (mirror_k[i] == base_k[j]);
  }
  EXPECT_NEAR(mirror.success.improvement.p, u / 36, 1e-12);
  // returns are -k: the return comparison mirrors the success one
  EXPECT_NEAR(mirror.reward.difference.mean, -13.0 / 6, 1e-9);
  EXPECT_NEAR(mirror.reward.improvement.p, 1 - u / 36, 1e-12);

  const GroupSummary& base = s.groups[0];
  EXPECT_NEAR(base.success_stats.iqm, (50.0 + 60 + 70 + 30) / 4, 1e-9) << "k = floor(6/4) = 1 trimmed each side";
  EXPECT_NEAR(base.success_stats.median, 55.0, 1e-9);
  ASSERT_EQ(base.success_profile.fraction.size(), 101u);
  EXPECT_NEAR(base.success_profile.fraction[50], 3.0 / 6, 1e-12) << "60, 70, 90 are above 50 %";

  const std::string json = SummaryJson(s);
  EXPECT_THAT(json, HasSubstr("\"statistics\": {\"resamples\": 500, \"seed\": 7, \"confidence\": 0.9"));
  EXPECT_THAT(json, HasSubstr("\"paired_models\": 6"));
  EXPECT_THAT(json, HasSubstr("\"p\": 0.0625, \"p_holm\": 0.125"));
  EXPECT_THAT(json, HasSubstr("\"success_percent_statistics\": {\"mean\": "));
  EXPECT_THAT(json, HasSubstr("\"success_profile\": {\"threshold_percent\": [0, 1, 2"));
  EXPECT_THAT(json, HasSubstr("\"models_success_at_least_baseline\": 6")) << "the old fields stay";
  const std::string table = SummaryTable(s);
  EXPECT_THAT(table, HasSubstr("success % IQM [CI]"));
  EXPECT_THAT(table, HasSubstr("Wilcoxon p (Holm)"));
  EXPECT_THAT(table, HasSubstr("0.062 (0.125)"));
  EXPECT_THAT(table, HasSubstr("+21.67 ["));
  EXPECT_THAT(table, HasSubstr("500 resamples, seed 7"));

  // the same seed gives the same summary; the intervals do not depend on the other policies
  EXPECT_EQ(SummaryJson(Summarize(jobs, "base", stats::BootstrapOptions{500, 7, 0.9})), json);
  std::vector<JobResult> without_rot;
  for (const auto& j : jobs) {
    if (j.policy != "rot") without_rot.push_back(j);
  }
  const RunSummary fewer = Summarize(without_rot, "base", stats::BootstrapOptions{500, 7, 0.9});
  EXPECT_EQ(fewer.comparisons[0].success.difference.mean_ci.lo, mirror.success.difference.mean_ci.lo);
  EXPECT_EQ(fewer.groups[1].success_stats.iqm_ci.hi, s.groups[1].success_stats.iqm_ci.hi);
  EXPECT_NEAR(fewer.comparisons[0].success.wilcoxon_p_holm, 0.0625, 1e-12) << "a family of one";
}

TEST(Summarize, NoBaselineNoComparisons) {
  const RunSummary s = Summarize({Job("m0", "mirror", 3, 4, -1.0)}, "");
  EXPECT_TRUE(s.comparisons.empty());
  EXPECT_THAT(SummaryJson(s), HasSubstr("\"comparisons\": [],"));
  EXPECT_THAT(SummaryTable(s), Not(HasSubstr("Wilcoxon")));
}

TEST(JobFiles, RoundTripAndRejectAnotherFingerprint) {
  const std::string dir = testing::MakeTempDir();
  const JobResult job = Job("/models/m0.pt", "mirror", 3, 4, -2.5);
  const std::string path = dir + "/" + JobFileName(job);
  EXPECT_THAT(path, HasSubstr("set__m0__mirror.csv"));
  WriteFileAtomically(path, JobCsv(job, "abc"));
  const auto back = ReadJobCsv(path, "abc", kMetrics, kStart);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->candidate_labels, job.candidate_labels);
  ASSERT_EQ(back->episodes.size(), 4u);
  EXPECT_EQ(back->episodes[2].wins, (std::vector<int>{75, 25}));
  EXPECT_DOUBLE_EQ(back->episodes[1].episode_return, -2.5);
  EXPECT_FALSE(ReadJobCsv(path, "other", kMetrics, kStart).has_value());
  testing::WriteText(path, ReadFile(path).substr(0, 120));  // a truncated file is not reused
  EXPECT_FALSE(ReadJobCsv(path, "abc", kMetrics, kStart).has_value());
}

TEST(JobFiles, KeepEveryDigitSoAResumedRunIsExact) {
  const std::string dir = testing::MakeTempDir();
  JobResult job = Job("/models/m0.pt", "mirror", 1, 2, 0.0);
  job.episodes[0].episode_return = -12.345678901234567;  // 17 significant digits
  job.episodes[0].metrics[0] = 0.1 + 0.2;
  job.episodes[1].metrics[1] = 1.0 / 3.0;
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp", kMetrics, kStart);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->episodes[0].episode_return, job.episodes[0].episode_return);  // bit for bit
  EXPECT_EQ(back->episodes[0].metrics[0], job.episodes[0].metrics[0]);
  EXPECT_EQ(back->episodes[1].metrics[1], job.episodes[1].metrics[1]);
  // so the summary of a resumed run is the same text as an uninterrupted one
  EXPECT_EQ(SummaryJson(Summarize({*back}, "")), SummaryJson(Summarize({job}, "")));
}

TEST(JobFiles, SubnormalsInfinitiesAndNegativeZeroRoundTrip) {
  // std::stod throws on a subnormal's underflow: such a job file was taken for a broken one
  const std::string dir = testing::MakeTempDir();
  JobResult job = Job("/models/m0.pt", "mirror", 1, 2, 0.0);
  job.episodes[0].episode_return = 4.9406564584124654e-324;  // the smallest subnormal
  job.episodes[0].mean_value_gap = -2.2250738585072009e-308;  // the largest subnormal, negative
  job.episodes[0].metrics[0] = std::numeric_limits<double>::infinity();  // min_distance of a 0-step episode
  job.episodes[1].episode_return = -0.0;
  job.episodes[1].start.assign(kStart.size(), 1e-310);
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp", kMetrics, kStart);
  ASSERT_TRUE(back.has_value()) << ReadFile(dir + "/j.csv");
  EXPECT_EQ(back->episodes[0].episode_return, job.episodes[0].episode_return);
  EXPECT_EQ(back->episodes[0].mean_value_gap, job.episodes[0].mean_value_gap);
  EXPECT_EQ(back->episodes[0].metrics[0], job.episodes[0].metrics[0]);
  EXPECT_TRUE(std::signbit(back->episodes[1].episode_return));
  EXPECT_EQ(back->episodes[1].start, job.episodes[1].start);
  // a number with something after it, or one too large for a double, is no number
  std::string text = ReadFile(dir + "/j.csv");
  text.replace(text.find("4.9406564584124654e-324"), 23, "4.9406564584124654e-324x");
  testing::WriteText(dir + "/bad.csv", text);
  EXPECT_FALSE(ReadJobCsv(dir + "/bad.csv", "fp", kMetrics, kStart).has_value());
  text.replace(text.find("4.9406564584124654e-324x"), 24, "1e999");
  testing::WriteText(dir + "/bad.csv", text);
  EXPECT_FALSE(ReadJobCsv(dir + "/bad.csv", "fp", kMetrics, kStart).has_value());
}

TEST(JobFiles, AModelPathWithCommasQuotesAndNewlinesRoundTrips) {
  const std::string dir = testing::MakeTempDir();
  const JobResult job = Job("/models/a,b \"c\"\nd.pt", "mirror", 1, 2, -1.0);
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp", kMetrics, kStart);
  ASSERT_TRUE(back.has_value()) << ReadFile(dir + "/j.csv");
  EXPECT_EQ(back->model_file, job.model_file);
  const auto rows = ParseCsv(EpisodesCsv({job}));
  ASSERT_TRUE(rows.has_value());
  ASSERT_EQ(rows->size(), 3u);
  for (const auto& row : *rows) EXPECT_EQ(row.size(), 16u);
  EXPECT_EQ((*rows)[1][1], job.model_file);
}

TEST(EpisodesCsv, SaysWhereEachEpisodeStartedWhenItFirstSucceededAndEachViewsShare) {
  JobResult job = Job("m0", "mirror", 1, 2, -1.0);
  job.episodes[0].wins = {60, 15};
  job.episodes[0].steps = 75;  // ended early by the task
  const auto rows = ParseCsv(EpisodesCsv({job}));
  ASSERT_TRUE(rows.has_value());
  const std::vector<std::string> header = (*rows)[0];
  EXPECT_EQ(std::vector<std::string>(header.begin() + 11, header.end()),
            (std::vector<std::string>{"steps", "first_success_step", "view_share", "start_q1", "start_goal_x"}));
  EXPECT_EQ(std::vector<std::string>((*rows)[1].begin() + 11, (*rows)[1].end()),
            (std::vector<std::string>{"75", "10", "identity:0.8|mirror:0.2", "0", "-0.125"}));
  EXPECT_EQ(std::vector<std::string>((*rows)[2].begin() + 11, (*rows)[2].end()),
            (std::vector<std::string>{"100", "", "identity:0.75|mirror:0.25", "0.25", "-0.125"}));
  // job files keep them exactly, and a file of other start columns is not reused
  const std::string dir = testing::MakeTempDir();
  job.episodes[1].start[0] = 1.0 / 3.0;
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp", kMetrics, kStart);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->episodes[0].steps, 75);
  EXPECT_EQ(back->episodes[0].first_success_step, 10);
  EXPECT_EQ(back->episodes[1].first_success_step, -1);
  EXPECT_EQ(back->episodes[1].start, job.episodes[1].start);  // bit for bit
  EXPECT_EQ(back->start_names, kStart);
  EXPECT_FALSE(ReadJobCsv(dir + "/j.csv", "fp", kMetrics, {"q1"}).has_value());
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
  EXPECT_THAT(csv, HasSubstr(",1,,,100,10,,0,-0.125\n")) << csv;  // empty wins, value gap and view share
  const std::string dir = testing::MakeTempDir();
  WriteFileAtomically(dir + "/j.csv", JobCsv(job, "fp"));
  const auto back = ReadJobCsv(dir + "/j.csv", "fp", kMetrics, kStart);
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

// symx run's job files: written, flushed and renamed on a thread of their own;
// Finish returns when every file is whole in place, and a failure is reported
// once, naming the file, with the writes after it dropped.
TEST(BackgroundWriters, EveryFileIsWholeInPlaceAfterFinishAndAFailureIsReportedOnce) {
  const std::string dir = testing::MakeTempDir();
  std::vector<std::string> errors;
  {
    BackgroundWriter writer([&](const std::string& e) { errors.push_back(e); });
    for (int i = 0; i < 50; ++i) writer.Write(dir + "/f" + std::to_string(i), std::string(1000 + i, 'a' + i % 26));
    writer.Finish();
    for (int i = 0; i < 50; ++i) ASSERT_EQ(ReadFile(dir + "/f" + std::to_string(i)), std::string(1000 + i, 'a' + i % 26));
    EXPECT_TRUE(errors.empty());
    writer.Write(dir + "/no such folder/x", "x");
    for (int i = 0; i < 5; ++i) writer.Write(dir + "/after" + std::to_string(i), "y");
    writer.Finish();
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_THAT(errors[0], AllOf(HasSubstr(dir + "/no such folder/x"), HasSubstr("cannot write")));
  }
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 50);  // the writes after the failure (in order, one thread) were dropped
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << "a temporary left";
  }
  // the destructor waits too
  {
    BackgroundWriter writer([&](const std::string& e) { errors.push_back(e); });
    writer.Write(dir + "/last", std::string(100000, 'z'));
  }
  EXPECT_EQ(ReadFile(dir + "/last"), std::string(100000, 'z'));
}

// summary.json's provenance: the last object when set, absent when not (the
// summaries of the unit tests above, and their digests, stay as they were)
TEST(Provenance, IsSummaryJsonsLastObjectWhenSet) {
  RunSummary s = Summarize({Job("m0.pt", "base", 3, 4, -1.0)}, "base");
  EXPECT_THAT(SummaryJson(s), Not(HasSubstr("provenance")));
  Provenance p;
  p.version = "9.8.7";
  p.git_commit = "abc";
  p.date = "2026-01-02T03:04:05Z";
  p.cores = 16;
  p.machine = {"A \"CPU\"", "avx2", "OpenBLAS 0.3.21 Haswell"};
  p.native_models = 2;
  p.torchscript_models = 1;
  p.fast_models = 2;
  p.other_ranks = {{1, "node\"2", {"B", "avx512", "OpenBLAS 0.3.21 SkylakeX"}}, {2, "n3", {"C", "avx2", ""}}};
  p.wall_seconds = 2.5;
  p.evaluation_seconds = 1.25;
  p.models = {{"/m/a \"b\".pt", "11"}, {"/m/c.pt", "22"}};
  s.provenance = p;
  const std::string json = SummaryJson(s);
  EXPECT_THAT(json, HasSubstr("  ],\n  \"provenance\": {\n    \"symx_version\": \"9.8.7\",\n"
                              "    \"git_commit\": \"abc\",\n    \"date_utc\": \"2026-01-02T03:04:05Z\",\n"
                              "    \"cores\": 16,\n"
                              "    \"machine\": {\"cpu\": \"A \\\"CPU\\\"\", \"kernels\": \"avx2\", "
                              "\"blas\": \"OpenBLAS 0.3.21 Haswell\"},\n"
                              "    \"other_ranks\": [\n"
                              "      {\"rank\": 1, \"host\": \"node\\\"2\", \"machine\": {\"cpu\": \"B\", \"kernels\": "
                              "\"avx512\", \"blas\": \"OpenBLAS 0.3.21 SkylakeX\"}},\n"
                              "      {\"rank\": 2, \"host\": \"n3\", \"machine\": {\"cpu\": \"C\", \"kernels\": \"avx2\", "
                              "\"blas\": \"\"}}\n"
                              "    ],\n"
                              "    \"model_engines\": {\"native\": 2, \"torchscript\": 1},\n"
                              "    \"model_numerics\": {\"exact\": 1, \"fast\": 2},\n"
                              "    \"wall_seconds\": 2.5,\n    \"evaluation_seconds\": 1.25,\n"
                              "    \"model_sha256\": {\n      \"/m/a \\\"b\\\".pt\": \"11\",\n      \"/m/c.pt\": \"22\"\n    },\n"
                              "    \"plugin_sha256\": {}\n  }\n}\n"));
  const YAML::Node root = YAML::Load(json);  // still one JSON object, its groups untouched
  EXPECT_EQ(root["provenance"]["model_sha256"]["/m/c.pt"].as<std::string>(), "22");
  EXPECT_EQ(root["provenance"]["other_ranks"][1]["machine"]["kernels"].as<std::string>(), "avx2");
  EXPECT_EQ(root["groups"].size(), 1u);
}

TEST(Provenance, HashesEachFileOnceAndNamesOneItCannotRead) {
  const std::string dir = testing::MakeTempDir();
  const std::string abc = testing::WriteText(dir + "/abc.pt", "abc");
  const std::string lib = testing::WriteText(dir + "/libx.so", "");
  const Provenance p = MakeProvenance({abc, abc}, {lib, lib}, 0.5);
  ASSERT_EQ(p.models.size(), 1u);
  EXPECT_EQ(p.models[0].path, abc);
  EXPECT_EQ(p.models[0].sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");  // FIPS 180-2
  ASSERT_EQ(p.plugins.size(), 1u);
  EXPECT_EQ(p.plugins[0].sha256, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(p.evaluation_seconds, 0.5);
  EXPECT_GE(p.wall_seconds, 0.0);
  EXPECT_TRUE(std::regex_match(p.date, std::regex("20[0-9]{2}-[01][0-9]-[0-3][0-9]T[0-2][0-9]:[0-5][0-9]:[0-6][0-9]Z")))
      << p.date;
  try {
    MakeProvenance({dir + "/gone.pt"}, {}, 0);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir + "/gone.pt"));
  }
}

// the commit compiled in is the checkout's HEAD now (the build refreshes it)
TEST(Provenance, GitCommitIsTheCheckoutsHead) {
  const testing::ShellResult head = testing::RunShell("git -C " SYMX_SOURCE_DIR " rev-parse HEAD 2>/dev/null");
  const std::string commit = SymxGitCommit();
  if (head.status != 0) {
    EXPECT_EQ(commit, "unknown");
    return;
  }
  const std::string sha = head.output.substr(0, head.output.find('\n'));
  // "-dirty": tracked files differed from HEAD when it was built
  EXPECT_THAT(commit, ::testing::AnyOf(sha, sha + "-dirty"));
  EXPECT_STRNE(SymxVersion(), "");
}

}  // namespace
}  // namespace symx
