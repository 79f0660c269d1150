// The task interface (envs/task.h) and its registry: every registered task
// keeps the contract the runtime, verify and the trainer rely on; point_mass's
// dynamics; and point_mass end to end through the real symx binary (train,
// verify, run), a task nothing in runtime/, plugins/ or models/ names.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_shell.h"
#include "symx/envs/point_mass.h"
#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"
#include "symx/envs/widowx_reach.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

TEST(TaskRegistry, ListsEachTaskOnceUnderItsSpecName) {
  std::vector<std::string> names;
  for (const auto& entry : Tasks()) {
    names.push_back(entry.name);
    EXPECT_EQ(MakeTask(entry.name)->spec().name, entry.name);
  }
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("widowx_reach", "point_mass", "pendulum", "reacher"));
  EXPECT_EQ(FindTask("nope"), nullptr);
  EXPECT_EQ(TaskNameList(), "'widowx_reach', 'point_mass', 'pendulum' or 'reacher'");
}

TEST(TaskRegistry, RefusesUnknownTasksAndOptionsNamingThem) {
  EXPECT_THROW(MakeTask("cartpole"), std::invalid_argument);
  try {
    MakeTask("point_mass", {{"base_range", "0 1"}});
    FAIL() << "point_mass has no base_range";
  } catch (const TaskOptionError& e) {
    EXPECT_EQ(e.key(), "base_range");
    EXPECT_THAT(e.what(), HasSubstr("task point_mass has no option 'base_range'"));
  }
  try {
    MakeTask("widowx_reach", {{"base_range", "-1 x"}});
    FAIL();
  } catch (const TaskOptionError& e) {
    EXPECT_EQ(e.key(), "base_range");
    EXPECT_THAT(e.what(), HasSubstr("expected a finite number, got 'x'"));
  }
  EXPECT_THROW(MakeTask("point_mass", {{"start", "corner"}}), TaskOptionError);
}

TEST(TaskRegistry, OptionsReadBackToTheSameTask) {
  const auto task = MakeTask("widowx_reach", {{"start", "random_base"}, {"base_range", "-0.5 0.25"}});
  const auto again = MakeTask("widowx_reach", task->Options());
  EXPECT_EQ(again->Options(), task->Options());
  EXPECT_EQ(task->StartLabel(), "random_base");
  EXPECT_EQ(ExactText(0.1), "0.1");
  EXPECT_EQ(ExactText(-3.141592653589793), "-3.141592653589793");
}

// The contract, for every registered task.
class EveryTask : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryTask, SpecIsConsistent) {
  const auto task = MakeTask(GetParam());
  const TaskSpec& s = task->spec();
  EXPECT_GT(s.obs_dim, 0);
  EXPECT_GT(s.act_dim, 0);
  EXPECT_EQ(static_cast<int>(s.obs_names.size()), s.obs_dim);
  EXPECT_EQ(static_cast<int>(s.action_names.size()), s.act_dim);
  ASSERT_EQ(static_cast<int>(s.action_low.size()), s.act_dim);
  ASSERT_EQ(static_cast<int>(s.action_high.size()), s.act_dim);
  for (int j = 0; j < s.act_dim; ++j) EXPECT_LT(s.action_low[j], s.action_high[j]);
  EXPECT_GT(s.episode_steps, 0);
  EXPECT_GT(s.state_dim(), 0);
  EXPECT_FALSE(s.metrics.empty());
  EXPECT_FALSE(s.success.empty());
  EXPECT_FALSE(s.near_bounds.empty());
}

TEST_P(EveryTask, ResetDependsOnSeedAndEpisodeOnly) {
  const auto task = MakeTask(GetParam());
  const int d = task->spec().obs_dim;
  auto a = task->MakeBatch(3), b = task->MakeBatch(1);
  a->Reset(2, 7, 11);
  b->Reset(0, 7, 11);
  EXPECT_EQ(std::vector<float>(a->observations() + 2 * d, a->observations() + 3 * d),
            std::vector<float>(b->observations(), b->observations() + d));
  b->Reset(0, 7, 12);
  EXPECT_NE(std::vector<float>(a->observations() + 2 * d, a->observations() + 3 * d),
            std::vector<float>(b->observations(), b->observations() + d));
  b->ResetTraining(0, 7, 11);  // training streams are apart from evaluation ones
  EXPECT_NE(std::vector<float>(a->observations() + 2 * d, a->observations() + 3 * d),
            std::vector<float>(b->observations(), b->observations() + d));
}

