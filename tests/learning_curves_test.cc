// symx train's learning curves: a small real training run with log: true
// leaves learning_curves.png in its output folder, drawn by
// share/symx/learning_curves.py; the script fails in one line on a malformed log.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_shell.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
namespace fs = std::filesystem;

const char kPngMagic[] = "\x89PNG\r\n\x1a\n";
const char kHeader[] = "episodes,steps,mean_return_last100,success_50mm_last100\n";

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool IsPng(const std::string& path) {
  return fs::is_regular_file(path) && fs::file_size(path) > 8 && Read(path).substr(0, 8) == std::string(kPngMagic, 8);
}

testing::ShellResult Script(const std::string& args) {
  return testing::RunShell("/usr/bin/python3 " SYMX_SOURCE_DIR "/scripts/learning_curves.py " + args + " 2>&1");
}

// two models, 4000 steps each: 40 episodes of 100 steps, one log row per model
std::string TrainConfig(const std::string& dir, const std::string& output, const std::string& extra = "") {
  return testing::WriteText(dir + "/" + output + ".yaml",
                            "task: widowx_reach\nseeds: {first: 0, count: 2}\nsteps: 4000\nensemble: 2\n"
                            "threads: 1\neval_episodes: 2\nlog: true\noutput: " + output + "\n" + extra);
}

class LearningCurvesTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir(); }
  void TearDown() override { fs::remove_all(dir_); }
  testing::ShellResult Train(const std::string& config, const std::string& binary = SYMX_BINARY) {
    return testing::RunShell(binary + " train " + config + " 2>&1");
  }
  std::string dir_;
};

TEST_F(LearningCurvesTest, TrainingWithLogsDrawsThePng) {
  const testing::ShellResult r = Train(TrainConfig(dir_, "set"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string png = dir_ + "/set/learning_curves.png";
  EXPECT_THAT(r.output, HasSubstr("train: learning curves: " + png + "\n"));
  EXPECT_TRUE(IsPng(png)) << png;
  EXPECT_TRUE(fs::is_regular_file(dir_ + "/set/a2c_seed000.csv"));
  // nothing of the script's temporaries is left
  for (const auto& entry : fs::directory_iterator(dir_ + "/set")) {
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".tmp.")));
  }
}

TEST_F(LearningCurvesTest, FiguresFalseOrNoLogDrawsNone) {
  for (const std::string extra : {"figures: false\n", "log: false\n"}) {
    fs::remove_all(dir_ + "/set");
    std::string config = Read(TrainConfig(dir_, "set", extra));
    if (extra == "log: false\n") config.erase(config.find("log: true\n"), 10);
    testing::WriteText(dir_ + "/set.yaml", config);
    const testing::ShellResult r = Train(dir_ + "/set.yaml");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, Not(HasSubstr("learning curves"))) << extra;
    EXPECT_FALSE(fs::exists(dir_ + "/set/learning_curves.png")) << extra;
    EXPECT_TRUE(fs::is_regular_file(dir_ + "/set/a2c_seed001.pt")) << extra;
  }
}

// a figure that cannot be drawn is a warning, as for symx run: the models stay
TEST_F(LearningCurvesTest, AFailedFigureIsOneWarningLineNotAFailedTraining) {
  fs::create_directories(dir_ + "/set");
  testing::WriteText(dir_ + "/set/notes.csv", "a,b\n1,2\n");  // not a training log
  testing::ShellResult r = Train(TrainConfig(dir_, "set"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("symx train: warning: no learning curves drawn: learning_curves.py: " + dir_ +
                                  "/set/notes.csv: line 1: expected the header episodes,steps,"
                                  "mean_return_last100,success_50mm_last100\n"));
  EXPECT_TRUE(fs::is_regular_file(dir_ + "/set/a2c_seed000.pt"));
  EXPECT_FALSE(fs::exists(dir_ + "/set/learning_curves.png"));

  // a symx (and its trainer, libexec/symx/symx_trainer) without its share/symx folder: the script is not found
  fs::create_directories(dir_ + "/bin");
  fs::create_directories(dir_ + "/libexec/symx");
  fs::copy_file(SYMX_BINARY, dir_ + "/bin/symx");
  const fs::path trainer = fs::path(SYMX_BINARY).parent_path() / ".." / "libexec" / "symx" / "symx_trainer";
  fs::copy_file(trainer, dir_ + "/libexec/symx/symx_trainer");
  r = Train(TrainConfig(dir_, "other"), dir_ + "/bin/symx");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("symx train: warning: no learning curves drawn: learning_curves.py not found "
                                  "next to the symx binary (share/symx)\n"));
}

