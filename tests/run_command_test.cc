// `symx run` and `symx plugins` end to end, through the real binary: real
// plugins, real TorchScript files, the results folder, resume, interruption,
// and a new symmetry added with no change to the runtime.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "symx/common/atomic_file.h"
#include "symx/common/csv.h"
#include "symx/common/output_lock.h"
#include "temp_dir.h"
#include "test_models.h"
#include "run_shell.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

using Result = testing::ShellResult;

// summary.json without its last object, "provenance" (date and times differ every run)
std::string ResultsOf(const std::string& summary_file) {
  const std::string text = ReadFile(summary_file);
  return text.substr(0, text.rfind(",\n  \"provenance\": "));
}

Result Symx(const std::string& args) {
  const std::string command = std::string(SYMX_BINARY) + " " + args + " 2>&1";
  return testing::RunShell(command);
}

int Lines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

class RunCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    fs::create_directories(dir_ + "/models");
    testing::SaveRandomMlpModel(dir_ + "/models/m0.pt", 0);
    testing::SaveRandomMlpModel(dir_ + "/models/m1.pt", 1);
  }
  std::string Config(const std::string& extra_plugins = "", const std::string& extra_policies = "",
                     int episodes = 8) {
    return testing::WriteText(dir_ + "/run.yaml",
                              "env: {start: fixed, episodes: " + std::to_string(episodes) + ", seed: 1}\n"
                              "models: {test: models/*.pt}\n"
                              "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
                              "plugins:\n"
                              "  - {name: reflect_y, preset: reflection}\n"
                              "  - {name: rotate_base, preset: rotation}\n" + extra_plugins +
                              "policies:\n"
                              "  base: {candidates: []}\n"
                              "  reflection: {candidates: [reflect_y]}\n"
                              "  both: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]]}\n" +
                              extra_policies + "output: results\nfigures: false\n");
  }
  std::string dir_;
};

TEST_F(RunCommandTest, WritesTheResultsFolder) {
  const Result r = Symx("run " + Config());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("6 jobs"), HasSubstr("success %"), HasSubstr("reflection"),
                              HasSubstr("identity"), HasSubstr("rotate_base+reflect_y")));
  // the test's models are not the exporter's layout: the run says so, last, with the first one's reason
  EXPECT_THAT(r.output, ::testing::EndsWith("symx run: note: 2 of 2 models ran on the TorchScript interpreter, not "
                                            "the native engine (slower); " + dir_ + "/models/m0.pt: not an export of symx's "
                                            "trainer (its TorchScript code is another program)\n"));
  const std::string out = dir_ + "/results";
  EXPECT_TRUE(fs::exists(out + "/config.resolved.yaml"));
  EXPECT_EQ(Lines(out + "/episodes.csv"), 1 + 2 * 3 * 8);
  EXPECT_EQ(Lines(out + "/jobs/test__m0__both.csv"), 2 + 8);
  const std::string summary = ReadFile(out + "/summary.json");
  EXPECT_THAT(summary, AllOf(HasSubstr("\"baseline\": \"base\""), HasSubstr("\"success_mean_percent\""),
                             HasSubstr("\"models_reward_improved_vs_baseline\""),
                             HasSubstr("\"win_fraction\"")));
  // no temp files left behind
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    EXPECT_THAT(e.path().string(), Not(HasSubstr(".tmp.")));
  }
  // paired: the base episodes of model m0 are the same in a second run with another policy set
  const Result second = Symx("run --policy reflection --policy base --output " + dir_ + "/second " + Config());
  ASSERT_EQ(second.status, 0) << second.output;
  const auto base_rows = [](const std::string& file) {
    std::vector<std::vector<std::string>> rows;
    const auto all = ParseCsv(ReadFile(file));
    if (!all) return rows;
    for (const auto& row : *all) {
      if (row[1].find("m0.pt") != std::string::npos && row[2] == "base") rows.push_back(row);
    }
    return rows;
  };
  const auto first_rows = base_rows(out + "/episodes.csv");
  ASSERT_EQ(first_rows.size(), 8u);
  EXPECT_EQ(base_rows(dir_ + "/second/episodes.csv"), first_rows);
}