TEST_P(EveryTask, StateRoundTripsThroughGetSetAndTheObservation) {
  const auto task = MakeTask(GetParam());
  const TaskSpec& s = task->spec();
  auto env = task->MakeBatch(2);
  SplitMix64 rng(5);
  std::vector<double> state(s.state_dim()), back(s.state_dim()), from_obs(s.state_dim());
  std::vector<float> action(s.act_dim);
  for (int n = 0; n < 50; ++n) {
    task->SampleState(rng, n % 2 == 1, state.data(), action.data());
    env->SetState(0, state.data());
    EXPECT_EQ(env->step_count(0), 0);
    env->GetState(0, back.data());
    EXPECT_EQ(back, state);
    // the state the observation encodes reproduces the observation
    task->StateFromObservation(env->observations(), from_obs.data());
    env->SetState(1, from_obs.data());
    for (int i = 0; i < s.obs_dim; ++i) EXPECT_NEAR(env->observations()[s.obs_dim + i], env->observations()[i], 1e-6);
    // a reset state is in the task's own distribution, as a start
    std::vector<double> outside(s.obs_dim);
    env->Reset(0, 3, n);
    task->OutOfDistribution(env->observations(), true, outside.data());
    for (double o : outside) EXPECT_LE(o, 1e-6);  // float observations of double states
  }
}

TEST_P(EveryTask, EpisodesEndByTheTimeLimitWithMetricsAndSuccess) {
  const auto task = MakeTask(GetParam());
  const TaskSpec& s = task->spec();
  auto env = task->MakeBatch(2);
  env->Reset(0, 1, 0);
  env->Reset(1, 1, 1);
  std::vector<float> actions(2 * s.act_dim, 0.0f), rewards(2);
  for (int t = 0; t < s.episode_steps; ++t) {
    EXPECT_FALSE(env->done(0));
    env->Step(actions.data(), rewards.data());
  }
  EXPECT_TRUE(env->done(0));
  EXPECT_TRUE(env->truncated(0));
  EXPECT_THROW(env->Step(actions.data(), rewards.data()), std::logic_error);
  std::vector<double> metrics(s.metrics.size());
  env->Metrics(0, metrics.data());
  for (double m : metrics) EXPECT_TRUE(std::isfinite(m));
  env->Reset(0, 1, 0);
  env->Reset(1, 1, 1);
  actions[0] = std::nanf("");
  EXPECT_THROW(env->Step(actions.data(), rewards.data()), BadActionError);
  EXPECT_EQ(env->step_count(1), 0) << "no slot steps when one action is bad";
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryTask, ::testing::Values("widowx_reach", "point_mass", "pendulum", "reacher"));

TEST(PointMass, StepsClipsAndRewards) {
  PointMassBatch env(1, {});
  const double start[4] = {0.0, 0.0, 0.3, -0.4};
  env.SetState(0, start);
  const float* o = env.observations();
  EXPECT_EQ(std::vector<float>(o, o + 6), (std::vector<float>{0, 0, 0.3f, -0.4f, 0.3f, -0.4f}));
  const float a[2] = {1.0f, -3.0f};  // the second component clips to -1
  const float r = env.StepOne(0, a);
  EXPECT_FLOAT_EQ(o[0], 0.05f);
  EXPECT_FLOAT_EQ(o[1], -0.05f);
  EXPECT_NEAR(r, -std::hypot(0.25, 0.35), 1e-6);
  double m[2];
  env.Metrics(0, m);
  EXPECT_NEAR(m[0], std::hypot(0.25, 0.35), 1e-12);
  EXPECT_FALSE(env.Success(0));
  // the arena wall holds
  const double at_wall[4] = {0.99, 0.0, 0.0, 0.0};
  env.SetState(0, at_wall);
  const float push[2] = {1.0f, 0.0f};
  env.StepOne(0, push);
  EXPECT_FLOAT_EQ(o[0], 1.0f);
  // success: within 0.05 after some step
  const double near_goal[4] = {0.0, 0.0, 0.06, 0.0};
  env.SetState(0, near_goal);
  env.StepOne(0, push);
  EXPECT_TRUE(env.Success(0));
}

