// The A2C trainer (models/): learning, determinism, ensemble = alone, export
// through the runtime's loader, the train command's config errors and files,
// and the Python exporter example. Real environment, real files, short runs.
#include <pthread.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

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
#include "symx/envs/widowx_task.h"
#include "symx/models/a2c.h"
#include "symx/models/sidecar_json.h"
#include "symx/models/train_command.h"
#include "symx/common/atomic_file.h"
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
  // per process: ctest runs this binary again whole as a2c_trainer_test.avx2, at the same time under -j
  const fs::path dir = fs::path(::testing::TempDir()) / ("symx_a2c_" + std::to_string(::getpid()) + "_" + name);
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
    // this build's export is the program the native engine recognises (runtime/src/trainer_export.cc),
    // and the two engines give the same bits on it
    EXPECT_STREQ(model->engine(), "native") << model->engine_reason();
    auto script = ActorCriticModel::Load(path, kObsDim, kActDim, "widowx_reach", ModelEngine::kTorchScript);
    std::vector<float> sv(64), sa(64 * kActDim);
    script->Value(obs.data(), 64, sv.data());
    script->Act(obs.data(), 64, sa.data());
    EXPECT_EQ(std::memcmp(v.data(), sv.data(), v.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(a.data(), sa.data(), a.size() * sizeof(float)), 0);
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
    EXPECT_THAT(json, HasSubstr("\"engine\": \"native\",\n"));  // where the last bits came from
    EXPECT_THAT(json, HasSubstr("\"machine\": {\"cpu\": "));
    EXPECT_THAT(json, HasSubstr(", \"blas\": \"OpenBLAS 0.3"));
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

// numerics: fast: the ensemble's tanh is Eigen's (native_kernels::FastTanh).
// Deterministic, other bits than exact, close to them before training, and the
// command keeps fast models apart from exact ones (the run key) and says which
// in the sidecar; the file then runs native, as any export.
TEST_F(A2CTest, FastNumericsTrainsOnEigensTanhAndTheSidecarSaysSo) {
  {
    A2CEnsemble probe({0}, A2CHyperParams{}, WidowXReachOptions{});
    if (std::string(probe.engine()) != "native") GTEST_SKIP() << "no native training engine: " << probe.engine_reason();
  }
  const auto task = std::make_shared<const WidowXReachTask>(WidowXReachOptions{});
  A2CEnsemble exact({4}, A2CHyperParams{}, task), fast({4}, A2CHyperParams{}, task, true);
  A2CEnsemble again({4}, A2CHyperParams{}, task, true);
  EXPECT_TRUE(fast.fast_tanh());
  EXPECT_FALSE(exact.fast_tanh());
  const std::vector<float> obs = SomeObservations(64, 9);
  const std::vector<float> ve = exact.ValueNormalized(0, obs.data(), 64), vf = fast.ValueNormalized(0, obs.data(), 64);
  EXPECT_NE(ve, vf);
  EXPECT_LT(MaxAbsDiff(ve, vf), 1e-5f);
  fast.Train(200);
  again.Train(200);
  exact.Train(200);
  EXPECT_EQ(fast.Parameters(0), again.Parameters(0));
  EXPECT_NE(fast.Parameters(0), exact.Parameters(0));

  const std::string dir = TempFolder("fast");
  ::testing::internal::CaptureStdout();
  auto [rc, err] = RunOn(dir, std::string(kGoodConfig) + "numerics: fast\n");
  ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << err;
  const std::string json = ReadFile(dir + "/out/a2c_seed001.json");
  EXPECT_THAT(json, HasSubstr("\"engine\": \"native\",\n  \"numerics\": \"fast\",\n"));
  // the command's model is the library's fast one
  A2CEnsemble one({1}, A2CHyperParams{}, task, true);
  one.Train(100);
  auto model = ActorCriticModel::Load(dir + "/out/a2c_seed001.pt", kObsDim, kActDim, "widowx_reach",
                                      ModelEngine::kAuto, Numerics::kFast);
  EXPECT_STREQ(model->engine(), "native");
  std::vector<float> v(8);
  const std::vector<float> raw = SomeObservations(8, 3);
  model->Value(raw.data(), 8, v.data());
  EXPECT_EQ(v, one.Value(0, raw.data(), 8));
  // exact into the same folder is another run: all three are trained again
  ::testing::internal::CaptureStdout();
  auto [rc2, err2] = RunOn(dir, std::string(kGoodConfig) + "overwrite: true\n");
  const std::string out2 = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc2, 0) << err2;
  EXPECT_THAT(out2, ::testing::Not(HasSubstr("already trained")));
  EXPECT_THAT(ReadFile(dir + "/out/a2c_seed001.json"), HasSubstr("\"numerics\": \"exact\",\n"));
  // where the native engine cannot run, fast is refused before any training, in one line
  ::setenv("SYMX_TRAIN_ENGINE", "libtorch", 1);
  const std::string refused = TempFolder("fast_refused");
  auto [rc3, err3] = RunOn(refused, std::string(kGoodConfig) + "numerics: fast\n");
  ::unsetenv("SYMX_TRAIN_ENGINE");
  EXPECT_EQ(rc3, 1);
  EXPECT_THAT(err3, HasSubstr("train.yaml:10: numerics: fast needs the native training engine, which cannot run "
                              "here: SYMX_TRAIN_ENGINE=libtorch\n"));
  EXPECT_FALSE(fs::exists(refused + "/out"));
}

