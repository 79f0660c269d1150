// The A2C trainer (models/): learning, determinism, ensemble = alone, export
// through the runtime's loader, the train command's config errors and files,
// and the Python exporter example. Real environment, real files, short runs.
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "symx/envs/seeding.h"
#include "symx/envs/widowx_reach.h"
#include "symx/models/a2c.h"
#include "symx/models/train_command.h"
#include "symx/runtime/atomic_file.h"
#include "symx/runtime/model.h"

namespace fs = std::filesystem;

namespace symx {
namespace {

using ::testing::HasSubstr;

class A2CTest : public ::testing::Test {
 protected:
  void SetUp() override { UseSingleThreadedTorch(); }
};

std::string TempFolder(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("symx_a2c_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// Raw observations from real episodes (random actions), `rows` of them.
std::vector<float> SomeObservations(int rows, uint64_t seed, StartMode start = StartMode::kFixed) {
  WidowXReachOptions options;
  options.start = start;
  WidowXReachBatch env(rows, options);
  env.ResetAll(seed, 0);
  std::vector<float> actions(rows * kActDim), rewards(rows);
  SplitMix64 rng(seed);
  for (int step = 0; step < 30; ++step) {
    for (float& a : actions) a = static_cast<float>(rng.Uniform(-2.0, 2.0));
    env.Step(actions.data(), rewards.data());
  }
  return std::vector<float>(env.observations(), env.observations() + rows * kObsDim);
}

double MeanReturn(const std::vector<EpisodeRecord>& eps, size_t begin, size_t end) {
  double total = 0.0;
  for (size_t i = begin; i < end; ++i) total += eps[i].raw_return;
  return total / static_cast<double>(end - begin);
}

float MaxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  float worst = 0.0f;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    worst = std::max(worst, std::abs(a[i] - b[i]));
  }
  return worst;
}

TEST_F(A2CTest, ShortTrainingRunRaisesTheReturn) {
  A2CEnsemble ens({0}, A2CHyperParams{}, WidowXReachOptions{});
  ens.Train(10000);  // 400k steps, 4000 episodes
  const auto& eps = ens.episodes(0);
  ASSERT_EQ(eps.size(), 4000u);
  const double first = MeanReturn(eps, 0, 500);
  const double last = MeanReturn(eps, eps.size() - 500, eps.size());
  EXPECT_GT(last, first + 1.0) << "first 500 episodes " << first << ", last 500 " << last;
  EXPECT_EQ(ens.steps_per_model(), 400000);
}

TEST_F(A2CTest, ExportedFileGivesTheInMemoryValuesAndActions) {
  A2CEnsemble ens({4, 9}, A2CHyperParams{}, WidowXReachOptions{});
  ens.Train(300);
  const std::string dir = TempFolder("export");
  const std::vector<float> obs = SomeObservations(64, 123);
  for (int m = 0; m < 2; ++m) {
    const std::string path = dir + "/model" + std::to_string(m) + ".pt";
    ens.Export(m, path);
    auto model = ActorCriticModel::Load(path, kObsDim, kActDim);
    std::vector<float> v(64), a(64 * kActDim);
    model->Value(obs.data(), 64, v.data());
    model->Act(obs.data(), 64, a.data());
    EXPECT_LT(MaxAbsDiff(v, ens.Value(m, obs.data(), 64)), 1e-5f);
    EXPECT_LT(MaxAbsDiff(a, ens.ActMean(m, obs.data(), 64)), 1e-5f);
  }
  // no temporary files left behind
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().extension(), ".pt") << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 2);
}

TEST_F(A2CTest, NormalisationLivesInsideTheModule) {
  A2CEnsemble ens({2}, A2CHyperParams{}, WidowXReachOptions{});
  ens.Train(200);
  // the statistics moved away from their initial mean 0 / var 1
  const std::vector<double> stats = ens.ObsStatistics(0);
  EXPECT_GT(std::abs(stats[kObsJoints + 1]), 0.5);  // q2 sits near -1.3
  const std::string path = TempFolder("normalisation") + "/m.pt";
  ens.Export(0, path);
  auto model = ActorCriticModel::Load(path, kObsDim, kActDim);

  const std::vector<float> raw = SomeObservations(32, 77);
  const std::vector<float> normalized = ens.NormalizeObs(0, raw.data(), 32);
  std::vector<float> v(32), a(32 * kActDim);
  model->Value(raw.data(), 32, v.data());  // raw in
  model->Act(raw.data(), 32, a.data());
  EXPECT_LT(MaxAbsDiff(v, ens.ValueNormalized(0, normalized.data(), 32)), 1e-5f);
  EXPECT_LT(MaxAbsDiff(a, ens.ActMeanNormalized(0, normalized.data(), 32)), 1e-5f);
  // and the network on raw numbers is something else
  EXPECT_GT(MaxAbsDiff(v, ens.ValueNormalized(0, raw.data(), 32)), 1e-3f);
}

