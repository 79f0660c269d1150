// Contract 1: the model loader's checks, with real TorchScript files.
#include "symx/runtime/model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string LoadError(const std::string& path) {
  try {
    ActorCriticModel::Load(path, 15, 6);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ActorCriticModel, LoadsAndRunsAValidModel) {
  const std::string dir = testing::MakeTempDir();
  std::vector<float> value_w(15, 0.0f), act_w(90, 0.0f);
  value_w[0] = 2.0f;
  act_w[5 * 15 + 1] = 3.0f;
  testing::SaveLinearModel(dir + "/m.pt", value_w, 0.5f, act_w, {0, 0, 0, 0, 0, 1});
  auto model = ActorCriticModel::Load(dir + "/m.pt", 15, 6);
  std::vector<float> obs(30, 0.0f);
  obs[0] = 1.0f;
  obs[15 + 1] = 2.0f;
  std::vector<float> v(2), a(12);
  model->Value(obs.data(), 2, v.data());
  model->Act(obs.data(), 2, a.data());
  EXPECT_FLOAT_EQ(v[0], 2.5f);
  EXPECT_FLOAT_EQ(v[1], 0.5f);
  EXPECT_FLOAT_EQ(a[5], 1.0f);
  EXPECT_FLOAT_EQ(a[6 + 5], 7.0f);
}

TEST(ActorCriticModel, MissingFile) {
  EXPECT_THAT(LoadError("/nonexistent/model.pt"), HasSubstr("/nonexistent/model.pt: model file not found"));
}

TEST(ActorCriticModel, NotTorchScript) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteText(dir + "/junk.pt", "not a zip archive");
  EXPECT_THAT(LoadError(dir + "/junk.pt"), AllOf(HasSubstr("junk.pt"), HasSubstr("not a TorchScript file")));
}

TEST(ActorCriticModel, MissingValueOrAct) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/no_act.pt", "def value(self, obs):\n    return obs.sum(1)\n");
  EXPECT_THAT(LoadError(dir + "/no_act.pt"), HasSubstr("has no method 'act'"));
  testing::SaveScriptModel(dir + "/no_value.pt", "def act(self, obs):\n    return obs[:, 0:6]\n");
  EXPECT_THAT(LoadError(dir + "/no_value.pt"), HasSubstr("has no method 'value'"));
}

TEST(ActorCriticModel, WrongOutputShape) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/m.pt",
                           "def value(self, obs):\n    return obs[:, 0:1]\n"
                           "def act(self, obs):\n    return obs[:, 0:6]\n");
  EXPECT_THAT(LoadError(dir + "/m.pt"), HasSubstr("value() returned shape [2, 1], expected [2]"));
  testing::SaveScriptModel(dir + "/a.pt",
                           "def value(self, obs):\n    return obs[:, 0]\n"
                           "def act(self, obs):\n    return obs[:, 0:5]\n");
  EXPECT_THAT(LoadError(dir + "/a.pt"), HasSubstr("act() returned shape [2, 5], expected [2, 6]"));
}

TEST(ActorCriticModel, NanOutput) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/m.pt",
                           "def value(self, obs):\n    return obs[:, 0] / 0.0\n"
                           "def act(self, obs):\n    return obs[:, 0:6]\n");
  EXPECT_THAT(LoadError(dir + "/m.pt"), HasSubstr("value() returned NaN or Inf"));
  // NaN that appears only on some inputs is caught when it happens
  testing::SaveScriptModel(dir + "/late.pt",
                           "def value(self, obs):\n    return obs[:, 0]\n"
                           "def act(self, obs):\n    return torch.log(obs[:, 0:6] + 1.0)\n");
  auto model = ActorCriticModel::Load(dir + "/late.pt", 15, 6);
  std::vector<float> obs(15, -2.0f), a(6);
  EXPECT_THROW(model->Act(obs.data(), 1, a.data()), ModelError);
}

TEST(ActorCriticModel, MethodThatThrowsNamesItself) {
  const std::string dir = testing::MakeTempDir();
  testing::SaveScriptModel(dir + "/m.pt",
                           "def value(self, obs):\n    return obs[:, 0]\n"
                           "def act(self, obs):\n    return obs[:, 0:6] + torch.zeros(3, 6)\n");
  const std::string error = LoadError(dir + "/m.pt");
  EXPECT_THAT(error, AllOf(HasSubstr("act() failed on a batch of 2: The size of tensor a (2) must match the size of tensor b (3)"),
                           Not(HasSubstr("Exception raised from")), Not(HasSubstr("Traceback")), Not(HasSubstr("\n"))));
  EXPECT_LT(error.size(), 400u);
}