struct BadConfig {
  std::string name, text, expected;
};

TEST_F(A2CTest, BadConfigsGiveOneLineErrorsAndNoFiles) {
  const std::vector<BadConfig> cases = {
      {"numerics", "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: 40\noutput: out\nnumerics: quick\n",
       "train.yaml:6: numerics: expected exact or fast, got 'quick'"},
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
      {"ensemble too big to evaluate",
       "task: widowx_reach\nstart: fixed\nseeds: {first: 0, count: 10000}\nsteps: 1\nensemble: 10000\n"
       "eval_episodes: 100000\noutput: out\n",
       "ensemble: an ensemble of 10000 models would step 1000000000 environments at once in its evaluation"},
      {"bad seeds", "task: widowx_reach\nstart: fixed\nseeds: {first: 0, count: 0}\nsteps: 40\noutput: out\n",
       "count"},
      {"syntax error", "task: widowx_reach\nstart: [fixed\n", "train.yaml"},
      {"seeds wrap past 2^64",
       "task: widowx_reach\nstart: fixed\nseeds: {first: 18446744073709551615, count: 2}\nsteps: 40\n"
       "output: out\n",
       "seeds.first 18446744073709551615 with seeds.count 2 runs past the largest seed"},
      {"max_grad_norm 0",
       "task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: 40\noutput: out\n"
       "hyperparameters: {max_grad_norm: 0}\n",
       "max_grad_norm: expected a norm > 0, got 0 (omit the key"},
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

// These checks need /usr/bin/python3 with torch and numpy; without them they fail (a skipped
// faithfulness check would pass unnoticed).
constexpr const char* kNoTorch =
    "/usr/bin/python3 or its torch/numpy is missing: install python3-torch python3-numpy "
    "(scripts/setup.sh does)";

// Runs a Python command; its exit status (77: no python3, or the script lacks torch), -1 if it
// did not run.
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
    ASSERT_NE(status, 77) << kNoTorch;
    EXPECT_EQ(status, 0) << cmd;
  }
}

TEST_F(A2CTest, PythonExporterExampleLoads) {
  const std::string out = TempFolder("python") + "/example.pt";
  const std::string cmd = std::string("/usr/bin/python3 ") + SYMX_SOURCE_DIR +
                          "/models/export_example.py " + out + " > /dev/null";
  const int status = RunPython(cmd);
  ASSERT_NE(status, 77) << kNoTorch;
  ASSERT_EQ(status, 0) << cmd;
  auto model = ActorCriticModel::Load(out, kObsDim, kActDim);
  const std::vector<float> obs = SomeObservations(4, 1);
  std::vector<float> v(4), a(4 * kActDim);
  model->Value(obs.data(), 4, v.data());
  model->Act(obs.data(), 4, a.data());
  for (float x : v) EXPECT_TRUE(std::isfinite(x));
  for (float x : a) EXPECT_TRUE(std::isfinite(x));
}

// ---- reliability: divergence, resume, paths, threads, streams ----

A2CHyperParams DivergingHyperParams() {
  // an entropy bonus this large drives log_std up by ~10 per update: std overflows in ~10
  A2CHyperParams hp;
  hp.ent_coef = 1e6;
  hp.learning_rate = 1.0;
  return hp;
}

TEST_F(A2CTest, DivergedTrainingIsAnErrorNamingTheSeed) {
  A2CEnsemble ens({2, 5}, DivergingHyperParams(), WidowXReachOptions{});
  try {
    ens.Train(200);
    FAIL() << "expected the training to diverge";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("seed 2: training diverged at update "));
    EXPECT_THAT(e.what(), HasSubstr("try a smaller learning_rate"));
  }
  EXPECT_LT(ens.updates(), 200);
  // through the command: one line, exit 1, no model file
  const std::string dir = TempFolder("diverge");
  auto [rc, err] = RunOn(dir,
                         "task: widowx_reach\nstart: fixed\nseeds: [3]\nsteps: 8000\noutput: out\n"
                         "hyperparameters: {ent_coef: 1000000, learning_rate: 1.0}\n");
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(err, HasSubstr("training failed: seed 3: training diverged at update"));
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir + "/out/a2c_seed003.pt"));
  EXPECT_FALSE(fs::exists(dir + "/out/a2c_seed003.json"));
}