TEST(PointMass, RandomStartsStayInTheArenaAndCenterStartsAtTheOrigin) {
  const auto center = MakeTask("point_mass"), random = MakeTask("point_mass", {{"start", "random"}});
  auto a = center->MakeBatch(1), b = random->MakeBatch(1);
  bool moved = false;
  for (int k = 0; k < 100; ++k) {
    a->Reset(0, 0, k);
    b->Reset(0, 0, k);
    EXPECT_EQ(a->observations()[0], 0.0f);
    EXPECT_LE(std::abs(b->observations()[0]), 1.0f);
    EXPECT_LE(std::abs(b->observations()[4]), 0.8f);
    moved = moved || b->observations()[0] != 0.0f;
  }
  EXPECT_TRUE(moved);
}

// ---- end to end through the symx binary ----

struct Result {
  int status;
  std::string out;
};

Result Symx(const std::string& args) {
  const testing::ShellResult r = testing::RunShell(std::string(SYMX_BINARY) + " " + args + " 2>&1");
  return {r.status, r.output};
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class PointMassEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir());
    testing::WriteText(*dir_ + "/train.yaml",
                       "task: point_mass\nseeds: {first: 0, count: 3}\nsteps: 40000\nensemble: 3\n"
                       "threads: 1\noutput: models\nlog: false\neval_episodes: 20\n");
    train_ = new Result(Symx("train " + *dir_ + "/train.yaml"));
    testing::WriteText(*dir_ + "/run.yaml",
                       "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
                       "env: {task: point_mass, start: center, episodes: 20, seed: 1000}\n"
                       "models:\n  pm: models/*.pt\n"
                       "plugins:\n"
                       "  - {name: mirror_y, preset: mirror_y}\n"
                       "  - {name: mirror_x, library: reflection, params: {obs_negate: [0, 2, 4], action_negate: [0]}}\n"
                       "policies:\n"
                       "  base: {candidates: []}\n"
                       "  mirror: {candidates: [mirror_y]}\n"
                       "  both: {candidates: [mirror_y, mirror_x, [mirror_y, mirror_x]]}\n"
                       "baseline: base\noutput: results\nfigures: false\n");
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete train_;
  }
  static std::string* dir_;
  static Result* train_;
};
std::string* PointMassEndToEnd::dir_ = nullptr;
Result* PointMassEndToEnd::train_ = nullptr;

TEST_F(PointMassEndToEnd, TrainWritesModelsForTheTasksSizes) {
  ASSERT_EQ(train_->status, 0) << train_->out;
  const std::string sidecar = ReadAll(*dir_ + "/models/a2c_seed001.json");
  EXPECT_THAT(sidecar, HasSubstr("\"task\": \"point_mass\""));
  EXPECT_THAT(sidecar, HasSubstr("\"start\": \"center\""));
  EXPECT_THAT(sidecar, HasSubstr("\"obs_dim\": 6"));
  EXPECT_THAT(sidecar, HasSubstr("\"act_dim\": 2"));
  // a second run keeps the models it finds
  EXPECT_THAT(Symx("train " + *dir_ + "/train.yaml").out, HasSubstr("3 of 3 models already trained"));
}

TEST_F(PointMassEndToEnd, VerifyAcceptsTheMirrorsAndRejectsABrokenOne) {
  const Result ok = Symx("verify " + *dir_ + "/run.yaml --states 200 --clip-states 50");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_THAT(ok.out, HasSubstr("all 3 transforms are symmetries of point_mass"));
  EXPECT_THAT(ok.out, HasSubstr("near the arena wall"));
  testing::WriteText(*dir_ + "/wrong.yaml",
                     "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\nenv: {task: point_mass}\n"
                     "plugins: [{name: half, library: reflection, params: {obs_negate: [1, 3], action_negate: [1]}}]\n");
  const Result bad = Symx("verify " + *dir_ + "/wrong.yaml --states 100 --clip-states 0");
  EXPECT_EQ(bad.status, 3) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("obs[3] goal-position y"));  // g - p: p's y mirrored, g's not
  EXPECT_THAT(bad.out, HasSubstr("worst realizable state: position = ("));
}