TEST_F(RunCommandTest, DrawsTheFiguresWithMatplotlib) {
  std::string config = ReadFile(Config());
  config.replace(config.find("figures: false"), 14, "figures: true");
  testing::WriteText(dir_ + "/run.yaml", config);
  const Result r = Symx("run " + dir_ + "/run.yaml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("figures: fig2_success.png, fig3_reward.png"));
  for (const char* png : {"/results/fig2_success.png", "/results/fig3_reward.png", "/results/fig4_profile.png",
                          "/results/fig5_intervals.png"}) {
    const std::string head = ReadFile(dir_ + png).substr(0, 8);
    EXPECT_EQ(head, "\x89PNG\r\n\x1a\n") << png;
  }
}

// like RL Zoo's -n and --seed: the overrides reach the episodes, the resolved
// config and the resume hint
TEST_F(RunCommandTest, EpisodesAndSeedOptionsOverrideTheConfig) {
  const Result r = Symx("run --policy base --episodes 3 --seed 7 " + Config());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("3 episodes each"));
  const auto rows = ParseCsv(ReadFile(dir_ + "/results/episodes.csv"));
  ASSERT_TRUE(rows.has_value());
  ASSERT_EQ(rows->size(), 1u + 2 * 3);
  for (std::size_t i = 1; i < rows->size(); ++i) EXPECT_EQ((*rows)[i][4], "7") << "seed column";
  const std::string resolved = ReadFile(dir_ + "/results/config.resolved.yaml");
  EXPECT_THAT(resolved, AllOf(HasSubstr("episodes: 3"), HasSubstr("seed: 7")));
  // the same episodes as a config that says so itself
  std::string text = ReadFile(Config("", "", 3));
  text.replace(text.find("seed: 1}"), 8, "seed: 7}");
  const std::string seeded = testing::WriteText(dir_ + "/seeded.yaml", text);
  const Result again = Symx("run --policy base --output " + dir_ + "/again " + seeded);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(ReadFile(dir_ + "/again/episodes.csv"), ReadFile(dir_ + "/results/episodes.csv"));
  // and not those of the config's own seed
  const Result own = Symx("run --policy base -n 3 --output " + dir_ + "/own " + Config());
  ASSERT_EQ(own.status, 0) << own.output;
  EXPECT_NE(ReadFile(dir_ + "/own/episodes.csv"), ReadFile(dir_ + "/results/episodes.csv"));
  EXPECT_EQ(Symx("run --episodes 0 " + Config()).status, 2) << "a usage error";
  EXPECT_EQ(Symx("run --seed -1 " + Config()).status, 2) << "a usage error";
}

TEST_F(RunCommandTest, PolicyOptionRunsASubset) {
  const Result r = Symx("run --policy base --policy both " + Config());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 jobs (2 models, 2 policies"));
  EXPECT_EQ(Lines(dir_ + "/results/episodes.csv"), 1 + 2 * 2 * 8);
}

TEST_F(RunCommandTest, RerunResumesFinishedJobs) {
  ASSERT_EQ(Symx("run " + Config()).status, 0);
  const std::string before = ReadFile(dir_ + "/results/episodes.csv");
  const Result again = Symx("run " + Config());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("6 already done"));
  EXPECT_EQ(ReadFile(dir_ + "/results/episodes.csv"), before);
  // a changed config invalidates the jobs it touches
  const Result changed = Symx("run " + Config("", "", 9));
  EXPECT_THAT(changed.output, Not(HasSubstr("already done")));
  const Result fresh = Symx("run --fresh " + Config("", "", 9));
  EXPECT_THAT(fresh.output, Not(HasSubstr("already done")));
}