TEST_F(A2CTest, MaxGradNormMustBePositive) {
  A2CHyperParams hp;
  hp.max_grad_norm = 0.0;
  EXPECT_THROW(A2CEnsemble({0}, hp, WidowXReachOptions{}), std::invalid_argument);
}

TEST(SidecarJson, TopLevelStringsOnlyAndStrict) {
  const auto f = JsonTopLevelStrings(
      "{\"a\": \"x\\\"y\\u00e9\", \"n\": [1, -2.5e3, {\"run_key\": \"inner\"}], \"t\": true,\n"
      " \"o\": {\"k\": null}, \"run_key\": \"top\"}\n");
  EXPECT_EQ(f.size(), 2u);
  EXPECT_EQ(f.at("a"), "x\"y\xc3\xa9");
  EXPECT_EQ(f.at("run_key"), "top");
  for (const char* bad : {"", "{", "{\"a\": \"b\"", "{\"a\": \"b\"} x", "{\"a\": 01}", "[1]",
                          "{\"a\": \"b\", \"a\": \"c\"}", "{\"a\": tru}", "{\"a\": \"\\x\"}",
                          "{\"a\": \"b\",}"}) {
    EXPECT_THROW(JsonTopLevelStrings(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(JsonTopLevelStrings("{\"a\": " + std::string(100, '[') + std::string(100, ']') + "}"),
               std::invalid_argument);
}

const char* kOneSeedConfig =
    "task: widowx_reach\nstart: fixed\nseeds: [4]\nsteps: 400\noutput: out\neval_episodes: 2\n";

TEST_F(A2CTest, ResumeReadsTheSidecarsRunKeyField) {
  const std::string dir = TempFolder("resume");
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(RunOn(dir, kOneSeedConfig).first, 0);
  ::testing::internal::GetCapturedStdout();
  const std::string json_path = dir + "/out/a2c_seed004.json";
  const std::string good = ReadFile(json_path);
  const std::string key = JsonTopLevelStrings(good).at("run_key");

  auto rerun_trains = [&](const std::string& sidecar) {
    WriteFileAtomically(json_path, sidecar);
    ::testing::internal::CaptureStdout();
    const int rc = RunOn(dir, kOneSeedConfig).first;
    const std::string out = ::testing::internal::GetCapturedStdout();
    EXPECT_EQ(rc, 0);
    return out.find("already trained") == std::string::npos;
  };
  // the same file: kept
  EXPECT_FALSE(rerun_trains(good));
  // truncated after the run_key (a torn write by some other tool): trained again, made whole
  const size_t cut = good.find("\"run_key\"");
  ASSERT_NE(cut, std::string::npos);
  EXPECT_TRUE(rerun_trains(good.substr(0, good.find('\n', cut))));
  EXPECT_EQ(JsonTopLevelStrings(ReadFile(json_path)).at("run_key"), key);
  // the key only inside another field, the top-level run_key another: trained again
  std::string other = good;
  other.replace(other.find(key), key.size(), "0000000000000000");
  other.insert(1, "\n  \"previous\": {\"run_key\": \"" + key + "\"},");
  EXPECT_TRUE(rerun_trains(other));
}

TEST_F(A2CTest, SidecarRecordsTheConfigRelativeToTheModelFolder) {
  const std::string dir = TempFolder("relative");
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(RunOn(dir, kOneSeedConfig).first, 0);
  ::testing::internal::GetCapturedStdout();
  const auto fields = JsonTopLevelStrings(ReadFile(dir + "/out/a2c_seed004.json"));
  EXPECT_EQ(fields.at("config"), "../train.yaml");
  EXPECT_EQ(fields.at("trainer_version"), "2.0.0");
}

// Shipped files hold no path of the machine that made them.
TEST(ShippedModels, HoldNoAbsolutePaths) {
  int sidecars = 0;
  for (const auto& entry : fs::recursive_directory_iterator(std::string(SYMX_SOURCE_DIR) + "/models")) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string();
    const std::string text = ReadFile(path);
    EXPECT_EQ(text.find("/work/"), std::string::npos) << path;
    EXPECT_EQ(text.find("/home/"), std::string::npos) << path;
    if (entry.path().extension() == ".json") {
      const auto fields = JsonTopLevelStrings(text);
      if (fields.count("importer")) continue;  // models/pendulum/: imported (symx import sb3), not trained
      ASSERT_EQ(fields.count("config"), 1u) << path;
      const std::string config = fields.at("config");
      EXPECT_FALSE(config.empty() || config[0] == '/') << path << ": " << config;
      EXPECT_TRUE(fs::is_regular_file(entry.path().parent_path() / config)) << path << ": " << config;
      ++sidecars;
    }
  }
  EXPECT_EQ(sidecars, 300);  // exp1, random, reacher
}

// In a death test's child: room in the address space for one 512 MB thread stack, not two.
void TrainWithRoomForOneThread(const std::string& path) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, size_t{512} << 20);
  pthread_setattr_default_np(&attr);
  long pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  const rlim_t now = static_cast<rlim_t>(pages) * ::sysconf(_SC_PAGESIZE);
  const rlimit limit{now + (rlim_t{800} << 20), now + (rlim_t{800} << 20)};
  ::setrlimit(RLIMIT_AS, &limit);
  const int rc = RunTrainCommand(path, false);
  std::_Exit(rc == 1 ? 42 : 43);
}

