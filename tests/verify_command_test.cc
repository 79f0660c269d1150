// `symx verify` through the real binary: verdict and report on stdout (and
// nothing else there), --json, every allowed --clip-states value, exit
// statuses, --model rollouts through the real model loader, --isolate.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "temp_dir.h"
#include "test_models.h"
#include "run_shell.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int status;
  std::string out, err;
};

// runs symx with stdout and stderr apart
Result Symx(const std::string& args, const std::string& dir) {
  const std::string err_file = dir + "/stderr.txt";
  const std::string command = std::string(SYMX_BINARY) + " " + args + " 2>" + err_file;
  const testing::ShellResult r = testing::RunShell(command);
  std::string err;
  if (FILE* f = std::fopen(err_file.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) err.append(buf, n);
    std::fclose(f);
  }
  return {r.status, r.output, err};
}

const std::string kShipped = SYMX_SOURCE_DIR "/configs/symmetries.yaml";

class VerifyCommandTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir(); }
  std::string Config(const std::string& plugins, const std::string& env = "") {
    return testing::WriteText(dir_ + "/verify.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n" + env +
                                                         "plugins: [" + plugins + "]\n");
  }
  std::string dir_;
};

TEST_F(VerifyCommandTest, EveryAllowedClipStatesValueWorks) {
  for (const char* n : {"0", "1", "7"}) {
    const Result r = Symx("verify " + kShipped + " --states 20 --clip-states " + std::string(n), dir_);
    EXPECT_EQ(r.status, 0) << n << ": " << r.out << r.err;
    EXPECT_EQ(r.err, "") << n;
    EXPECT_THAT(r.out, HasSubstr("all 6 transforms are symmetries"));
    if (std::string(n) == "0") {
      EXPECT_THAT(r.out, HasSubstr("near the +-3.2 joint clip: skipped (--clip-states 0)"));
    }
  }
  EXPECT_EQ(Symx("verify " + kShipped + " --clip-states -1", dir_).status, 2) << "usage error";
}

TEST_F(VerifyCommandTest, VerdictAndReportGoToStdout) {
  const std::string config = Config("{name: flip_x, library: mirror_x}, {name: reflect_y, preset: reflection}");
  const Result r = Symx("verify " + config + " --states 50 --clip-states 10", dir_);
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(r.err, "") << "nothing on stderr for a verdict";
  EXPECT_THAT(r.out, AllOf(HasSubstr("flip_x: FAIL"), HasSubstr("reflect_y: PASS"),
                           HasSubstr("symx verify: 1 of 2 transforms are not symmetries of widowx_reach")));
}

TEST_F(VerifyCommandTest, BatchBugsFailNamingTheCheckTheSizeAndTheRow) {
  // env.batch 7: the run's batch size is among those checked
  const std::string config = Config(
      "{name: row0, library: batch_bugs, params: {bug: row0}}, {name: nan_row, library: batch_bugs, params: {bug: nan_row}}",
      "env: {episodes: 20, batch: 7}\n");
  const Result r = Symx("verify " + config + " --states 50 --clip-states 0", dir_);
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr("row0: FAIL"), HasSubstr("nan_row: FAIL"),
                           HasSubstr("worst batch consistency row: transform_obs of 'row0' on a batch of"),
                           HasSubstr("transform_obs of 'nan_row' on a batch of 7 shuffled rows failed"),
                           HasSubstr("row 3")));
  const Result json = Symx("verify " + config + " --states 50 --clip-states 0 --json", dir_);
  EXPECT_EQ(json.status, 3);
  EXPECT_THAT(json.out, AllOf(HasSubstr("\"batch_sizes\": [1, 7, 13]"), HasSubstr("\"name\": \"batch consistency\""),
                              HasSubstr("\"verdict\": \"fail\""), HasSubstr("\"exit_status\": 3}")));
}