// numerics: fast (Eigen's tanh on the native engine): two of the trainer's
// shipped models run on it, summary.json counts them, and a job of one
// numerics is never reused for the other.
TEST_F(RunCommandTest, FastNumericsRunsTheTrainersModelsOnEigensTanhAndKeepsItsOwnJobs) {
  fs::create_directories(dir_ + "/exports");
  for (const char* seed : {"000", "001"}) {
    fs::copy_file(std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed" + seed + ".pt",
                  dir_ + "/exports/a2c_seed" + std::string(seed) + ".pt");
  }
  const auto config = [&](const std::string& numerics, const std::string& output) {
    return testing::WriteText(dir_ + "/" + numerics + ".yaml",
                              "env: {start: fixed, episodes: 20, seed: 1}\n"
                              "models: {exp1: exports/*.pt}\n"
                              "plugins: [{name: reflect_y, preset: reflection}]\n"
                              "policies: {base: {candidates: []}, reflection: {candidates: [reflect_y]}}\n"
                              "numerics: " + numerics + "\noutput: " + output + "\nfigures: false\n");
  };
  const Result fast = Symx("run " + config("fast", "fast"));
  ASSERT_EQ(fast.status, 0) << fast.output;
  EXPECT_THAT(fast.output, Not(HasSubstr("TorchScript interpreter")));
  EXPECT_THAT(ReadFile(dir_ + "/fast/summary.json"), HasSubstr("\"model_numerics\": {\"exact\": 0, \"fast\": 2}"));
  EXPECT_THAT(ReadFile(dir_ + "/fast/config.resolved.yaml"), HasSubstr("numerics: fast"));
  const Result exact = Symx("run " + config("exact", "exact"));
  ASSERT_EQ(exact.status, 0) << exact.output;
  EXPECT_THAT(ReadFile(dir_ + "/exact/summary.json"), HasSubstr("\"model_numerics\": {\"exact\": 2, \"fast\": 0}"));
  // the same episodes (seeds, starts), other last digits: some return differs, and the
  // success rates stay close (Experiment 1: none of 30,000 episodes changed its success)
  const auto fast_rows = ParseCsv(ReadFile(dir_ + "/fast/episodes.csv"));
  const auto exact_rows = ParseCsv(ReadFile(dir_ + "/exact/episodes.csv"));
  ASSERT_TRUE(fast_rows && exact_rows);
  ASSERT_EQ(fast_rows->size(), 1u + 2 * 2 * 20);
  ASSERT_EQ(exact_rows->size(), fast_rows->size());
  const auto& header = fast_rows->front();
  const auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t ret = column("return"), success = column("success"), seed = column("seed");
  ASSERT_LT(success, header.size());
  int returns_differ = 0, fast_successes = 0, exact_successes = 0;
  for (std::size_t i = 1; i < fast_rows->size(); ++i) {
    EXPECT_EQ((*fast_rows)[i][seed], (*exact_rows)[i][seed]);
    returns_differ += (*fast_rows)[i][ret] != (*exact_rows)[i][ret];
    fast_successes += (*fast_rows)[i][success] == "1";
    exact_successes += (*exact_rows)[i][success] == "1";
  }
  EXPECT_GT(returns_differ, 0) << "numerics: fast computed LibTorch's bits";
  EXPECT_LE(std::abs(fast_successes - exact_successes), 4);
  // into the fast run's folder: exact recomputes every job, fast again reuses them
  const Result switched = Symx("run --output " + dir_ + "/fast " + config("exact", "exact"));
  ASSERT_EQ(switched.status, 0) << switched.output;
  EXPECT_THAT(switched.output, Not(HasSubstr("already done")));
  EXPECT_EQ(ReadFile(dir_ + "/fast/episodes.csv"), ReadFile(dir_ + "/exact/episodes.csv"));
  EXPECT_THAT(Symx("run " + config("exact", "exact")).output, HasSubstr("4 already done"));
  // a word it does not know: one line naming the key and the two it takes
  const Result wrong = Symx("run " + config("quick", "quick"));
  EXPECT_NE(wrong.status, 0);
  EXPECT_THAT(wrong.output, HasSubstr("quick.yaml:5: numerics: expected exact or fast, got 'quick'"));
}

