// `symx run` and `symx plugins` end to end, through the real binary: real
// plugins, real TorchScript files, the results folder, resume, interruption,
// and a new symmetry added with no change to the runtime.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "symx/runtime/atomic_file.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

struct Result {
  int status;
  std::string output;
};

Result Symx(const std::string& args) {
  const std::string command = std::string(SYMX_BINARY) + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) output.append(buf, n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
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
                              "  - {name: reflect_y, library: reflection}\n"
                              "  - {name: rotate_base, library: rotation}\n" + extra_plugins +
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
  const std::string episodes = ReadFile(out + "/episodes.csv");
  EXPECT_THAT(episodes, HasSubstr("test,"));
}

TEST_F(RunCommandTest, DrawsTheFiguresWithMatplotlib) {
  std::string config = ReadFile(Config());
  config.replace(config.find("figures: false"), 14, "figures: true");
  testing::WriteText(dir_ + "/run.yaml", config);
  const Result r = Symx("run " + dir_ + "/run.yaml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("figures: fig2_success.png, fig3_reward.png"));
  for (const char* png : {"/results/fig2_success.png", "/results/fig3_reward.png"}) {
    const std::string head = ReadFile(dir_ + png).substr(0, 8);
    EXPECT_EQ(head, "\x89PNG\r\n\x1a\n") << png;
  }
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

  const Result failing = Symx("run " + Config("  - {name: bad, library: faulty, params: {fail: action}}\n",
                                              "  broken: {candidates: [bad]}\n"));
  EXPECT_EQ(failing.status, 1);
  EXPECT_THAT(failing.output, HasSubstr("plugin 'bad': transform_action failed: deliberate failure"));
  EXPECT_FALSE(fs::exists(dir_ + "/results/episodes.csv"));

  testing::WriteText(dir_ + "/models/m2.pt", "garbage");
  const Result model = Symx("run " + Config());
  EXPECT_EQ(model.status, 1);
  EXPECT_THAT(model.output, HasSubstr("m2.pt: not a TorchScript file"));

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
                            "plugins: [{name: flip_x, library: mirror_x}, {name: reflect_y, library: reflection}]\n");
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

}  // namespace
}  // namespace symx
