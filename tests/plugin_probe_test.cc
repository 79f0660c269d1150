// Libraries that die while loading (a throwing static initializer, a
// segfault, abort, a hang, a truncated file) are reported by name and the
// host lives; `symx plugins` lists every library, broken ones included; a
// plugin written in C runs through `symx verify` and `symx run`.
#include "symx/runtime/plugin_probe.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "symx/runtime/plugin_loader.h"
#include "temp_dir.h"
#include "test_models.h"
#include "run_shell.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

std::string OpenError(const std::string& library, const std::vector<std::string>& dirs) {
  try {
    PluginLibrary::Open(library, dirs);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "no error";
}

// the first n bytes of a real plugin, as dir/libsymx_NAME.so
std::string WriteTruncated(const std::string& dir, const std::string& name, size_t n) {
  std::ifstream in(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_x.so", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes.resize(n);
  return testing::WriteText(dir + "/libsymx_" + name + ".so", bytes);
}

using Result = testing::ShellResult;

Result Symx(const std::string& args, const std::string& env = "") {
  const std::string command = env + " " + SYMX_BINARY + " " + args + " 2>&1";
  return testing::RunShell(command);
}

const std::vector<std::string> kBroken = {SYMX_TEST_BROKEN_PLUGIN_DIR};

TEST(PluginProbe, TheProbeIsWhereTheHostLooks) { EXPECT_TRUE(fs::exists(PluginProbePath())) << PluginProbePath(); }

TEST(PluginProbe, AStaticInitializerThatThrowsIsReportedByName) {
  EXPECT_THAT(OpenError("init_throw", kBroken),
              AllOf(HasSubstr("libsymx_init_throw.so: plugin 'init_throw': aborted while loading (SIGABRT)"),
                    HasSubstr("uncaught exception: deliberate failure in a static initializer")));
}

TEST(PluginProbe, ASegfaultAbortOrHangWhileLoadingIsReportedByName) {
  EXPECT_THAT(OpenError("init_segv", kBroken), HasSubstr("plugin 'init_segv': crashed while loading (SIGSEGV)"));
  EXPECT_THAT(OpenError("init_abort", kBroken), HasSubstr("plugin 'init_abort': aborted while loading (SIGABRT)"));
  ::setenv("SYMX_PLUGIN_PROBE_TIMEOUT", "0.5", 1);
  const auto start = std::chrono::steady_clock::now();
  const std::string hung = OpenError("init_hang", kBroken);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::unsetenv("SYMX_PLUGIN_PROBE_TIMEOUT");
  EXPECT_THAT(hung, HasSubstr("plugin 'init_hang': hung while loading (killed after 0.5 s)"));
  EXPECT_LT(took, 5.0);
}

TEST(PluginProbe, ATruncatedLibraryIsAMessageNotASigbus) {
  const std::string dir = testing::MakeTempDir();
  WriteTruncated(dir, "cut", 2000);
  EXPECT_THAT(OpenError("cut", {dir}),
              AllOf(HasSubstr("libsymx_cut.so: not a valid shared library ("), HasSubstr("2000-byte file)")));
}

TEST(PluginProbe, PluginsListsEveryLibraryBrokenOnesIncluded) {
  const std::string dir = testing::MakeTempDir();
  fs::copy_file(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_x.so", dir + "/libsymx_mirror_x.so");
  fs::copy_file(std::string(SYMX_TEST_BROKEN_PLUGIN_DIR) + "/libsymx_init_segv.so", dir + "/libsymx_init_segv.so");
  WriteTruncated(dir, "cut", 2000);
  const Result r = Symx("plugins", "SYMX_PLUGIN_PATH=" + dir);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("mirror_x       abi 1  params [indices]"),
                              HasSubstr("cut            unusable: " + dir + "/libsymx_cut.so: not a valid shared library"),
                              HasSubstr("init_segv      unusable: " + dir +
                                        "/libsymx_init_segv.so: plugin 'init_segv': crashed while loading (SIGSEGV)"),
                              HasSubstr("reflection     abi 1")));  // and the installed ones after them
}

TEST(PluginProbe, PluginsPrintsPluginTextOnOneLine) {
  const Result r = Symx("plugins", "SYMX_PLUGIN_PATH=" SYMX_TEST_PLUGIN_DIR);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("    a description over two lines[2J\n"), Not(HasSubstr("\x1b")),
                              HasSubstr("old_alias      unusable: "), HasSubstr("rebuild the plugin against this SDK")));
}

TEST(PluginProbe, APluginWrittenInCVerifiesAndRuns) {
  const std::string dir = testing::MakeTempDir();
  fs::create_directories(dir + "/models");
  testing::SaveRandomMlpModel(dir + "/models/m0.pt", 0);
  const std::string config = testing::WriteText(
      dir + "/c.yaml",
      "env: {start: fixed, episodes: 4, seed: 1}\n"
      "models: {test: models/*.pt}\n"
      "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
      "plugins:\n"
      "  - {name: mirror, library: mirror_c}\n"
      "  - {name: mirror_params, library: mirror_c, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}\n"
      "policies:\n"
      "  base: {candidates: []}\n"
      "  c_mirror: {candidates: [mirror]}\n"
      "output: results\nfigures: false\n");
  const Result verify = Symx("verify " + config + " --states 100");
  EXPECT_EQ(verify.status, 0) << verify.output;
  EXPECT_THAT(verify.output, AllOf(HasSubstr("mirror: PASS"), HasSubstr("mirror_params: PASS")));
  const Result run = Symx("run " + config + " --no-progress");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("c_mirror"));
  EXPECT_TRUE(fs::exists(dir + "/results/episodes.csv"));

  testing::WriteText(dir + "/bad.yaml",
                     "plugin_path: [" SYMX_TEST_PLUGIN_DIR "]\n"
                     "plugins: [{name: mirror, library: mirror_c, params: {obs_negate: [1, 99]}}]\n");
  const Result bad = Symx("verify " + dir + "/bad.yaml");
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.output, HasSubstr("parameter 'obs_negate': index 99 is out of range for dimension 15"));
}

}  // namespace
}  // namespace symx