TEST_F(RunCommandTest, InterruptKeepsFinishedJobsAndTheRerunCompletes) {
  const std::string config = Config("", "", 400);
  const std::string command = std::string(SYMX_BINARY) + " run --threads 1 " + config;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::freopen("/dev/null", "w", stdout);
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), nullptr);
    ::_exit(127);
  }
  // wait for the first finished job, then interrupt
  const std::string jobs = dir_ + "/results/jobs";
  for (int i = 0; i < 600; ++i) {
    std::error_code ec;
    int files = 0;
    for (const auto& e : fs::directory_iterator(jobs, ec)) files += e.path().extension() == ".csv";
    if (files >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  if (code == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  EXPECT_EQ(code, 130);
  EXPECT_FALSE(fs::exists(dir_ + "/results/episodes.csv"));
  const Result resumed = Symx("run " + config);
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("already done"));
  EXPECT_EQ(Lines(dir_ + "/results/episodes.csv"), 1 + 2 * 3 * 400);
}

TEST_F(RunCommandTest, ANewSymmetryNeedsOnlyAPluginAndYaml) {
  // mirror_x is built from tests/plugins/mirror_x.cc with symx_add_plugin; the runtime knows nothing of it
  const Result r = Symx("run " + Config("  - {name: flip_x, library: mirror_x, params: {indices: [0, 3, 6]}}\n",
                                        "  flipped: {candidates: [flip_x, [flip_x, reflect_y]]}\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("flipped"), HasSubstr("flip_x+reflect_y")));
  EXPECT_EQ(Lines(dir_ + "/results/jobs/test__m1__flipped.csv"), 2 + 8);
}

TEST_F(RunCommandTest, BadInputsExitNonZeroWithOneLine) {
  const Result missing = Symx("run " + dir_ + "/none.yaml");
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.output, HasSubstr("symx run: " + dir_ + "/none.yaml: cannot open file"));

  const Result plugin = Symx("run " + Config("  - {name: oops, library: no_such_thing}\n"));
  EXPECT_EQ(plugin.status, 1);
  EXPECT_THAT(plugin.output, AllOf(HasSubstr("run.yaml:"), HasSubstr("plugins[2]"),
                                   HasSubstr("plugin library 'no_such_thing' not found")));
  EXPECT_EQ(std::count(plugin.output.begin(), plugin.output.end(), '\n'), 1);

  // bad's view alone is the identity's (a tie, which goes to the identity); composed with
  // reflect_y it is the reflection's, which the critic prefers on about half of the steps
  const Result failing = Symx("run " + Config("  - {name: bad, library: faulty, params: {fail: action}}\n",
                                              "  broken: {candidates: [[reflect_y, bad]]}\n"));
  EXPECT_EQ(failing.status, 1);
  EXPECT_THAT(failing.output, HasSubstr("plugin 'bad': transform_action failed: deliberate failure"));
  EXPECT_FALSE(fs::exists(dir_ + "/results/episodes.csv"));
  EXPECT_FALSE(fs::exists(dir_ + "/results/config.resolved.yaml")) << "no resolved config without results";

  const Result nan = Symx("run --policy nan " + Config("  - {name: bad, library: faulty, params: {nan: action}}\n",
                                                       "  nan: {candidates: [bad], choose: average}\n"));
  EXPECT_EQ(nan.status, 1);
  EXPECT_THAT(nan.output, ::testing::ContainsRegex("job test/m[01]/nan: policy 'nan', episodes 0-7, step 0: "
                                                   "plugin 'bad': transform_action produced NaN or Inf"));
  EXPECT_EQ(std::count(nan.output.begin(), nan.output.end(), '\n'), 2) << nan.output;  // header + error

  testing::WriteText(dir_ + "/models/m2.pt", "garbage");
  const Result model = Symx("run " + Config());
  EXPECT_EQ(model.status, 1);
  EXPECT_THAT(model.output, HasSubstr("m2.pt: not a TorchScript file"));
  // models load on the worker threads; the error is still the first bad file in config order
  testing::WriteText(dir_ + "/models/m3.pt", "");
  for (int attempt = 0; attempt < 5; ++attempt) {
    const Result first = Symx("run --threads 2 " + Config());
    EXPECT_EQ(first.status, 1);
    EXPECT_THAT(first.output, HasSubstr("m2.pt: not a TorchScript file")) << first.output;
    EXPECT_EQ(std::count(first.output.begin(), first.output.end(), '\n'), 1) << first.output;
  }
  fs::remove(dir_ + "/models/m3.pt");

  const Result policy = Symx("run --policy nope " + Config());
  EXPECT_EQ(policy.status, 1);
  EXPECT_THAT(policy.output, HasSubstr("--policy nope: no such policy (have: base, reflection, both)"));
  const Result twice = Symx("run --policy base --policy base " + Config());
  EXPECT_EQ(twice.status, 2);  // a usage error (main.cc)
  EXPECT_THAT(twice.output, HasSubstr("--policy base: given twice"));

  // usage errors: one line, status 2
  for (const char* args : {"run", "frobnicate", "", "verify x.yaml --states -3", "run x.yaml --threads 0"}) {
    const Result usage = Symx(args);
    EXPECT_EQ(usage.status, 2) << args;
    EXPECT_EQ(std::count(usage.output.begin(), usage.output.end(), '\n'), 1) << args << ": " << usage.output;
    EXPECT_THAT(usage.output, HasSubstr("symx: ")) << args;
  }
}

TEST_F(RunCommandTest, VerifyPassesTheShippedSymmetriesAndFailsAWrongOne) {
  const Result ok = Symx("verify " SYMX_SOURCE_DIR "/configs/symmetries.yaml --states 200 --clip-states 50");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_THAT(ok.output, AllOf(HasSubstr("reflect_y: PASS"), HasSubstr("rotate_base: PASS"),
                               HasSubstr("rotate_base+reflect_y: PASS"), HasSubstr("all 6 transforms")));
  const std::string wrong = testing::WriteText(
      dir_ + "/wrong.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
                            "plugins: [{name: flip_x, library: mirror_x}, {name: reflect_y, preset: reflection}]\n");
  const Result bad = Symx("verify " + wrong + " --states 100");
  EXPECT_EQ(bad.status, 3) << "3: not a symmetry; 1 is for errors, 2 for usage";
  EXPECT_THAT(bad.output, AllOf(HasSubstr("flip_x: FAIL"), HasSubstr("reflect_y: PASS"),
                                HasSubstr("1 of 2 transforms are not symmetries")));
  EXPECT_THAT(bad.output, ::testing::ContainsRegex("residual [0-9.e+-]+ at obs\\[[03]\\] ee-(shoulder|goal) x"));
  const Result only = Symx("verify " + wrong + " --plugin reflect_y --states 50");
  EXPECT_EQ(only.status, 0) << only.output;
  EXPECT_THAT(only.output, Not(HasSubstr("flip_x")));
  const Result unknown = Symx("verify " + wrong + " --plugin nope");
  EXPECT_EQ(unknown.status, 1);
  EXPECT_THAT(unknown.output, HasSubstr("--plugin nope: no such plugin or composition (have: flip_x, reflect_y)"));
}

TEST_F(RunCommandTest, PluginsListsWhatItFinds) {
  const Result r = Symx("plugins " + Config());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("reflection     abi 1"), HasSubstr("params [vectors, angle_index, angle_deg]"),
                              HasSubstr("mirror_x"), HasSubstr("wrong_abi      unusable: "),
                              HasSubstr("policy both"), HasSubstr("identity, reflect_y, rotate_base, rotate_base+reflect_y")));
  EXPECT_THAT(Symx("--version").output, HasSubstr("symx 0.1.0"));
}

