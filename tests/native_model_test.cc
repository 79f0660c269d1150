// The native engine of ActorCriticModel (runtime/src/native_mlp.h): trainer
// exports run without the TorchScript interpreter and give the same bits;
// every other module stays on TorchScript.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "symx/runtime/model.h"
#include "symx/runtime/model_file.h"
#include "temp_dir.h"
#include "trainer_export.h"  // runtime/src: the reader the native engine loads exports with
#include "test_models.h"

namespace symx {
namespace {

std::vector<float> Observations(int rows, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> obs(static_cast<std::size_t>(rows) * 15);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    // the observation scale, values beyond the normalisation clip, and zeros
    obs[i] = i % 11 == 0 ? 0.0f : i % 13 == 0 ? 300.0f * normal(rng) : normal(rng);
  }
  return obs;
}

// Value and Act of two loads of one file, one per engine, bit for bit, at
// every batch size a run uses (1 .. 3 views x 100 episodes, and past it).
void ExpectBothEnginesEqual(const std::string& path) {
  auto native = ActorCriticModel::Load(path, 15, 6);
  auto script = ActorCriticModel::Load(path, 15, 6, "widowx_reach", ModelEngine::kTorchScript);
  ASSERT_STREQ(native->engine(), "native") << path;
  ASSERT_STREQ(script->engine(), "torchscript");
  for (int rows : {1, 2, 3, 5, 8, 16, 31, 64, 100, 200, 300, 777}) {
    const std::vector<float> obs = Observations(rows, 1000 + rows);
    std::vector<float> a(rows * 6), b(rows * 6);
    native->Value(obs.data(), rows, a.data());
    script->Value(obs.data(), rows, b.data());
    ASSERT_EQ(std::memcmp(a.data(), b.data(), rows * sizeof(float)), 0) << "value, rows " << rows;
    native->Act(obs.data(), rows, a.data());
    script->Act(obs.data(), rows, b.data());
    ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "act, rows " << rows;
  }
}

TEST(NativeModel, AShippedTrainerExportRunsNativeWithTorchScriptsBits) {
  ExpectBothEnginesEqual(std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt");
  ExpectBothEnginesEqual(std::string(SYMX_SOURCE_DIR) + "/models/random/a2c_seed000.pt");
}

// Numerics::kFast: the native engine on Eigen's tanh (native_kernels::FastTanh),
// within a few float ulps of the exact engine; TorchScript stays exact.
TEST(NativeModel, FastNumericsIsCloseToLibTorchsButNotItsBits) {
  const std::string path = std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt";
  auto exact = ActorCriticModel::Load(path, 15, 6);
  auto fast = ActorCriticModel::Load(path, 15, 6, "widowx_reach", ModelEngine::kAuto, Numerics::kFast);
  ASSERT_STREQ(fast->engine(), "native");
  EXPECT_EQ(fast->numerics(), Numerics::kFast);
  EXPECT_EQ(exact->numerics(), Numerics::kExact);
  const int rows = 300;
  const std::vector<float> obs = Observations(rows, 7);
  std::vector<float> a(rows * 6), b(rows * 6);
  int differ = 0;
  double worst = 0;
  exact->Value(obs.data(), rows, a.data());
  fast->Value(obs.data(), rows, b.data());
  for (int i = 0; i < rows; ++i) {
    differ += a[i] != b[i];
    worst = std::max(worst, std::fabs(double{a[i]} - b[i]) / (1.0 + std::fabs(a[i])));
  }
  exact->Act(obs.data(), rows, a.data());
  fast->Act(obs.data(), rows, b.data());
  for (int i = 0; i < rows * 6; ++i) {
    differ += a[i] != b[i];
    worst = std::max(worst, std::fabs(double{a[i]} - b[i]) / (1.0 + std::fabs(a[i])));
  }
  EXPECT_GT(differ, rows / 2);
  EXPECT_LT(worst, 1e-5);
  auto script = ActorCriticModel::Load(path, 15, 6, "widowx_reach", ModelEngine::kTorchScript, Numerics::kFast);
  EXPECT_EQ(script->numerics(), Numerics::kExact);  // LibTorch computes its own tanh
}

TEST(NativeModel, OtherWidthsAndNoNormalisationToo) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveExportLikeModel(dir + "/h64.pt", 1, "tanh");
  testing::SaveExportLikeModel(dir + "/h37.pt", 2, "tanh", 37);  // a tanh tail that is no whole vector
  testing::SaveExportLikeModel(dir + "/raw.pt", 3, "tanh", 64, false);
  for (const char* name : {"h64.pt", "h37.pt", "raw.pt"}) ExpectBothEnginesEqual(dir + "/" + name);
}

TEST(NativeModel, AModuleThatOnlyLooksLikeAnExportStaysOnTorchScript) {
  // the buffers and attributes of an export, but relu: another program
  const std::string kOther = "not an export of symx's trainer (its TorchScript code is another program)";
  const std::string dir = testing::MakeTempDir();
  testing::SaveExportLikeModel(dir + "/relu.pt", 4, "relu");
  const auto relu = ActorCriticModel::Load(dir + "/relu.pt", 15, 6);
  EXPECT_STREQ(relu->engine(), "torchscript");
  EXPECT_EQ(relu->engine_reason(), kOther);
  // and a module with other buffer names
  testing::SaveRandomMlpModel(dir + "/other.pt", 5);
  const auto other = ActorCriticModel::Load(dir + "/other.pt", 15, 6);
  EXPECT_STREQ(other->engine(), "torchscript");
  EXPECT_EQ(other->engine_reason(), kOther);
}

TEST(NativeModel, AnExportForAnotherWidthGetsTheTorchScriptChecksError) {
  // the native engine declines (obs_mean is 15 wide), and LibTorch's checks name the widths
  const std::string path = std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt";
  try {
    ActorCriticModel::Load(path, 14, 6, "point_mass");
    FAIL() << "loaded a 15-input model for 14 inputs";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": model expects 15 inputs, task point_mass gives 14: use a model trained on point_mass");
  }
}

