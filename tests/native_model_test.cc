// The native engine of ActorCriticModel (runtime/src/native_mlp.h): trainer
// exports run without the TorchScript interpreter and give the same bits;
// every other module stays on TorchScript.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "symx/runtime/model.h"
#include "temp_dir.h"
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