// Files made by real PyTorch (Debian's python3-torch), once for all tests below.
class PyTorchFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir());
    const std::string command = "/usr/bin/python3 " SYMX_SOURCE_DIR "/tests/support/make_bad_models.py " + *dir_ +
                                " " SYMX_SOURCE_DIR "/models/export_example.py 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << command << " (python3-torch is needed)";
  }
  static std::string File(const std::string& name) { return *dir_ + "/" + name; }
  static std::string* dir_;
};
std::string* PyTorchFiles::dir_ = nullptr;

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Sets the CRC of a stored entry in both its headers to match its data.
void FixCrc(std::string* zip, const std::string& name) {
  auto le32 = [&](std::size_t at) {
    return static_cast<uint32_t>(static_cast<unsigned char>((*zip)[at])) |
           static_cast<uint32_t>(static_cast<unsigned char>((*zip)[at + 1])) << 8 |
           static_cast<uint32_t>(static_cast<unsigned char>((*zip)[at + 2])) << 16 |
           static_cast<uint32_t>(static_cast<unsigned char>((*zip)[at + 3])) << 24;
  };
  std::size_t cd = zip->find("PK\x01\x02");
  while (cd != std::string::npos && zip->compare(cd + 46, name.size(), name) != 0) cd = zip->find("PK\x01\x02", cd + 1);
  ASSERT_NE(cd, std::string::npos);
  const std::size_t size = le32(cd + 20), local = le32(cd + 42);
  const std::size_t data = local + 30 + (le32(local + 26) & 0xffff) + (le32(local + 28) & 0xffff);
  uint32_t crc = 0xffffffffu;  // zip's CRC-32, bit by bit
  for (std::size_t i = data; i < data + size; ++i) {
    crc ^= static_cast<unsigned char>((*zip)[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  crc = ~crc;
  for (std::size_t at : {cd + 16, local + 14}) {
    for (int k = 0; k < 4; ++k) (*zip)[at + k] = static_cast<char>((crc >> (8 * k)) & 0xff);
  }
}

// one line, no LibTorch backtrace, and the file named first
void ExpectOneLine(const std::string& error, const std::string& path) {
  EXPECT_THAT(error, AllOf(StartsWith(path + ": "), Not(HasSubstr("\n")), Not(HasSubstr("Exception raised from")),
                           Not(HasSubstr("frame #"))));
  EXPECT_LT(error.size(), 400u) << error;
}

TEST_F(PyTorchFiles, AGoodExportLoads) { EXPECT_NE(ActorCriticModel::Load(File("good.pt"), 15, 6), nullptr); }

TEST_F(PyTorchFiles, TorchSavePicklesSayHowToSave) {
  for (const char* name : {"state_dict.pt", "legacy.pt", "module_pickle.pt"}) {
    const std::string error = LoadError(File(name));
    EXPECT_EQ(error, File(name) + ": a torch.save pickle, not TorchScript: save it with torch.jit.save "
                                  "(see models/export_example.py)");
  }
}

TEST_F(PyTorchFiles, TruncatedEmptyTextAndJson) {
  const std::string good = Bytes(File("good.pt"));
  for (std::size_t n : {std::size_t{10}, good.size() / 2, good.size() - 30, good.size() - 1}) {
    const std::string path = testing::WriteText(File("cut_" + std::to_string(n) + ".pt"), good.substr(0, n));
    const std::string error = LoadError(path);
    EXPECT_THAT(error, HasSubstr(": not a TorchScript file (truncated or damaged: ")) << n;
    EXPECT_THAT(error, HasSubstr("copy it again, or export it again with torch.jit.save")) << n;
    ExpectOneLine(error, path);
  }
  testing::WriteText(File("empty.pt"), "");
  EXPECT_EQ(LoadError(File("empty.pt")), File("empty.pt") + ": not a TorchScript file (empty, 0 bytes): export it "
                                                            "with torch.jit.save (see models/export_example.py)");
  testing::WriteText(File("notes.pt"), "weights are in the other folder\n");
  EXPECT_EQ(LoadError(File("notes.pt")), File("notes.pt") + ": not a TorchScript file (text, not a zip archive): "
                                                            "export it with torch.jit.save (see models/export_example.py)");
  testing::WriteText(File("m0.json"), "{\"seed\": 0, \"return\": -3.5}\n");
  EXPECT_EQ(LoadError(File("m0.json")), File("m0.json") + ": not a TorchScript file (a json text file): make the "
                                                          "models pattern match only model files (e.g. *.pt)");
}

TEST_F(PyTorchFiles, WrongObservationSize) {
  EXPECT_EQ(LoadError(File("obs14.pt")),
            File("obs14.pt") + ": model expects 14 inputs, task widowx_reach gives 15: use a model trained on widowx_reach");
  // without a Linear layer to read, the shape error is translated
  const std::string dir = testing::MakeTempDir();
  testing::SaveRandomMlpModel(dir + "/m.pt", 0);  // 15 inputs: loads
  EXPECT_THAT(LoadError(dir + "/m.pt"), HasSubstr("no error"));
  try {
    ActorCriticModel::Load(dir + "/m.pt", 14, 6);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.pt: model expects 15 inputs, task widowx_reach gives 14"));
  }
  // a matrix product's shape error is translated too
  testing::SaveScriptModel(dir + "/mm.pt", R"(
def value(self, obs):
    return torch.mm(obs, torch.ones(14, 1)).squeeze(1)

def act(self, obs):
    return torch.mm(obs, torch.ones(14, 6))
)");
  EXPECT_THAT(LoadError(dir + "/mm.pt"), HasSubstr("mm.pt: model expects 14 inputs, task widowx_reach gives 15"));
}

TEST_F(PyTorchFiles, WrongSignature) {
  EXPECT_EQ(LoadError(File("extra.pt")),
            File("extra.pt") + ": value(obs, extra) takes 2 arguments; a model's value and act take one, "
                               "obs: Tensor[B, 15] (see docs/models.md)");
}

TEST_F(PyTorchFiles, DamagedZipEntriesAreCaughtBeforeLibTorch) {
  // a local header offset pointing past the file, in an otherwise whole archive
  std::string bytes = Bytes(File("good.pt"));
  const std::size_t cd = bytes.find("PK\x01\x02");
  ASSERT_NE(cd, std::string::npos);
  bytes[cd + 42 + 3] = '\x7f';
  const std::string path = testing::WriteText(File("offset.pt"), bytes);
  EXPECT_THAT(LoadError(path), HasSubstr("truncated or damaged: entry 'good/data/0' has no local header inside the file"));
}

TEST_F(PyTorchFiles, DamagedEntriesFailTheirCrc) {
  // found by fuzz/model_load.cc: one changed byte in a deflated code entry crashed
  // LibTorch's TorchScript parser (SEGV in parseClassConstant); LibTorch checks no CRC
  std::string bytes = Bytes(File("good.pt"));
  const std::size_t at = bytes.find("PK\x03\x04", bytes.find("good/code/"));  // the entry after the first code entry's name
  ASSERT_NE(at, std::string::npos);
  bytes[at - 20] ^= 0x10;  // the last bytes of the first code entry's compressed data
  testing::WriteText(File("crc.pt"), bytes);
  EXPECT_THAT(LoadError(File("crc.pt")), AllOf(HasSubstr("truncated or damaged: entry 'good/code/"),
                                               HasSubstr("copy it again, or export it again with torch.jit.save")));
}

TEST_F(PyTorchFiles, DamagedPicklesAreCaughtBeforeLibTorch) {
  // found by fuzz/model_load.cc: a LONG_BINPUT memo index of 2^31 made LibTorch's
  // unpickler allocate 32 GB. Same length: BINUNICODE 'training' -> LONG_BINPUT + 8 NONE.
  const std::string good = Bytes(File("good.pt"));
  std::string memo = good;
  const std::size_t at = memo.find(std::string("X\x08\x00\x00\x00training", 13));
  ASSERT_NE(at, std::string::npos);
  memo.replace(at, 13, std::string("r\xff\xff\xff\x7fNNNNNNNN", 13));
  // (the CRC is made to match, so that the pickle check itself is tested)
  FixCrc(&memo, "good/data.pkl");
  const std::string path = testing::WriteText(File("memo.pt"), memo);
  EXPECT_THAT(LoadError(path), HasSubstr("truncated or damaged: entry 'good/data.pkl' is not a valid pickle: "
                                         "a memo index out of range"));
  // a string length past the end
  std::string length = good;
  length.replace(at, 5, std::string("X\xff\xff\xff\x7f", 5));
  FixCrc(&length, "good/data.pkl");
  testing::WriteText(File("length.pt"), length);
  EXPECT_THAT(LoadError(File("length.pt")), HasSubstr("'good/data.pkl' is not a valid pickle: a string longer than the pickle"));
}

}  // namespace
}  // namespace symx