// The reader of the trainer's exports (runtime/src/trainer_export.cc) on a shipped model, and
// on the same entries with its data.pkl changed: each change is a "no" with its reason, never
// an exception, a crash or an allocation the file does not justify.
TEST(NativeModel, TheExportReaderSaysNoToAnythingButTheTrainersModule) {
  const std::string path = std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt";
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::map<std::string, std::string> entries;
  ASSERT_EQ(TorchScriptFileProblem(path, bytes, &entries), "");
  std::string why;
  const auto model = ReadTrainerExport(entries, &why);
  ASSERT_TRUE(model.has_value()) << why;
  EXPECT_EQ(model->buffers.at("pi_w1").shape, (std::vector<int64_t>{15, 64}));
  EXPECT_TRUE(model->normalize_obs);
  EXPECT_EQ(model->clip_obs, 10.0);
  const std::string pkl = entries.at("data.pkl");
  auto expect_no = [&](const std::string& changed, const std::string& reason) {
    std::map<std::string, std::string> e = entries;
    e["data.pkl"] = changed;
    std::string w;
    EXPECT_FALSE(ReadTrainerExport(e, &w).has_value()) << reason;
    EXPECT_THAT(w, ::testing::HasSubstr(reason));
  };
  // pi_w1 [15, 64] with strides (64, 1) as a [2^24, 2^24] broadcast of one element (strides 0)
  const std::string shape("K\x00(K\x0fK@t(K@K\x01t", 14);  // offset 0, size (15, 64), stride (64, 1)
  const std::size_t at = pkl.find(shape);
  ASSERT_NE(at, std::string::npos);
  std::string broadcast = pkl;
  broadcast.replace(at, shape.size(), std::string("K\x00(J\x00\x00\x00\x01J\x00\x00\x00\x01t(K\x00K\x00t", 20));
  expect_no(broadcast, "more elements than its storage");
  expect_no(pkl.substr(0, pkl.size() / 2), "no STOP at its end");
  expect_no(std::string(pkl).replace(pkl.find("SymxActorCritic"), 4, "Evil"), "not the trainer's module state");
  expect_no(std::string(pkl).replace(pkl.find("log_std"), 7, "log_sdd"), "the tensor 'log_sdd'");
  std::string other_op = pkl;
  other_op[other_op.find('}')] = 'l';  // a list opcode where the state's dict begins
  expect_no(other_op, "opcode");
  entries["code/__torch__.py"] += " ";
  EXPECT_FALSE(ReadTrainerExport(entries, &why).has_value());
  EXPECT_EQ(why, "not an export of symx's trainer (its TorchScript code is another program)");
}

TEST(NativeModel, TheEnvironmentVariableTurnsItOff) {
  const std::string path = std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt";
  ::setenv("SYMX_MODEL_ENGINE", "torchscript", 1);
  const auto forced = ActorCriticModel::Load(path, 15, 6);
  ::unsetenv("SYMX_MODEL_ENGINE");
  EXPECT_STREQ(forced->engine(), "torchscript");
  EXPECT_EQ(forced->engine_reason(), "SYMX_MODEL_ENGINE=torchscript");
  const auto native = ActorCriticModel::Load(path, 15, 6);
  EXPECT_STREQ(native->engine(), "native");
  EXPECT_EQ(native->engine_reason(), "");
  EXPECT_EQ(ActorCriticModel::Load(path, 15, 6, "widowx_reach", ModelEngine::kTorchScript)->engine_reason(),
            "the caller asked for TorchScript");
  // LibTorch on its kernels for another instruction set would not give the native engine's bits
  ::setenv("ATEN_CPU_CAPABILITY", "default", 1);
  const auto scalar = ActorCriticModel::Load(path, 15, 6);
  ::setenv("ATEN_CPU_CAPABILITY", "avx2", 1);
  const auto avx2 = ActorCriticModel::Load(path, 15, 6);
  ::unsetenv("ATEN_CPU_CAPABILITY");
  EXPECT_STREQ(scalar->engine(), "torchscript");
  EXPECT_EQ(scalar->engine_reason(), "ATEN_CPU_CAPABILITY=default: LibTorch's kernels then differ from the native engine's");
  EXPECT_STREQ(avx2->engine(), "native");
}

TEST(NativeModel, ANanObservationIsTheSameErrorAsOnTorchScript) {
  const std::string path = std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt";
  for (ModelEngine engine : {ModelEngine::kAuto, ModelEngine::kTorchScript}) {
    auto model = ActorCriticModel::Load(path, 15, 6, "widowx_reach", engine);
    std::vector<float> obs = Observations(4, 9), out(4 * 6);
    obs[17] = std::nanf("");
    try {
      model->Value(obs.data(), 4, out.data());
      FAIL() << model->engine() << ": expected ModelError";
    } catch (const ModelError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": value() returned NaN or Inf") << model->engine();
    }
    try {
      model->Act(obs.data(), 4, out.data());
      FAIL() << model->engine() << ": expected ModelError";
    } catch (const ModelError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": act() returned NaN or Inf") << model->engine();
    }
  }
}

}  // namespace
}  // namespace symx
