// RL Zoo's own models on symx: `symx import sb3` on the real files in
// tests/data/sb3/ (see ATTRIBUTION.md) and `symx run` on the pendulum task,
// through the real binary. The mean return of 100 episodes of the base policy
// must agree with RL Zoo's published score within 3 standard errors, which
// proves the importer and the task together (a wrong sign, normalisation, or
// action scale costs far more: a rod left hanging costs up to pi^2 a step, about
// -2000 an episode).
// scripts/results_tables.py counts choose: q wins. And a model for another
// task's sizes is refused with one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_shell.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

const std::string kData = SYMX_SOURCE_DIR "/tests/data/sb3";

testing::ShellResult Symx(const std::string& args) {
  return testing::RunShell(std::string(SYMX_BINARY) + " " + args + " 2>&1");
}

// mean of the `return` column of episodes.csv for one model set and policy
double MeanReturn(const std::string& csv, const std::string& set, const std::string& policy, int* count) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header: model_set,model,policy,episode,seed,return,...
  double sum = 0;
  *count = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string item; std::getline(s, item, ',');) f.push_back(item);
    if (f.size() > 5 && f[0] == set && f[2] == policy) {
      sum += std::stod(f[5]);
      ++*count;
    }
  }
  return *count > 0 ? sum / *count : NAN;
}

TEST(RlZooPendulum, ImportedModelsScoreAsRlZooPublished) {
  const std::string dir = testing::MakeTempDir();
  const auto a2c = Symx("import sb3 " + kData + "/rl_zoo_a2c_Pendulum-v1/Pendulum-v1.zip --vecnormalize " + kData +
                        "/rl_zoo_a2c_Pendulum-v1/vecnormalize.pkl -o " + dir + "/a2c.pt");
  ASSERT_EQ(a2c.status, 0) << a2c.output;
  const auto sac = Symx("import sb3 " + kData + "/rl_zoo_sac_Pendulum-v1/Pendulum-v1.zip -o " + dir + "/sac.pt");
  ASSERT_EQ(sac.status, 0) << sac.output;
  const std::string config = testing::WriteText(
      dir + "/run.yaml",
      "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
      "env: {task: pendulum, episodes: 100, seed: 0}\nmodels: {a2c: a2c.pt, sac: sac.pt}\n"
      "plugins: [{name: reflect, preset: reflection}]\n"
      "policies:\n  base: {candidates: []}\n"
      "  reflection_q: {candidates: [reflect], choose: q, models: [sac]}\n"
      "baseline: base\noutput: out\nfigures: false\n");
  const auto run = Symx("run --no-progress " + config);
  ASSERT_EQ(run.status, 0) << run.output;
  // RL Zoo's benchmark.md: mean +- std of the episode return over 750 episodes
  struct Score {
    const char* set;
    double mean, std;
  };
  for (const Score& s : {Score{"a2c", -162.965, 103.210}, Score{"sac", -156.995, 88.714}}) {
    int n = 0;
    const double mean = MeanReturn(dir + "/out/episodes.csv", s.set, "base", &n);
    ASSERT_EQ(n, 100) << s.set;
    const double standard_error = s.std / std::sqrt(100.0);
    EXPECT_NEAR(mean, s.mean, 3 * standard_error) << s.set << ": mean return of 100 episodes";
  }
  // scripts/results_tables.py reports the steps the reflection won under choose: q (not "averaged")
  const testing::ShellResult table =
      testing::RunShell("/usr/bin/python3 " SYMX_SOURCE_DIR "/scripts/results_tables.py " + dir + "/out 2>&1");
  ASSERT_EQ(table.status, 0) << table.output;
  const std::size_t row = table.output.find("| sac | reflection_q |");
  ASSERT_NE(row, std::string::npos) << table.output;
  const std::string line = table.output.substr(row, table.output.find('\n', row) - row);
  EXPECT_THAT(line, ::testing::EndsWith(" % |"));
  std::filesystem::remove_all(dir);
}

TEST(RlZooPendulum, ModelOfAnotherTasksSizeIsRefusedInOneLine) {
  const std::string dir = testing::MakeTempDir();
  const auto imported =
      Symx("import sb3 " + kData + "/rl_reach_widowx_reach-v1_ppo_sb3-0.10.0a.zip -o " + dir + "/ppo.pt");
  ASSERT_EQ(imported.status, 0) << imported.output;
  const std::string config = testing::WriteText(
      dir + "/run.yaml", "env: {task: widowx_reach, episodes: 2}\nmodels: {ppo: ppo.pt}\nplugins: []\n"
                         "policies: {base: {candidates: []}}\noutput: out\nfigures: false\n");
  const auto run = Symx("run --no-progress " + config);
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_THAT(run.output, HasSubstr(dir + "/ppo.pt: model expects 9 inputs, task widowx_reach gives 15"));
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/episodes.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace symx
