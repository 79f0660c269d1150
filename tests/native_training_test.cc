// The trainer's two engines (models/src/batched_mlp.cc): the native kernels
// (LibTorch's own sgemm_ and Sleef tanh, called directly) must train every
// seed into exactly the model LibTorch's ops train it into, bit for bit, on
// every task and on layer sizes that reach ATen's other paths (a product too
// small for BLAS, a tanh tail, one env). Real tasks, real training.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "fused_rmsprop.h"
#include "grad_norm.h"
#include "symx/common/native_kernels.h"
#include "symx/envs/task_registry.h"
#include "symx/models/a2c.h"
#include "symx/runtime/model.h"
#include "run_shell.h"
#include "temp_dir.h"

namespace symx {
namespace {

struct Trained {
  std::vector<std::vector<float>> parameters;
  std::vector<std::vector<double>> statistics;
  std::vector<double> success, mean_return;
  std::vector<float> values, actions;  // the in-memory networks on some observations
  std::string engine;
};

Trained Train(const std::string& engine, const std::vector<uint64_t>& seeds, const A2CHyperParams& hp,
              const std::string& task, const TaskParams& params, int updates) {
  setenv("SYMX_TRAIN_ENGINE", engine.c_str(), 1);
  A2CEnsemble ens(seeds, hp, MakeTask(task, params));
  unsetenv("SYMX_TRAIN_ENGINE");
  ens.Train(updates);
  Trained t;
  t.engine = ens.engine();
  for (int m = 0; m < ens.num_models(); ++m) {
    t.parameters.push_back(ens.Parameters(m));
    t.statistics.push_back(ens.ObsStatistics(m));
  }
  t.success = ens.Evaluate(3, &t.mean_return);
  const int obs_dim = ens.task().spec().obs_dim;
  std::vector<float> obs(7 * obs_dim);
  for (size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<float>(0.37 * static_cast<double>(i % 11) - 1.5);
  t.values = ens.ValueNormalized(seeds.size() - 1, obs.data(), 7);
  t.actions = ens.ActMeanNormalized(seeds.size() - 1, obs.data(), 7);
  return t;
}

void ExpectSameTraining(const std::vector<uint64_t>& seeds, const A2CHyperParams& hp, const std::string& task,
                        const TaskParams& params, int updates) {
  const Trained native = Train("auto", seeds, hp, task, params, updates);
  const Trained reference = Train("libtorch", seeds, hp, task, params, updates);
  ASSERT_EQ(native.engine, "native") << "LibTorch's BLAS and Sleef are linked into this test";
  ASSERT_EQ(reference.engine, "libtorch");
  for (size_t m = 0; m < seeds.size(); ++m) {
    EXPECT_EQ(native.parameters[m], reference.parameters[m]) << task << " seed " << seeds[m];
    EXPECT_EQ(native.statistics[m], reference.statistics[m]) << task << " seed " << seeds[m];
  }
  EXPECT_EQ(native.success, reference.success) << task;
  EXPECT_EQ(native.mean_return, reference.mean_return) << task;
  EXPECT_EQ(native.values, reference.values) << task;
  EXPECT_EQ(native.actions, reference.actions) << task;
}

class NativeTraining : public ::testing::Test {
 protected:
  void SetUp() override { UseSingleThreadedTorch(); }
};

TEST_F(NativeTraining, WidowXFixedAndRandomStartGiveLibTorchsModels) {
  // 150 updates: 6000 steps a model, 60 episodes each, time-limit bootstraps included
  ExpectSameTraining({0, 7, 3}, A2CHyperParams{}, "widowx_reach", {}, 150);
  ExpectSameTraining({4}, A2CHyperParams{}, "widowx_reach", {{"start", "random_base"}}, 150);
}

TEST_F(NativeTraining, ReacherAndPendulumGiveLibTorchsModels) {
  ExpectSameTraining({0, 1}, A2CHyperParams{}, "reacher", {}, 150);
  ExpectSameTraining({5}, A2CHyperParams{}, "pendulum", {}, 150);
}

TEST_F(NativeTraining, OddSizesGiveLibTorchsModels) {
  A2CHyperParams hp;
  hp.hidden = 37;  // tanh blocks that are no multiple of the vector width
  hp.n_envs = 3;
  hp.n_steps = 7;
  ExpectSameTraining({2, 9}, hp, "widowx_reach", {}, 100);
  hp.hidden = 5;  // products below ATen's BLAS threshold (contraction * rows * cols < 400)
  hp.n_envs = 1;
  hp.n_steps = 4;
  ExpectSameTraining({6}, hp, "reacher", {}, 100);
}

// The fused clip + RMSprop pass: this LibTorch has a form it matches (else
// the trainer quietly keeps the ops, and the tests above prove less), and on
// an ensemble's real sizes (50 models of 10,829 numbers: a flat tail of 10)
// it gives the ops' bits, clipped rows, unclipped rows and zero gradients alike.
TEST_F(NativeTraining, FusedRmspropGivesTheOpsBits) {
  const FusedRmsprop* fused = FusedRmsprop::ForThisLibTorch();
  ASSERT_NE(fused, nullptr);
  const int64_t M = 50, P = 10829;
  at::Tensor g = at::arange(M * P, at::kFloat).mul_(0.377f).sin_().view({M, P});
  g.narrow(0, 0, 1).mul_(1e-4f);  // a row below the clipping norm
  g.narrow(0, 1, 1).zero_();
  const at::Tensor sq = at::arange(M * P, at::kFloat).mul_(0.11f).cos_().abs_().mul_(1e-3f).view({M, P});
  const at::Tensor p = at::arange(M * P, at::kFloat).mul_(0.7f).sin_().view({M, P});
  const at::Tensor norm = g.mul(g).sum(1, true).sqrt_().contiguous();
  for (const RmspropStep step : {RmspropStep{0.5, 0.99, 1e-5, 7e-4}, RmspropStep{1e9, 0.9, 1e-8, 0.01}}) {
    at::Tensor g1 = g.clone(), sq1 = sq.clone(), p1 = p.clone();
    ClipAndRmspropOps(g1, sq1, p1, norm, step);
    at::Tensor g2 = g.clone(), sq2 = sq.clone(), p2 = p.clone();
    fused->Apply(norm.data_ptr<float>(), g2.data_ptr<float>(), sq2.data_ptr<float>(), p2.data_ptr<float>(), M, P,
                 step);
    EXPECT_TRUE(at::equal(g1, g2));
    EXPECT_TRUE(at::equal(sq1, sq2));
    EXPECT_TRUE(at::equal(p1, p2));
    EXPECT_FALSE(at::equal(p1, p));  // the step moved the parameters
  }
}

// Each model's gradient norm without the squares' tensor (grad_norm.h): grads.mul(grads).sum(1,
// true).sqrt_()'s bits at every row length from 8 to 700 (leftover vectors and scalars), around the
// cascade's level boundaries (512, 8192 and 131072 floats), on an ensemble's rows (50 of 10,829),
// and on one row of 2^24 + 77 floats, where each level is 32 rows, not 16; and the probe says yes.
// Seen to fail: the scalar tail added after the lanes, or the leftover vectors after the partials.
TEST_F(NativeTraining, GradNormsGiveAtensBits) {
  ASSERT_TRUE(GradNormsAgreeWithLibTorch());
  auto check = [](int64_t M, int64_t P) {
    const at::Tensor g = at::arange(M * P, at::kFloat).mul_(0.377f).sin_().mul_(at::arange(M * P, at::kFloat)
                                                                                  .mul_(0.013f).cos_())
                             .view({M, P});
    const at::Tensor expected = g.mul(g).sum(1, true).sqrt_().contiguous();
    std::vector<float> norms(M);
    GradNorms(g.data_ptr<float>(), M, P, norms.data());
    for (int64_t m = 0; m < M; ++m) {
      ASSERT_EQ(norms[m], expected[m][0].item<float>()) << "M " << M << ", P " << P << ", row " << m;
    }
  };
  for (int64_t P = 8; P <= 700; ++P) check(2, P);
  for (int64_t P : {511, 512, 513, 543, 8191, 8192, 8193, 8225, 131071, 131072, 131073, 131105}) check(2, P);
  check(50, 10829);
  check(1, (int64_t{1} << 24) + 77);
}

// The backward's tanh derivative in place (native_kernels::TanhBackward): at::tanh_backward's bits
// at every length from 0 to 70 (vectors and tails of both forms) and on a rollout's size, with
// outputs at and near +-1 and 0; else the trainer quietly keeps ATen's op.
TEST_F(NativeTraining, TanhBackwardGivesAtensBits) {
  for (int64_t n : {0, 1, 7, 8, 9, 15, 16, 17, 31, 33, 45, 64, 70, 50 * 40 * 64}) {
    at::Tensor y = at::arange(n, at::kFloat).mul_(0.731f).sin_();
    if (n > 8) {
      y[0] = 1.0f, y[1] = -1.0f, y[2] = 0.0f, y[3] = 0.99999994f, y[4] = -0.9999f;
    }
    const at::Tensor g = at::arange(n, at::kFloat).mul_(1.3f).cos_().mul_(5.0f);
    const at::Tensor expected = at::tanh_backward(g, y);
    at::Tensor got = g.clone();
    native_kernels::TanhBackward(got.data_ptr<float>(), y.data_ptr<float>(), n);
    ASSERT_TRUE(at::equal(got, expected)) << n << " values";
    if (n == 50 * 40 * 64) {
      // the data tells the two roundings apart (1 - y*y in one FMA, as ATen's kernels, or in two
      // steps: this file is built without FMA), so another form would fail above
      int differ = 0;
      const float* yp = y.data_ptr<float>();
      const float* gp = g.data_ptr<float>();
      for (int64_t i = 0; i < n; ++i) differ += gp[i] * (1.0f - yp[i] * yp[i]) != gp[i] * std::fma(-yp[i], yp[i], 1.0f);
      EXPECT_GT(differ, 1000);
    }
  }
}

TEST_F(NativeTraining, TheEnvironmentVariableTurnsItOff) {
  setenv("SYMX_TRAIN_ENGINE", "libtorch", 1);
  A2CEnsemble off({1}, A2CHyperParams{}, MakeTask("widowx_reach"));
  unsetenv("SYMX_TRAIN_ENGINE");
  A2CEnsemble on({1}, A2CHyperParams{}, MakeTask("widowx_reach"));
  EXPECT_STREQ(off.engine(), "libtorch");
  EXPECT_EQ(off.engine_reason(), "SYMX_TRAIN_ENGINE=libtorch");
  EXPECT_STREQ(on.engine(), "native");
  EXPECT_EQ(on.engine_reason(), "");
}

// A LibTorch whose tanh is not Sleef's (ATEN_CPU_CAPABILITY=default: ATen's
// scalar kernels) fails the probe at the first ensemble, and the real symx
// train then says it trained on LibTorch's ops, and why.
TEST_F(NativeTraining, KernelsThatDifferFromLibTorchsOpsAreNotUsed) {
  const std::string dir = testing::MakeTempDir();
  auto train = [&](const std::string& env, const std::string& output) {
    const std::string config = testing::WriteText(
        dir + "/" + output + ".yaml", "task: widowx_reach\nseeds: {first: 0, count: 1}\nsteps: 400\nensemble: 1\n"
                                      "threads: 1\noutput: " + output + "\nlog: false\neval_episodes: 2\n");
    return testing::RunShell("env -u ATEN_CPU_CAPABILITY " + env + " " + SYMX_BINARY + " train " + config + " 2>&1");
  };
  const testing::ShellResult normal = train("", "normal");
  EXPECT_EQ(normal.status, 0) << normal.output;
  EXPECT_NE(normal.output.find("(1 threads, native engine)"), std::string::npos) << normal.output;
  const testing::ShellResult scalar = train("ATEN_CPU_CAPABILITY=default", "scalar");
  EXPECT_EQ(scalar.status, 0) << scalar.output;
  EXPECT_NE(scalar.output.find("(1 threads, libtorch engine: the native kernels differ from this LibTorch's ops "
                               "on the probe batch)"),
            std::string::npos)
      << scalar.output;
}

}  // namespace
}  // namespace symx