TEST_F(A2CTest, SameSeedGivesTheSameModel) {
  A2CEnsemble a({7}, A2CHyperParams{}, WidowXReachOptions{});
  A2CEnsemble b({7}, A2CHyperParams{}, WidowXReachOptions{});
  A2CEnsemble c({8}, A2CHyperParams{}, WidowXReachOptions{});
  a.Train(500);
  b.Train(500);
  c.Train(500);
  EXPECT_EQ(a.Parameters(0), b.Parameters(0));
  EXPECT_EQ(a.ObsStatistics(0), b.ObsStatistics(0));
  ASSERT_EQ(a.episodes(0).size(), b.episodes(0).size());
  for (size_t i = 0; i < a.episodes(0).size(); ++i) {
    EXPECT_EQ(a.episodes(0)[i].raw_return, b.episodes(0)[i].raw_return);
  }
  EXPECT_GT(MaxAbsDiff(a.Parameters(0), c.Parameters(0)), 1e-3f);
}

TEST_F(A2CTest, SeedInsideAnEnsembleEqualsTheSeedAlone) {
  for (StartMode start : {StartMode::kFixed, StartMode::kRandomBase}) {
    WidowXReachOptions options;
    options.start = start;
    A2CEnsemble ensemble({3, 11, 5}, A2CHyperParams{}, options);
    A2CEnsemble alone({11}, A2CHyperParams{}, options);
    ensemble.Train(500);  // 20k steps, 200 episodes per model
    alone.Train(500);
    const std::vector<float> pe = ensemble.Parameters(1), pa = alone.Parameters(0);
    EXPECT_LT(MaxAbsDiff(pe, pa), 1e-5f) << StartModeName(start);
    const std::vector<double> se = ensemble.ObsStatistics(1), sa = alone.ObsStatistics(0);
    for (size_t k = 0; k < se.size(); ++k) EXPECT_NEAR(se[k], sa[k], 1e-9);
    const std::vector<float> obs = SomeObservations(16, 5, start);
    EXPECT_LT(MaxAbsDiff(ensemble.Value(1, obs.data(), 16), alone.Value(0, obs.data(), 16)), 1e-5f);
    // evaluation of a model does not depend on its neighbours either
    EXPECT_EQ(ensemble.Evaluate(20)[1], alone.Evaluate(20)[0]);
  }
}

// ---- the train command ----

std::string WriteConfig(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/train.yaml";
  std::ofstream(path) << text;
  return path;
}

// Runs the command on `text`; returns its exit status and stderr.
std::pair<int, std::string> RunOn(const std::string& dir, const std::string& text) {
  const std::string path = WriteConfig(dir, text);
  ::testing::internal::CaptureStderr();
  const int rc = RunTrainCommand(path, false);
  return {rc, ::testing::internal::GetCapturedStderr()};
}

const char* kGoodConfig =
    "task: widowx_reach\nstart: fixed\nseeds: {first: 0, count: 3}\nsteps: 4000\n"
    "ensemble: 2\nthreads: 2\noutput: out\nlog: true\neval_episodes: 10\n";

TEST_F(A2CTest, TrainCommandWritesModelSidecarAndLogAndResumes) {
  const std::string dir = TempFolder("command");
  ::testing::internal::CaptureStdout();
  auto [rc, err] = RunOn(dir, kGoodConfig);
  ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << err;
  for (const char* stem : {"a2c_seed000", "a2c_seed001", "a2c_seed002"}) {
    const std::string base = dir + "/out/" + stem;
    auto model = ActorCriticModel::Load(base + ".pt", kObsDim, kActDim);
    const std::string json = ReadFile(base + ".json");
    EXPECT_THAT(json, HasSubstr("\"steps\": 4000"));
    EXPECT_THAT(json, HasSubstr("\"start\": \"fixed\""));
    EXPECT_THAT(json, HasSubstr("\"eval_success_50mm\""));
    EXPECT_THAT(json, HasSubstr("\"trainer_version\""));
    EXPECT_THAT(ReadFile(base + ".csv"), HasSubstr("episodes,steps,mean_return_last100"));
  }
  // the same seed trained by the command equals the library's model
  A2CEnsemble ens({1}, A2CHyperParams{}, WidowXReachOptions{});
  ens.Train(100);
  auto model = ActorCriticModel::Load(dir + "/out/a2c_seed001.pt", kObsDim, kActDim);
  const std::vector<float> obs = SomeObservations(8, 3);
  std::vector<float> v(8);
  model->Value(obs.data(), 8, v.data());
  EXPECT_LT(MaxAbsDiff(v, ens.Value(0, obs.data(), 8)), 1e-5f);

  // re-running keeps finished models
  const auto before = fs::last_write_time(dir + "/out/a2c_seed000.pt");
  ::testing::internal::CaptureStdout();
  auto [rc2, err2] = RunOn(dir, kGoodConfig);
  const std::string out2 = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc2, 0) << err2;
  EXPECT_THAT(out2, HasSubstr("3 of 3 models already trained"));
  EXPECT_EQ(fs::last_write_time(dir + "/out/a2c_seed000.pt"), before);
}

struct BadConfig {
  std::string name, text, expected;
};

