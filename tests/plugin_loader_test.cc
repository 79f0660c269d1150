// The plugin host's checks, each against a real (often deliberately broken)
// shared library built by this project.
#include "symx/runtime/plugin_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::vector<std::string> kTestDirs = {SYMX_TEST_PLUGIN_DIR, SYMX_PLUGIN_BUILD_DIR};

std::string OpenError(const std::string& library, const std::vector<std::string>& dirs = kTestDirs) {
  try {
    PluginLibrary::Open(library, dirs);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "no error";
}

std::string CreateError(const std::string& library,
                        const std::vector<std::pair<std::string, std::string>>& params, int obs_dim = 15,
                        int act_dim = 6) {
  try {
    SymmetryTransform t("t", PluginLibrary::Open(library, kTestDirs), params, obs_dim, act_dim);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PluginLoader, OpensTheShippedPlugins) {
  auto lib = PluginLibrary::Open("reflection", kTestDirs);
  EXPECT_STREQ(lib->descriptor().name, "reflection");
  EXPECT_EQ(lib->descriptor().abi_version, SYMX_PLUGIN_ABI_VERSION);
  EXPECT_THAT(lib->param_names(), ::testing::ElementsAre("obs_negate", "action_negate"));
  EXPECT_THAT(lib->path(), HasSubstr("libsymx_reflection.so"));
}

TEST(PluginLoader, NotFoundListsTheSearchedPaths) {
  EXPECT_THAT(OpenError("no_such_plugin"),
              AllOf(HasSubstr("'no_such_plugin' not found"),
                    HasSubstr(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_no_such_plugin.so"),
                    HasSubstr(std::string(SYMX_PLUGIN_BUILD_DIR) + "/libsymx_no_such_plugin.so")));
  EXPECT_THAT(OpenError("/nonexistent/libsymx_x.so"), HasSubstr("/nonexistent/libsymx_x.so: plugin library not found"));
}

TEST(PluginLoader, SearchPathOrderIsConfigThenEnvironmentThenInstall) {
  ::setenv("SYMX_PLUGIN_PATH", "/opt/a:/opt/b", 1);
  const auto path = PluginSearchPath({"/config/dir"});
  ::unsetenv("SYMX_PLUGIN_PATH");
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(path[0], "/config/dir");
  EXPECT_EQ(path[1], "/opt/a");
  EXPECT_EQ(path[2], "/opt/b");
  EXPECT_THAT(path[3], HasSubstr("lib/symx/plugins"));
}

TEST(PluginLoader, RejectsAFileThatIsNotASharedLibrary) {
  const std::string dir = testing::MakeTempDir();
  testing::WriteText(dir + "/libsymx_garbage.so", "this is not ELF");
  EXPECT_THAT(OpenError("garbage", {dir}), HasSubstr("libsymx_garbage.so: not a shared library"));
}

TEST(PluginLoader, RejectsAMissingEntrySymbol) {
  EXPECT_THAT(OpenError("no_entry"), AllOf(HasSubstr("libsymx_no_entry.so"),
                                           HasSubstr("entry symbol 'symx_plugin_entry' not found")));
}

TEST(PluginLoader, RejectsAWrongAbiVersion) {
  EXPECT_THAT(OpenError("wrong_abi"), AllOf(HasSubstr("plugin ABI version 2"), HasSubstr("speaks version 1")));
}

TEST(PluginLoader, RejectsAWrongStructSize) {
  EXPECT_THAT(OpenError("wrong_size"),
              AllOf(HasSubstr("descriptor is " + std::to_string(sizeof(symx_plugin) - 8) + " bytes"),
                    HasSubstr("expected " + std::to_string(sizeof(symx_plugin)))));
}

TEST(PluginLoader, RejectsANameMismatch) {
  EXPECT_THAT(OpenError("misnamed"), HasSubstr("plugin calls itself 'other_name', expected 'misnamed'"));
}

TEST(PluginLoader, RefusesFilesAndFoldersWritableByOthers) {
  const std::string dir = testing::MakeTempDir();
  const std::string copy = dir + "/libsymx_mirror_x.so";
  fs::copy_file(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_x.so", copy);
  EXPECT_NO_THROW(PluginLibrary::Open("mirror_x", {dir}));
  ::chmod(copy.c_str(), 0666);
  EXPECT_THAT(OpenError("mirror_x", {dir}), HasSubstr("file writable by others"));
  ::chmod(copy.c_str(), 0644);
  ::chmod(dir.c_str(), 0777);
  EXPECT_THAT(OpenError("mirror_x", {dir}), HasSubstr("which is writable by others"));
  ::chmod(dir.c_str(), 0700);

  // a symlink in a private folder to a library in a world-writable one is refused too
  const std::string open_dir = testing::MakeTempDir();
  fs::copy_file(copy, open_dir + "/libsymx_mirror_x.so");
  ::chmod(open_dir.c_str(), 0777);
  const std::string link_dir = testing::MakeTempDir();
  fs::create_symlink(open_dir + "/libsymx_mirror_x.so", link_dir + "/libsymx_mirror_x.so");
  EXPECT_THAT(OpenError("mirror_x", {link_dir}), HasSubstr("which is writable by others"));
  ::chmod(open_dir.c_str(), 0700);
}

TEST(PluginLoader, RejectsAnUnknownParameterListingTheAccepted) {
  EXPECT_THAT(CreateError("reflection", {{"obs_negat", "1 4"}}),
              AllOf(HasSubstr("unknown parameter 'obs_negat'"), HasSubstr("accepted: obs_negate, action_negate")));
}

TEST(PluginLoader, ReportsABadParameterValue) {
  EXPECT_THAT(CreateError("reflection", {{"obs_negate", "1 x"}}),
              AllOf(HasSubstr("rejected its parameters"), HasSubstr("'obs_negate': expected a list of integers")));
  EXPECT_THAT(CreateError("reflection", {{"obs_negate", "1 15"}}), HasSubstr("index 15 is out of range"));
  EXPECT_THAT(CreateError("faulty", {{"threshold", "-1"}}), HasSubstr("'threshold': must be >= 0"));
}

TEST(PluginLoader, RejectsADimensionMismatch) {
  EXPECT_THAT(CreateError("small_dims", {}), AllOf(HasSubstr("needs obs_dim 7"), HasSubstr("environment has 15, 6")));
}

TEST(PluginLoader, ATransformThatReportsAnErrorIsAnError) {
  SymmetryTransform obs_fail("f", PluginLibrary::Open("faulty", kTestDirs), {{"fail", "obs"}}, 15, 6);
  std::vector<float> in(30, 0.5f), out(30);
  try {
    obs_fail.TransformObs(in.data(), out.data(), 2);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'f': transform_obs failed: deliberate failure in transform_obs"));
  }
  SymmetryTransform act_fail("g", PluginLibrary::Open("faulty", kTestDirs), {{"fail", "action"}}, 15, 6);
  std::vector<float> a(12, 0.1f), b(12);
  EXPECT_THROW(act_fail.TransformAction(in.data(), a.data(), b.data(), 2), PluginError);
}

TEST(PluginLoader, NanOrInfFromATransformIsAnError) {
  SymmetryTransform nan_obs("n", PluginLibrary::Open("faulty", kTestDirs), {{"nan", "obs"}}, 15, 6);
  std::vector<float> in(30, 0.5f), out(30);
  try {
    nan_obs.TransformObs(in.data(), out.data(), 2);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("transform_obs produced NaN or Inf at row 1, index 14"));
  }
  SymmetryTransform inf_act("i", PluginLibrary::Open("faulty", kTestDirs), {{"nan", "action"}}, 15, 6);
  std::vector<float> a(12, 0.1f), b(12);
  EXPECT_THROW(inf_act.TransformAction(in.data(), a.data(), b.data(), 2), PluginError);
}

TEST(PluginLoader, LibraryOutlivesItsInstances) {
  std::unique_ptr<SymmetryTransform> t;
  {
    auto lib = PluginLibrary::Open("mirror_x", kTestDirs);
    t = std::make_unique<SymmetryTransform>("m", lib, std::vector<std::pair<std::string, std::string>>{}, 15, 6);
  }  // the last outside reference to the library is gone; the instance keeps it mapped
  std::vector<float> in(15, 1.0f), out(15);
  t->TransformObs(in.data(), out.data(), 1);
  EXPECT_EQ(out[0], -1.0f);
  EXPECT_EQ(out[1], 1.0f);
}

}  // namespace
}  // namespace symx