std::string WithEnv(const std::string& config, const std::string& env) {
  std::string text = ReadFile(config);
  const auto end = text.find('\n');
  return testing::WriteText(config, env + text.substr(end));
}

TEST_F(RunCommandTest, AStatefulPluginGivesTheSameEpisodesWithOneOrTwoThreads) {
  const std::string config = Config("  - {name: st, library: stateful}\n  - {name: st2, library: stateful, params: {step: 0.02}}\n",
                                    "  counted: {candidates: [st]}\n  counted_twice: {candidates: [st, st2, [st, st2]]}\n");
  const Result one = Symx("run -j 1 --output " + dir_ + "/one " + config);
  ASSERT_EQ(one.status, 0) << one.output;
  const Result two = Symx("run -j 2 --output " + dir_ + "/two " + config);
  ASSERT_EQ(two.status, 0) << two.output;
  EXPECT_EQ(ReadFile(dir_ + "/two/episodes.csv"), ReadFile(dir_ + "/one/episodes.csv"));
  EXPECT_EQ(ResultsOf(dir_ + "/two/summary.json"), ResultsOf(dir_ + "/one/summary.json"));
  // and a job's numbers do not depend on which jobs ran before it in the process
  const Result alone = Symx("run -j 1 --policy counted_twice --output " + dir_ + "/alone " + config);
  ASSERT_EQ(alone.status, 0) << alone.output;
  EXPECT_EQ(ReadFile(dir_ + "/alone/jobs/test__m1__counted_twice.csv"),
            ReadFile(dir_ + "/one/jobs/test__m1__counted_twice.csv"));
}