TEST_F(A2CTest, BadConfigsGiveOneLineErrorsAndNoFiles) {
  const std::vector<BadConfig> cases = {
      {"unknown key", "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: 40\noutput: out\nstepz: 3\n",
       "stepz"},
      {"wrong type", "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: many\noutput: out\n",
       "steps"},
      {"missing key", "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: 40\n", "output"},
      {"bad start", "task: widowx_reach\nstart: upside_down\nseeds: [0]\nsteps: 40\noutput: out\n",
       "random_base"},
      {"bad task", "task: cartpole\nstart: fixed\nseeds: [0]\nsteps: 40\noutput: out\n",
       "widowx_reach"},
      {"negative steps", "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: -5\noutput: out\n",
       "steps"},
      {"bad hyperparameter",
       "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: 40\noutput: out\n"
       "hyperparameters: {learning_rat: 0.1}\n",
       "learning_rat"},
      {"bad seeds", "task: widowx_reach\nstart: fixed\nseeds: {first: 0, count: 0}\nsteps: 40\noutput: out\n",
       "count"},
      {"syntax error", "task: widowx_reach\nstart: [fixed\n", "train.yaml"},
      {"bad range",
       "task: widowx_reach\nstart: random_base\nbase_range: [1, -1]\nseeds: [0]\nsteps: 40\noutput: out\n",
       "base_range"},
  };
  for (const auto& c : cases) {
    const std::string dir = TempFolder("bad");
    auto [rc, err] = RunOn(dir, c.text);
    EXPECT_NE(rc, 0) << c.name;
    EXPECT_THAT(err, HasSubstr(dir + "/train.yaml")) << c.name;
    EXPECT_THAT(err, HasSubstr(c.expected)) << c.name;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << c.name << ": " << err;
    EXPECT_FALSE(fs::exists(dir + "/out")) << c.name;
  }
  // a config file that does not exist
  ::testing::internal::CaptureStderr();
  EXPECT_NE(RunTrainCommand("/nonexistent/train.yaml", false), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("/nonexistent/train.yaml"));
}

// Runs a Python command; its exit status (77: the script lacks torch), -1 if it did not run.
int RunPython(const std::string& cmd) {
  if (::access("/usr/bin/python3", X_OK) != 0) return 77;
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void WriteBinary(const std::string& path, const std::vector<float>& floats,
                 const std::vector<double>& doubles) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(floats.data()), floats.size() * sizeof(float));
  out.write(reinterpret_cast<const char*>(doubles.data()), doubles.size() * sizeof(double));
}

// models/tools/a2c_reference.py re-implements SB3's A2C (autograd, torch.optim.RMSprop,
// clip_grad_norm_, VecNormalize) in plain PyTorch on a NumPy twin of the env, with the
// trainer's random streams, from the trainer's initial weights; both must end up with the same
// parameters (float noise ~1e-5; a semantic difference such as a missing time-limit bootstrap
// gives ~0.1).
TEST_F(A2CTest, MatchesThePlainPyTorchSb3Reference) {
  const std::string dir = TempFolder("reference");
  for (StartMode start : {StartMode::kFixed, StartMode::kRandomBase}) {
    const uint64_t seed = start == StartMode::kFixed ? 0 : 3;
    const int updates = 75;  // 3000 steps per model: 3 rounds of time-limit bootstraps
    WidowXReachOptions options;
    options.start = start;
    A2CEnsemble ens({seed}, A2CHyperParams{}, options);
    WriteBinary(dir + "/initial.bin", ens.Parameters(0), {});
    ens.Train(updates);
    WriteBinary(dir + "/final.bin", ens.Parameters(0), ens.ObsStatistics(0));
    const std::string cmd = std::string("/usr/bin/python3 ") + SYMX_SOURCE_DIR +
                            "/models/tools/a2c_reference.py " + std::to_string(seed) + " " +
                            std::to_string(updates) + " " + dir + "/initial.bin " + dir +
                            "/final.bin " + StartModeName(start);
    const int status = RunPython(cmd);
    if (status == 77) GTEST_SKIP() << "/usr/bin/python3 has no torch or numpy";
    EXPECT_EQ(status, 0) << cmd;
  }
}

TEST_F(A2CTest, PythonExporterExampleLoads) {
  const std::string out = TempFolder("python") + "/example.pt";
  const std::string cmd = std::string("/usr/bin/python3 ") + SYMX_SOURCE_DIR +
                          "/models/export_example.py " + out + " > /dev/null";
  const int status = RunPython(cmd);
  if (status == 77) GTEST_SKIP() << "/usr/bin/python3 has no torch";
  ASSERT_EQ(status, 0) << cmd;
  auto model = ActorCriticModel::Load(out, kObsDim, kActDim);
  const std::vector<float> obs = SomeObservations(4, 1);
  std::vector<float> v(4), a(4 * kActDim);
  model->Value(obs.data(), 4, v.data());
  model->Act(obs.data(), 4, a.data());
  for (float x : v) EXPECT_TRUE(std::isfinite(x));
  for (float x : a) EXPECT_TRUE(std::isfinite(x));
}

}  // namespace
}  // namespace symx