TEST_F(VerifyCommandTest, JsonIsOneObjectWithEveryCheck) {
  const Result r = Symx("verify " + kShipped + " --plugin rotate_base --states 30 --clip-states 5 --json", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_EQ(r.out.substr(r.out.size() - 2), "}\n");
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '{'), std::count(r.out.begin(), r.out.end(), '}'));
  EXPECT_THAT(r.out, AllOf(HasSubstr("\"label\": \"rotate_base\""), HasSubstr("\"name\": \"interior states\""),
                           HasSubstr("\"name\": \"realizable\", \"judged\": true, \"states\": 30, \"within\": 30"),
                           HasSubstr("\"name\": \"in distribution\", \"judged\": false"),
                           HasSubstr("\"name\": \"start states (fixed, seed 0, episodes 0-99)\""),
                           HasSubstr("\"verdict\": \"pass\""), HasSubstr("\"exit_status\": 0")));
  EXPECT_THAT(r.out, Not(HasSubstr("PASS")));
}

TEST_F(VerifyCommandTest, RequireInDistributionJudgesViewsOutsideTheGoalBox) {
  const std::string config = Config("{name: turn, library: turn_to}, {name: reflect_y, preset: reflection}",
                                    "env: {start: random_base}\n");
  const Result warned = Symx("verify " + config + " --states 100 --clip-states 0", dir_);
  EXPECT_EQ(warned.status, 0) << warned.out;
  EXPECT_THAT(warned.out, AllOf(HasSubstr("turn: PASS"), HasSubstr("views outside the task's distribution"),
                                HasSubstr("(WARNING, not judged)")));
  const Result judged = Symx("verify " + config + " --states 100 --clip-states 0 --require-in-distribution", dir_);
  EXPECT_EQ(judged.status, 3);
  EXPECT_THAT(judged.out, AllOf(HasSubstr("turn: FAIL"), HasSubstr("reflect_y: PASS"),
                                HasSubstr("worst in distribution state")));
}

TEST_F(VerifyCommandTest, ChecksTheStatesAModelVisits) {
  testing::SaveRandomMlpModel(dir_ + "/m.pt", 4);
  const std::string config = Config("{name: reflect_y, preset: reflection}, {name: flip_x, library: mirror_x}",
                                    "env: {start: random_base, seed: 5}\n");
  const Result r = Symx("verify " + config + " --states 20 --clip-states 0 --model " + dir_ +
                            "/m.pt --model-episodes 3",
                        dir_);
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr("visited by m.pt (3 episodes)"), HasSubstr("reflect_y: PASS"),
                           HasSubstr("worst realizable state (visited by m.pt (3 episodes))")));
  const Result bad = Symx("verify " + config + " --model " + dir_ + "/none.pt", dir_);
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_THAT(bad.err, AllOf(HasSubstr("symx verify: "), HasSubstr("none.pt")));
}

TEST_F(VerifyCommandTest, IsolateGivesTheSameReportAndNamesAPluginThatCrashes) {
  // the shipped symmetries: the same report in a child process as in the host
  const std::string args = "verify " + kShipped + " --states 30 --clip-states 5";
  const Result host = Symx(args, dir_);
  const Result isolated = Symx(args + " --isolate", dir_);
  EXPECT_EQ(host.status, 0) << host.err;
  EXPECT_EQ(isolated.status, 0) << isolated.err;
  EXPECT_EQ(isolated.out, host.out);
  // a plugin that segfaults inside transform_obs: in the host it would kill
  // verify; isolated it is one line naming the plugin, the call and the signal
  const std::string config = Config("{name: boom, library: crashing, params: {fault: segv, in: obs}}");
  const Result r = Symx("verify " + config + " --states 5 --isolate", dir_);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_THAT(r.err, AllOf(HasSubstr("symx verify: "), HasSubstr("plugin 'boom'"),
                           HasSubstr("crashed in transform_obs (SIGSEGV)")));
  // the same plugin with `isolate: true` in the config, without the flag
  const std::string per_plugin =
      Config("{name: boom, library: crashing, isolate: true, params: {fault: abort, in: action}}");
  const Result a = Symx("verify " + per_plugin + " --states 5", dir_);
  EXPECT_EQ(a.status, 1) << a.out << a.err;
  EXPECT_THAT(a.err, HasSubstr("plugin 'boom': crashed in transform_action (SIGABRT)"));
}