TEST_F(RunCommandTest, AnotherBatchSizeOrChangedModelContentsRecompute) {
  const std::string config = Config();
  ASSERT_EQ(Symx("run " + config).status, 0);
  WithEnv(config, "env: {start: fixed, episodes: 8, seed: 1, batch: 7}");
  const Result batch = Symx("run " + config);
  ASSERT_EQ(batch.status, 0) << batch.output;
  EXPECT_THAT(batch.output, Not(HasSubstr("already done")));
  EXPECT_THAT(Symx("run " + config).output, HasSubstr("6 already done"));
  // same size, same modification time, other contents
  const auto mtime = fs::last_write_time(dir_ + "/models/m0.pt");
  testing::SaveRandomMlpModel(dir_ + "/models/m0.pt", 5);
  fs::last_write_time(dir_ + "/models/m0.pt", mtime);
  EXPECT_THAT(Symx("run " + config).output, HasSubstr("3 already done"));
}

TEST_F(RunCommandTest, AResumedRunWritesTheSameBytesAsAnUninterruptedOne) {
  const std::string config = WithEnv(Config(), "env: {start: random_base, episodes: 12, seed: 4, batch: 5}");
  ASSERT_EQ(Symx("run --output " + dir_ + "/whole " + config).status, 0);
  ASSERT_EQ(Symx("run --output " + dir_ + "/parts " + config).status, 0);
  fs::remove(dir_ + "/parts/jobs/test__m0__both.csv");
  fs::remove(dir_ + "/parts/jobs/test__m1__base.csv");
  testing::WriteText(dir_ + "/parts/jobs/test__m1__reflection.csv", "# fingerprint: truncated\n");
  const Result resumed = Symx("run --output " + dir_ + "/parts " + config);
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("3 already done"));
  for (const char* file : {"/episodes.csv", "/jobs/test__m0__both.csv"}) {
    EXPECT_EQ(ReadFile(dir_ + "/parts" + file), ReadFile(dir_ + "/whole" + file)) << file;
  }
  EXPECT_EQ(ResultsOf(dir_ + "/parts/summary.json"), ResultsOf(dir_ + "/whole/summary.json"));
  // all resumed: still the same bytes
  ASSERT_EQ(Symx("run --output " + dir_ + "/parts " + config).status, 0);
  EXPECT_EQ(ResultsOf(dir_ + "/parts/summary.json"), ResultsOf(dir_ + "/whole/summary.json"));
  EXPECT_EQ(ReadFile(dir_ + "/parts/episodes.csv"), ReadFile(dir_ + "/whole/episodes.csv"));
}

TEST_F(RunCommandTest, ASecondRunIntoTheSameFolderFailsAtOnceNamingTheHolder) {
  const std::string config = Config();
  const OutputLock held(dir_ + "/results");
  const Result r = Symx("run " + config);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.output, HasSubstr(dir_ + "/results: in use by another run (pid " + std::to_string(::getpid()) + ": "));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(dir_ + "/results/jobs/test__m0__base.csv"));
}