TEST_F(PointMassEndToEnd, RunWritesTheTasksMetrics) {
  ASSERT_EQ(train_->status, 0) << train_->out;
  const Result r = Symx("run --no-progress " + *dir_ + "/run.yaml");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string episodes = ReadAll(*dir_ + "/results/episodes.csv");
  EXPECT_EQ(episodes.substr(0, episodes.find('\n')),
            "model_set,model,policy,episode,seed,return,min_distance,final_distance,success,wins,mean_value_gap,"
            "steps,first_success_step,view_share,start_x,start_y,start_goal_x,start_goal_y");
  EXPECT_THAT(ReadAll(*dir_ + "/results/summary.json"), HasSubstr("\"policy\": \"both\""));
  EXPECT_THAT(ReadAll(*dir_ + "/results/config.resolved.yaml"), HasSubstr("task: point_mass"));
  // resumed from its job files: nothing runs twice
  EXPECT_THAT(Symx("run --no-progress " + *dir_ + "/run.yaml").out, HasSubstr("9 already done"));
}

// An episode that the task ends early (terminate: true) goes through the
// trainer (its rollouts and its evaluation) and symx run.
TEST_F(PointMassEndToEnd, TrainAndRunHandleEpisodesThatEndAtTheGoal) {
  testing::WriteText(*dir_ + "/train_t.yaml",
                     "task: point_mass\nterminate: true\nseeds: {first: 0, count: 1}\nsteps: 20000\n"
                     "ensemble: 1\nthreads: 1\noutput: models_t\nlog: false\neval_episodes: 20\n");
  const Result train = Symx("train " + *dir_ + "/train_t.yaml");
  ASSERT_EQ(train.status, 0) << train.out;
  EXPECT_THAT(ReadAll(*dir_ + "/models_t/a2c_seed000.json"), HasSubstr("\"terminate\": \"true\""));
  testing::WriteText(*dir_ + "/run_t.yaml",
                     "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
                     "env: {task: point_mass, terminate: true, episodes: 20, seed: 1000}\n"
                     "models:\n  pm: models_t/*.pt\n"
                     "plugins: [{name: mirror_y, preset: mirror_y}]\n"
                     "policies:\n  base: {candidates: []}\n  mirror: {candidates: [mirror_y]}\n"
                     "baseline: base\noutput: results_t\nfigures: false\n");
  const Result run = Symx("run --no-progress " + *dir_ + "/run_t.yaml");
  ASSERT_EQ(run.status, 0) << run.out;
  EXPECT_THAT(ReadAll(*dir_ + "/results_t/config.resolved.yaml"), HasSubstr("terminate: true"));
}

TEST(TasksCommand, ListsEveryTaskWithItsKeysAndPresets) {
  const Result r = Symx("tasks");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const auto& entry : Tasks()) {
    EXPECT_THAT(r.out, HasSubstr(entry.name + ": "));
    for (const auto& o : entry.options) EXPECT_THAT(r.out, HasSubstr("    " + o.key + ": "));
    for (const auto& p : MakeTask(entry.name)->Presets()) {
      EXPECT_THAT(r.out, HasSubstr("    " + p.name + ": library " + p.library));
    }
  }
  EXPECT_THAT(r.out, HasSubstr("rotation: library rotation {vectors: [0 3 6], angle_index: [9]}"));
}

TEST_F(PointMassEndToEnd, ATaskOptionErrorNamesTheFileLineAndKey) {
  const std::string config = testing::WriteText(*dir_ + "/bad.yaml",
                                                "env: {task: point_mass, start: corner}\nplugins: []\n");
  const Result r = Symx("verify " + config);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr(config + ":1:"));
  EXPECT_THAT(r.out, HasSubstr("env.start: expected 'center' or 'random', got 'corner'"));
  const std::string other = testing::WriteText(*dir_ + "/bad2.yaml",
                                               "env: {task: point_mass, base_range: [0, 1]}\nplugins: []\n");
  EXPECT_THAT(Symx("verify " + other).out, HasSubstr("unknown key 'base_range'"));
  const std::string unknown = testing::WriteText(*dir_ + "/bad3.yaml", "env: {task: cartpole}\nplugins: []\n");
  EXPECT_THAT(Symx("verify " + unknown).out,
              HasSubstr("env.task: expected 'widowx_reach', 'point_mass', 'pendulum' or 'reacher', got 'cartpole'"));
}

}  // namespace
}  // namespace symx