// Transforms are checked on a pool of workers, each with its own plugin
// instances: the report is the same at any thread count, and the first error
// of any worker is the one line.
TEST_F(VerifyCommandTest, ThreadsGiveTheSameReportAndTheFirstErrorIsOneLine) {
  const std::string args = "verify " + kShipped + " --states 40 --clip-states 10 --no-progress";
  const Result one = Symx(args + " -j 1", dir_);
  const Result four = Symx(args + " -j 4", dir_);
  EXPECT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(four.out, one.out);
  EXPECT_EQ(Symx(args + " -j 3 --json", dir_).out, Symx(args + " -j 1 --json", dir_).out);
  EXPECT_EQ(Symx(args + " -j 0", dir_).status, 2) << "usage error";
  // beside good plugins, one that crashes (isolated): one line naming it, at any thread count
  const std::string config = Config(
      "{name: r1, preset: reflection}, {name: boom, library: crashing, isolate: true, params: {fault: segv, in: obs}},"
      " {name: r2, preset: full_mirror}");
  for (const char* j : {"1", "3"}) {
    const Result r = Symx("verify " + config + " --states 5 -j " + std::string(j), dir_);
    EXPECT_EQ(r.status, 1) << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("plugin 'boom': crashed in transform_obs (SIGSEGV)")) << j;
  }
  // two that crash: the first in the config's order is the one named, as with one thread
  const std::string two = Config(
      "{name: first, library: crashing, isolate: true, params: {fault: abort, in: obs}},"
      " {name: second, library: crashing, isolate: true, params: {fault: segv, in: obs}}");
  for (int k = 0; k < 3; ++k) {
    const Result r = Symx("verify " + two + " --states 5 -j 2", dir_);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("plugin 'first': crashed in transform_obs (SIGABRT)")) << r.err;
  }
}

// verify: section and --steps: a reflection about a slightly tilted axis is
// within tolerance for one step and rejected over 20 (tests/plugins/tilted_reflection.cc)
TEST_F(VerifyCommandTest, StepsFromTheVerifySectionAndTheCommandLineWhichWins) {
  const std::string config = testing::WriteText(
      dir_ + "/steps.yaml", "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: pendulum}\n"
                            "plugins: [{name: tilted, library: tilted_reflection}]\nverify: {steps: 20, states: 300, clip_states: 50}\n");
  Result r = Symx("verify " + config, dir_);
  EXPECT_EQ(r.status, 3) << r.out << r.err;
  EXPECT_THAT(r.out, AllOf(HasSubstr("tilted: FAIL (tolerance 1.0e-04, 20 steps from each state)"), HasSubstr("(step ")));
  r = Symx("verify " + config + " --steps 1", dir_);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_THAT(r.out, Not(HasSubstr("steps from each state")));
  r = Symx("verify " + config + " --json", dir_);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.out, AllOf(HasSubstr("\"states\": 300, \"steps\": 20, \"clip_states\": 50"), HasSubstr("\"worst_step\": ")));
  EXPECT_EQ(Symx("verify " + config + " --steps 0", dir_).status, 2) << "usage error";
}

TEST_F(VerifyCommandTest, ABadVerifySectionIsOneLineNamingTheKey) {
  const std::string config = testing::WriteText(
      dir_ + "/bad.yaml", "env: {task: pendulum}\nplugins: [{name: r, preset: reflection}]\nverify:\n  stepz: 2\n");
  const Result r = Symx("verify " + config, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "symx verify: " + config +
                       ":4: verify: unknown key 'stepz' (accepted: steps, states, clip_states, tolerance, seed)\n");
}

}  // namespace
}  // namespace symx