TEST_F(RunCommandTest, TheFolderHoldsOneRunsConfigSummaryEpisodesAndFigures) {
  std::string text = ReadFile(Config());
  text.replace(text.find("figures: false"), 14, "figures: true");
  const std::string config = testing::WriteText(dir_ + "/run.yaml", text);
  ASSERT_EQ(Symx("run " + config).status, 0);
  const std::string out = dir_ + "/results";
  ASSERT_TRUE(fs::exists(out + "/fig2_success.png"));
  const std::string resolved = ReadFile(out + "/config.resolved.yaml");
  const std::string summary = ReadFile(out + "/summary.json");
  // a run that fails leaves the previous set whole: its config beside its summary
  const std::string failing = dir_ + "/failing.yaml";
  fs::copy_file(Config("  - {name: bad, library: faulty, params: {fail: action}}\n", "  broken: {candidates: [[reflect_y, bad]]}\n"),
                failing);
  const Result failed = Symx("run --output " + out + " " + failing);
  ASSERT_EQ(failed.status, 1);
  EXPECT_EQ(ReadFile(out + "/config.resolved.yaml"), resolved);
  EXPECT_EQ(ReadFile(out + "/summary.json"), summary);
  EXPECT_TRUE(fs::exists(out + "/fig2_success.png"));
  // a subset run without figures must not leave the full run's figures beside its summary
  const Result subset = Symx("run --policy base --no-figures " + config);
  ASSERT_EQ(subset.status, 0) << subset.output;
  EXPECT_FALSE(fs::exists(out + "/fig2_success.png"));
  EXPECT_FALSE(fs::exists(out + "/fig3_reward.png"));
  EXPECT_THAT(ReadFile(out + "/summary.json"), Not(HasSubstr("\"policy\": \"both\"")));
}

TEST_F(RunCommandTest, AModelPathWithACommaAndQuotesKeepsTheCsvAndResume) {
  testing::SaveRandomMlpModel(dir_ + "/models/a,b \"c\".pt", 2);
  const std::string config = Config();
  ASSERT_EQ(Symx("run " + config).status, 0);
  const auto rows = ParseCsv(ReadFile(dir_ + "/results/episodes.csv"));
  ASSERT_TRUE(rows.has_value());
  ASSERT_EQ(rows->size(), 1u + 3 * 3 * 8);
  int named = 0;
  for (const auto& row : *rows) {
    EXPECT_EQ(row.size(), rows->front().size());
    named += row[1] == dir_ + "/models/a,b \"c\".pt";
  }
  EXPECT_EQ(named, 3 * 8);
  EXPECT_THAT(Symx("run " + config).output, HasSubstr("9 jobs (3 models, 3 policies, 8 episodes each), 9 already done"));
}

TEST_F(RunCommandTest, TempFilesOfKilledRunsAreCleaned) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // its pid no longer runs: like a SIGKILLed symx
  const std::string dead = "." + std::string("tmp.") + std::to_string(child) + ".7.0";
  const std::string live = ".tmp." + std::to_string(::getpid()) + ".7.0";
  fs::create_directories(dir_ + "/results/jobs");
  for (const std::string& f : {"/results/summary.json" + dead, "/results/jobs/test__m0__base.csv" + dead,
                               "/results/jobs/test__m1__base.csv" + live}) {
    testing::WriteText(dir_ + f, "half");
  }
  ASSERT_EQ(Symx("run " + Config()).status, 0);
  EXPECT_FALSE(fs::exists(dir_ + "/results/summary.json" + dead));
  EXPECT_FALSE(fs::exists(dir_ + "/results/jobs/test__m0__base.csv" + dead));
  EXPECT_TRUE(fs::exists(dir_ + "/results/jobs/test__m1__base.csv" + live)) << "a live writer's file stays";
}

