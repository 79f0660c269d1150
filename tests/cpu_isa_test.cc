// SYMX_CPU_ISA, the cap on the instruction sets of symx's own kernels
// (symx/common/cpu_isa.h). The same real commands under each cap must give the
// same bytes: what a CPU without AVX-512 runs (the AVX2 forms of Sleef's tanh
// and of the fused RMSprop) and what one without AVX2 runs (TorchScript,
// LibTorch's ops, the scalar kinematics, mj_step) compute what this machine's
// fastest forms compute. The suites of the kernels themselves run again under
// the caps too (tests/CMakeLists.txt: the .avx2 and .baseline tests).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "run_shell.h"
#include "symx/common/cpu_isa.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// `symx ARGS` with SYMX_CPU_ISA=cap (unset for ""), stderr with stdout
testing::ShellResult Symx(const std::string& cap, const std::string& args) {
  const std::string env = "env -u ATEN_CPU_CAPABILITY -u SYMX_MODEL_ENGINE -u SYMX_TRAIN_ENGINE " +
                          (cap.empty() ? "-u SYMX_CPU_ISA" : "SYMX_CPU_ISA=" + cap);
  return testing::RunShell(env + " " + SYMX_BINARY + " " + args + " 2>&1");
}

TEST(CpuIsa, TheCapIsOneOfThreeLevels) {
  cpu_isa::Level cap = cpu_isa::Level::kBaseline;
  EXPECT_TRUE(cpu_isa::ParseCap(nullptr, &cap));
  EXPECT_EQ(cap, cpu_isa::Level::kAvx512);
  cap = cpu_isa::Level::kBaseline;
  EXPECT_TRUE(cpu_isa::ParseCap("", &cap));
  EXPECT_EQ(cap, cpu_isa::Level::kAvx512);
  EXPECT_TRUE(cpu_isa::ParseCap("avx2", &cap));
  EXPECT_EQ(cap, cpu_isa::Level::kAvx2);
  EXPECT_TRUE(cpu_isa::ParseCap("baseline", &cap));
  EXPECT_EQ(cap, cpu_isa::Level::kBaseline);
  EXPECT_TRUE(cpu_isa::ParseCap("avx512", &cap));
  EXPECT_EQ(cap, cpu_isa::Level::kAvx512);
  for (const char* bad : {"AVX2", "avx", "sse2", "avx2 ", "avx512f"}) {
    cap = cpu_isa::Level::kAvx2;
    EXPECT_FALSE(cpu_isa::ParseCap(bad, &cap)) << bad;
    EXPECT_EQ(cap, cpu_isa::Level::kAvx2) << bad;  // left as it was
  }
}

TEST(CpuIsa, SymxRefusesAnUnknownCapInOneLine) {
  const testing::ShellResult r = Symx("avx3", "tasks");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "symx: SYMX_CPU_ISA: expected avx512, avx2 or baseline, got 'avx3'\n");
  EXPECT_EQ(Symx("baseline", "tasks").status, 0);
}

// Experiment 1's three policies (100 trainer models) and the reacher's eight
// (two-body RK4 lanes), two episodes a model: one episodes.csv for all caps.
TEST(CpuIsa, ARunGivesTheSameEpisodesUnderEveryCap) {
  const std::string dir = testing::MakeTempDir();
  const std::string src = SYMX_SOURCE_DIR;
  const std::string exp1 = src + "/configs/experiment1.yaml --policy base --policy reflection --policy rotation";
  const std::string reacher = src + "/configs/reacher.yaml";
  for (const auto& [name, args] : {std::pair{"exp1", exp1}, std::pair{"reacher", reacher}}) {
    std::string first;
    for (const std::string cap : {"", "avx2", "baseline"}) {
      const std::string out = dir + "/" + name + "_" + (cap.empty() ? "all" : cap);
      const testing::ShellResult r = Symx(cap, "run " + args + " -n 2 --no-figures --no-progress -o " + out);
      ASSERT_EQ(r.status, 0) << r.output;
      if (std::string(name) == "exp1" && cap == "baseline") {
        // no AVX2 kernels: the models run on TorchScript, and the note says why
        EXPECT_THAT(r.output, HasSubstr("ran on the TorchScript interpreter")) << r.output;
        EXPECT_THAT(r.output, HasSubstr("SYMX_CPU_ISA=baseline: no AVX2 kernels")) << r.output;
      } else if (std::string(name) == "exp1") {
        EXPECT_THAT(r.output, Not(HasSubstr("TorchScript interpreter"))) << cap << ": " << r.output;
      }
      const std::string episodes = Bytes(out + "/episodes.csv");
      ASSERT_GT(episodes.size(), 1000u) << out;
      if (first.empty()) {
        first = episodes;
      } else {
        EXPECT_TRUE(episodes == first) << name << ": SYMX_CPU_ISA=" << cap << " gave other episodes";
      }
    }
  }
  testing::RunShell("rm -rf " + dir);
}