// A thread that cannot be created: the started ones are joined and one line says why (before,
// the std::thread vector was destroyed with a running thread: std::terminate, exit 134).
TEST_F(A2CTest, ThreadCreationFailureIsOneLineNotTerminate) {
#if defined(__SANITIZE_ADDRESS__)
  // ASan reserves terabytes of shadow address space, so RLIMIT_AS cannot make room for exactly
  // one thread there; the Release suite runs this test.
  GTEST_SKIP() << "not under AddressSanitizer (RLIMIT_AS)";
#endif
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string dir = TempFolder("threads");
  const std::string path = WriteConfig(
      dir, "task: widowx_reach\nstart: fixed\nseeds: [0, 1]\nsteps: 400\nensemble: 1\nthreads: 2\n"
           "output: out\neval_episodes: 1\n");
  EXPECT_EXIT(TrainWithRoomForOneThread(path),
      ::testing::ExitedWithCode(42), "threads: cannot start 2 worker threads: only 1 could be created \\(.*\\); lower threads");
}

// Training episodes come from the training streams, not from `symx run`'s: the observation
// statistics after the reset batch are the mean of the training episodes' first observations.
TEST_F(A2CTest, TrainsOnItsOwnEpisodeStreams) {
  A2CEnsemble ens({0}, A2CHyperParams{}, WidowXReachOptions{});
  const std::vector<double> stats = ens.ObsStatistics(0);
  const int n = A2CHyperParams{}.n_envs;
  WidowXReachBatch train(n), eval(n);
  double train_mean = 0.0, eval_mean = 0.0;
  for (int k = 0; k < n; ++k) {
    train.ResetTraining(k, 0, k);
    eval.Reset(k, 0, k);
    train_mean += train.observation(k)[kObsGoal] / n;
    eval_mean += eval.observation(k)[kObsGoal] / n;
  }
  const double count = n + 1e-4;  // RunningMeanStd starts at count 1e-4, mean 0
  EXPECT_NEAR(stats[kObsGoal], train_mean * n / count, 1e-6);
  EXPECT_GT(std::abs(stats[kObsGoal] - eval_mean * n / count), 1e-3);
}


// The hyperparameters' one schema (models/src/hyperparameters.h) drives the
// sidecar JSON (and through it the run key): it writes what the writer before
// it wrote into the shipped sidecars; and docs/models.md holds the table it prints.
// the sidecar line of the hyperparameters in a sidecar's text
std::string HyperparametersLine(const std::string& json) {
  const size_t at = json.find("\"hyperparameters\": ");
  return at == std::string::npos ? "" : json.substr(at, json.find('\n', at) - at);
}

TEST_F(A2CTest, SidecarHyperparametersAreWrittenAsTheShippedModelsRecordThem) {
  const std::string dir = TempFolder("schema");
  ::testing::internal::CaptureStdout();
  auto [rc, err] = RunOn(dir, kGoodConfig);
  ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << err;
  const std::string written = HyperparametersLine(ReadFile(dir + "/out/a2c_seed000.json"));
  const std::string shipped =
      HyperparametersLine(ReadFile(std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.json"));
  ASSERT_FALSE(shipped.empty());
  EXPECT_EQ(written, shipped);  // defaults, widowx_reach's action bounds [-2, 2]
}

TEST(TrainSchema, DocsHoldTheTableItPrints) {
  testing::internal::CaptureStdout();
  ASSERT_EQ(PrintTrainSchema(), 0);
  const std::string table = testing::internal::GetCapturedStdout();
  EXPECT_THAT(table, HasSubstr("| `hyperparameters.gamma` | `0.99` | a discount in [0, 1] | discount |"));
  EXPECT_THAT(ReadFile(std::string(SYMX_SOURCE_DIR) + "/docs/models.md"), HasSubstr(table));
}

}  // namespace
}  // namespace symx