TEST_F(RunCommandTest, AFigureThatCannotBeWrittenIsOneLineNamingTheCause) {
  std::string text = ReadFile(Config());
  text.replace(text.find("figures: false"), 14, "figures: true");
  const std::string config = testing::WriteText(dir_ + "/run.yaml", text);
  fs::create_directories(dir_ + "/results/fig2_success.png/occupied");  // the PNG's path is a folder
  const Result r = Symx("run --no-progress " + config);
  ASSERT_EQ(r.status, 0) << r.output;  // the results are written; the figures are a warning
  EXPECT_THAT(r.output, HasSubstr("symx run: warning: no figures drawn: plot_results.py: " + dir_ +
                                  "/results/fig2_success.png: Is a directory\n"));
  EXPECT_THAT(r.output, Not(HasSubstr("Traceback")));
  EXPECT_THAT(r.output, Not(HasSubstr("matplotlib")));
  for (const auto& e : fs::recursive_directory_iterator(dir_ + "/results")) {
    EXPECT_THAT(e.path().string(), Not(HasSubstr(".tmp.")));
  }
}

TEST_F(RunCommandTest, AfterFreshAndCtrlCTheHintIsTheCommandThatResumes) {
  const std::string config = Config("", "", 400);
  const std::string log = dir_ + "/stderr.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::freopen("/dev/null", "w", stdout);
    ::freopen(log.c_str(), "w", stderr);
    ::execl(SYMX_BINARY, SYMX_BINARY, "run", "--fresh", "--threads", "1", config.c_str(), nullptr);
    ::_exit(127);
  }
  const std::string jobs = dir_ + "/results/jobs";
  for (int i = 0; i < 600; ++i) {
    std::error_code ec;
    int files = 0;
    for (const auto& e : fs::directory_iterator(jobs, ec)) files += e.path().extension() == ".csv";
    if (files >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  ASSERT_EQ(WEXITSTATUS(status), 130);
  const std::string message = ReadFile(log);
  const std::string hint = "resume with: symx run --threads 1 " + config + "\n";
  ASSERT_THAT(message, HasSubstr(hint));
  EXPECT_THAT(message, Not(HasSubstr("--fresh")));
  // the hint, run as printed, resumes
  const std::string command = message.substr(message.find("resume with: symx ") + 18);
  const Result resumed = Symx(command.substr(0, command.find('\n')));
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("already done"));
}

TEST_F(RunCommandTest, IsolatedPluginsGiveTheSameEpisodesAndACrashNamesThePlugin) {
  const std::string host = Config();
  ASSERT_EQ(Symx("run --output " + dir_ + "/host " + host).status, 0);
  // the same plugins, each instance in a child process: the same bytes
  std::string text = ReadFile(host);
  for (const char* lib : {"preset: reflection}", "preset: rotation}"}) {
    const auto at = text.find(lib);
    ASSERT_NE(at, std::string::npos);
    text.insert(at + std::string(lib).size() - 1, ", isolate: true");
  }
  const std::string isolated = testing::WriteText(dir_ + "/isolated.yaml", text);
  const Result r = Symx("run --output " + dir_ + "/isolated " + isolated);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(ReadFile(dir_ + "/isolated/episodes.csv"), ReadFile(dir_ + "/host/episodes.csv"));
  // a plugin that segfaults in its action map after 3 good calls: one line, the run fails, symx lives
  const std::string crash = Config(
      "  - {name: boom, library: crashing, isolate: true, params: {fault: segv, in: action, after: 3}}\n",
      "  crashy: {candidates: [boom]}\n");
  const Result c = Symx("run --policy crashy --output " + dir_ + "/crash " + crash);
  EXPECT_EQ(c.status, 1) << c.output;
  EXPECT_EQ(std::count(c.output.begin(), c.output.end(), '\n'), 2) << c.output;  // the plan line and the error
  EXPECT_THAT(c.output, AllOf(HasSubstr("policy 'crashy'"),
                              HasSubstr("plugin 'boom': crashed in transform_action (SIGSEGV)")));
}

TEST_F(RunCommandTest, OutputOptionRefusesTheConfigsOwnFolderAndAFile) {
  const std::string config = Config();
  Result r = Symx("run -o " + dir_ + " " + config);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--output: '" + dir_ + "' is the config's own folder"));
  r = Symx("run -o " + config + " " + config);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("exists and is not a folder"));
  EXPECT_FALSE(fs::exists(dir_ + "/episodes.csv"));
}

}  // namespace
}  // namespace symx
