// The command line through the real binary: subcommands, help and usage
// errors (one line on stderr, exit status 2, pointing to the right --help).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "run_shell.h"


namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

using Result = testing::ShellResult;

Result Symx(const std::string& args) {
  const std::string command = std::string(SYMX_BINARY) + " " + args + " 2>&1";
  return testing::RunShell(command);
}

// a usage error: exactly this one line, status 2
void ExpectUsage(const std::string& args, const std::string& line) {
  const Result r = Symx(args);
  EXPECT_EQ(r.status, 2) << args;
  EXPECT_EQ(r.output, line + "\n") << args;
}

// The dynamic loader's list of what a command loads (LD_DEBUG=files), and its status.
Result LoadedBy(const std::string& args) {
  return testing::RunShell("LD_DEBUG=files " + std::string(SYMX_BINARY) + " " + args + " 2>&1 >/dev/null");
}

TEST(Cli, LibTorchLoadsOnlyForAModelTheNativeEngineDoesNotRun) {
  // the trainer's exports run natively: LibTorch's ~0.75 s start-up is never paid (docs/performance.md)
  char dir[] = "/tmp/symx_cli_XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string src = SYMX_SOURCE_DIR;
  const Result version = LoadedBy("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_THAT(version.output, Not(HasSubstr("libtorch")));
  const Result native = LoadedBy("run " + src + "/configs/experiment1.yaml --policy reflection -n 1 --no-figures "
                                 "--no-progress -o " + dir + "/exp1");
  EXPECT_EQ(native.status, 0);
  EXPECT_THAT(native.output, HasSubstr("libmujoco"));  // the list is real
  EXPECT_THAT(native.output, Not(HasSubstr("libtorch")));
  // the pendulum's SB3 imports are TorchScript of their own: the engine's library and LibTorch come in
  const Result imported = LoadedBy("run " + src + "/configs/pendulum.yaml --policy base -n 1 --no-figures "
                                   "--no-progress -o " + dir + "/pendulum");
  EXPECT_EQ(imported.status, 0);
  EXPECT_THAT(imported.output, AllOf(HasSubstr("libsymx_torchscript.so"), HasSubstr("libtorch_cpu")));
  testing::RunShell(std::string("rm -rf ") + dir);
}

TEST(Cli, UnknownSubcommandNamesItAndTheKnownOnes) {
  ExpectUsage("frobnicate", "symx: unknown subcommand 'frobnicate' (have: run, verify, discover, plugins, tasks, train, render, landscape, import, compare) (see symx --help)");
  ExpectUsage("", "symx: a subcommand is required (have: run, verify, discover, plugins, tasks, train, render, landscape, import, compare) (see symx --help)");
  ExpectUsage("help frobnicate",
              "symx: unknown subcommand 'frobnicate' (have: run, verify, discover, plugins, tasks, train, render, landscape, import, compare) (see symx --help)");
}

TEST(Cli, HelpPrintsHelp) {
  const Result all = Symx("help");
  EXPECT_EQ(all.status, 0);
  EXPECT_THAT(all.output, AllOf(HasSubstr("Usage: symx [OPTIONS] [SUBCOMMAND]"), HasSubstr("run"), HasSubstr("verify")));
  const Result run = Symx("help run");
  EXPECT_EQ(run.status, 0);
  EXPECT_THAT(run.output, AllOf(HasSubstr("Usage: symx run [OPTIONS] config"), HasSubstr("--threads")));
  EXPECT_EQ(Symx("help verify").status, 0);
}

TEST(Cli, UsageErrorsPointToTheSubcommandsHelp) {
  ExpectUsage("run", "symx: config is required (see symx run --help)");
  ExpectUsage("verify", "symx: config is required (see symx verify --help)");
  ExpectUsage("run x.yaml --bogus", "symx: The following argument was not expected: --bogus (see symx run --help)");
}

TEST(Cli, ImportNamesTheFormatAndPointsToItsHelp) {
  ExpectUsage("import", "symx: import: expected a model format (have: sb3) (see symx import --help)");
  ExpectUsage("import keras m.h5", "symx: import: unknown model format 'keras' (have: sb3) (see symx import --help)");
  ExpectUsage("import sb3 -o m.pt", "symx: model is required (see symx import sb3 --help)");
  ExpectUsage("import sb3 m.zip -o m.onnx",
              "symx: --output: expected a .pt file name, got 'm.onnx' (see symx import sb3 --help)");
  ExpectUsage("import sb3 m.zip -o m.pt --vecnormalize ''",
              "symx: --vecnormalize: expected a VecNormalize pickle, got '' (see symx import sb3 --help)");
}

TEST(Cli, IntegerOptionsSayWhatTheyExpect) {
  ExpectUsage("run x.yaml -j abc", "symx: --threads: expects an integer 1..256, got 'abc' (see symx run --help)");
  ExpectUsage("run x.yaml -j 0", "symx: --threads: expects an integer 1..256, got '0' (see symx run --help)");
  ExpectUsage("run x.yaml -j 257", "symx: --threads: expects an integer 1..256, got '257' (see symx run --help)");
  ExpectUsage("run x.yaml -j 2x", "symx: --threads: expects an integer 1..256, got '2x' (see symx run --help)");
  ExpectUsage("verify x.yaml --states 1.5",
              "symx: --states: expects an integer 1..100000000, got '1.5' (see symx verify --help)");
}

TEST(Cli, PolicyGivenTwiceOrEmptyIsAUsageError) {
  // checked before the config is read: x.yaml does not exist
  ExpectUsage("run x.yaml --policy base --policy base", "symx: --policy base: given twice (see symx run --help)");
  ExpectUsage("run x.yaml --policy ''", "symx: --policy: expected a policy name, got '' (see symx run --help)");
  ExpectUsage("run x.yaml --policy", "symx: --policy: 1 required TEXT missing (see symx run --help)");
}

TEST(Cli, AnEmptyOutputFolderIsAUsageError) {
  ExpectUsage("run x.yaml -o ''", "symx: --output: expected a results folder, got '' (see symx run --help)");
}

}  // namespace
}  // namespace symx