TEST_F(LearningCurvesTest, ScriptDrawsMedianAndBandOfSeveralModels) {
  fs::create_directories(dir_ + "/set");
  for (int m = 0; m < 3; ++m) {
    std::string csv = kHeader;
    for (int k = 1; k <= 4; ++k) {
      csv += std::to_string(1000 * k) + "," + std::to_string(100000 * k) + "," + std::to_string(-20 + 3 * k + m) +
             "," + std::to_string(0.2 * k - 0.05 * m) + "\n";
    }
    testing::WriteText(dir_ + "/set/a2c_seed00" + std::to_string(m) + ".csv", csv);
  }
  // a shorter run: covers only the first steps
  testing::WriteText(dir_ + "/set/a2c_seed003.csv", std::string(kHeader) + "1000,100000,-15.0,0.5\n");
  const testing::ShellResult r = Script(dir_ + "/set");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "wrote " + dir_ + "/set/learning_curves.png\n");
  EXPECT_TRUE(IsPng(dir_ + "/set/learning_curves.png"));
}

TEST_F(LearningCurvesTest, ScriptFailsInOneLineOnAMalformedLog) {
  const std::string set = dir_ + "/set", log = set + "/a2c_seed000.csv";
  struct Case {
    std::string content, expected;  // content "": no log at all
  };
  const Case cases[] = {
      {"", set + ": no training log (*.csv; symx train writes one per model with log: true)"},
      {"steps,return\n1,2\n", log + ": line 1: expected the header " + std::string(kHeader, sizeof(kHeader) - 2)},
      {std::string(kHeader) + "1000,100000,-9.5\n", log + ": line 2: expected 4 fields, got 3"},
      {std::string(kHeader) + "1000,100000,-9.5,0.4\n2000,lots,-9.0,0.5\n",
       log + ": line 3: expected an integer and two numbers, got 'lots,-9.0,0.5'"},
      {std::string(kHeader) + "1000,100000,nan,0.4\n",
       log + ": line 2: expected a finite return and a success rate in [0, 1]"},
      {std::string(kHeader) + "1000,100000,-9.5,1.5\n",
       log + ": line 2: expected a finite return and a success rate in [0, 1]"},
      {std::string(kHeader) + "2000,200000,-9.5,0.4\n1000,100000,-9.0,0.5\n",
       log + ": line 3: steps must increase (100000 after 200000)"},
      {std::string(kHeader), set + ": the training logs hold no rows yet (a row every 1000 episodes and at the end)"},
  };
  for (const Case& c : cases) {
    fs::remove_all(set);
    fs::create_directories(set);
    if (!c.content.empty()) testing::WriteText(log, c.content);
    const testing::ShellResult r = Script(set);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_EQ(r.output, "learning_curves.py: " + c.expected + "\n");
    EXPECT_FALSE(fs::exists(set + "/learning_curves.png"));
  }
  const testing::ShellResult usage = Script("");
  EXPECT_EQ(usage.status, 2) << usage.output;
  EXPECT_THAT(usage.output, StartsWith("learning_curves.py: expected one models folder (usage:"));
  const testing::ShellResult missing = Script(dir_ + "/none");
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(missing.output, "learning_curves.py: " + dir_ + "/none: not a folder\n");
}

}  // namespace
}  // namespace symx