// numerics: fast's Eigen tanh in its AVX-512 and AVX2 forms: the same episodes
// (no baseline: without AVX2 the models run on TorchScript, exact)
TEST(CpuIsa, FastNumericsGivesTheSameEpisodesInBothForms) {
  const std::string dir = testing::MakeTempDir();
  const std::string exp1 = std::string(SYMX_SOURCE_DIR) + "/configs/experiment1.yaml --policy base --policy reflection";
  std::string first;
  for (const std::string cap : {"", "avx2"}) {
    const std::string out = dir + "/fast_" + (cap.empty() ? "all" : cap);
    const testing::ShellResult r =
        Symx(cap, "run " + exp1 + " -n 2 --numerics fast --no-figures --no-progress -o " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(Bytes(out + "/summary.json"), HasSubstr("\"model_numerics\": {\"exact\": 0, \"fast\": 100}"));
    const std::string episodes = Bytes(out + "/episodes.csv");
    ASSERT_GT(episodes.size(), 1000u) << out;
    if (first.empty()) {
      first = episodes;
    } else {
      EXPECT_TRUE(episodes == first) << "numerics: fast, SYMX_CPU_ISA=" << cap << " gave other episodes";
    }
  }
  testing::RunShell("rm -rf " + dir);
}

// Two WidowX models trained under each cap: the native engine (AVX-512 or
// AVX2 forms) and LibTorch's ops (baseline) write the same model files and logs.
TEST(CpuIsa, TrainingGivesTheSameModelsUnderEveryCap) {
  const std::string dir = testing::MakeTempDir();
  std::string first_pt, first_csv;
  for (const std::string cap : {"", "avx2", "baseline"}) {
    const std::string out = dir + "/train_" + (cap.empty() ? "all" : cap);
    const std::string config = testing::WriteText(
        out + ".yaml", "task: widowx_reach\nseeds: {first: 3, count: 2}\nsteps: 3000\nensemble: 2\nthreads: 1\n"
                       "output: " + out + "\nlog: true\neval_episodes: 2\n");
    const testing::ShellResult r = Symx(cap, "train " + config + " --no-progress");
    ASSERT_EQ(r.status, 0) << r.output;
    if (cap == "baseline") {
      EXPECT_THAT(r.output, HasSubstr("libtorch engine: SYMX_CPU_ISA=baseline: no AVX2 kernels")) << r.output;
    } else {
      EXPECT_THAT(r.output, HasSubstr("native engine)")) << cap << ": " << r.output;
    }
    const std::string pt = Bytes(out + "/a2c_seed004.pt"), csv = Bytes(out + "/a2c_seed004.csv");
    ASSERT_FALSE(pt.empty());
    ASSERT_FALSE(csv.empty());
    if (first_pt.empty()) {
      first_pt = pt;
      first_csv = csv;
    } else {
      EXPECT_TRUE(pt == first_pt) << "SYMX_CPU_ISA=" << cap << " trained another model";
      EXPECT_TRUE(csv == first_csv) << "SYMX_CPU_ISA=" << cap << " logged another training";
    }
  }
  testing::RunShell("rm -rf " + dir);
}

}  // namespace
}  // namespace symx
