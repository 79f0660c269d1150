// The plugin host's checks, each against a real (often deliberately broken)
// shared library built by this project.
#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/plugin_checks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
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

// a copy of the real mirror_x plugin at dir/libsymx_mirror_x.so
std::string CopyPlugin(const std::string& dir) {
  const std::string copy = dir + "/libsymx_mirror_x.so";
  fs::copy_file(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_x.so", copy);
  ::chmod(copy.c_str(), 0755);
  return copy;
}

TEST(PluginLoader, RefusesASymlinkPlacedInAWorldWritableFolder) {
  const std::string good_dir = testing::MakeTempDir();
  const std::string real = CopyPlugin(good_dir);
  const std::string open_dir = testing::MakeTempDir();
  ::chmod(open_dir.c_str(), 0777);  // no sticky bit: anybody may swap the link
  fs::create_symlink(real, open_dir + "/libsymx_mirror_x.so");
  const std::string e = OpenError("mirror_x", {open_dir});
  EXPECT_THAT(e, AllOf(HasSubstr(open_dir + "/libsymx_mirror_x.so: refusing to load a plugin from folder " + open_dir +
                                 ", which is writable by others (chmod o-w " + open_dir)));
  EXPECT_EQ(e.find('\n'), std::string::npos);
  ::chmod(open_dir.c_str(), 0700);
  EXPECT_NO_THROW(PluginLibrary::Open("mirror_x", {open_dir}));  // the same link, now safe
}

TEST(PluginLoader, RefusesAPrivateFolderInsideAWorldWritableOne) {
  const std::string outer = testing::MakeTempDir();
  const std::string inner = outer + "/plugins";
  fs::create_directory(inner);
  ::chmod(inner.c_str(), 0755);
  CopyPlugin(inner);
  ::chmod(outer.c_str(), 0777);  // anybody may rename `plugins` away and put their own there
  EXPECT_THAT(OpenError("mirror_x", {inner}),
              HasSubstr("refusing to load a plugin from folder " + outer + ", which is writable by others"));
  ::chmod(outer.c_str(), 01777);  // sticky, like /tmp: only the owner may rename it
  EXPECT_NO_THROW(PluginLibrary::Open("mirror_x", {inner}));
  ::chmod(outer.c_str(), 0700);
}

TEST(PluginLoader, RefusesAGroupWritableFile) {
  const std::string dir = testing::MakeTempDir();
  const std::string copy = CopyPlugin(dir);
  ::chmod(copy.c_str(), 0775);
  EXPECT_THAT(OpenError("mirror_x", {dir}), HasSubstr("file writable by its group (mode 0775; chmod g-w"));
}

TEST(PluginLoader, RefusesATruncatedLibraryBeforeItIsMapped) {
  const std::string dir = testing::MakeTempDir();
  std::ifstream in(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_x.so", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes.resize(2000);
  testing::WriteText(dir + "/libsymx_cut.so", bytes);
  EXPECT_THAT(OpenError("cut", {dir}), AllOf(HasSubstr("libsymx_cut.so: not a valid shared library ("),
                                              HasSubstr("past the end of the 2000-byte file)")));
}

TEST(PluginLoader, RefusesAnOldBoostDllAliasEntry) {
  EXPECT_THAT(OpenError("old_alias"),
              AllOf(HasSubstr("libsymx_old_alias.so: entry symbol 'symx_plugin_entry' is data, not a function"),
                    HasSubstr("rebuild the plugin against this SDK")));
}

TEST(PluginLoader, LoadsAPluginWrittenInC) {
  auto lib = PluginLibrary::Open("mirror_c", kTestDirs);
  EXPECT_STREQ(lib->descriptor().name, "mirror_c");
  EXPECT_THAT(lib->param_names(), ::testing::ElementsAre("obs_negate", "action_negate"));
  SymmetryTransform t("m", lib, {}, 15, 6);
  std::vector<float> obs(30), out(30), act(12), act_out(12);
  for (int i = 0; i < 30; ++i) obs[i] = static_cast<float>(i + 1);
  for (int i = 0; i < 12; ++i) act[i] = static_cast<float>(i + 1);
  t.TransformObs(obs.data(), out.data(), 2);
  for (int r = 0; r < 2; ++r) {
    for (int i = 0; i < 15; ++i) {
      const bool negated = i == 1 || i == 4 || i == 7 || i == 9;
      EXPECT_EQ(out[r * 15 + i], negated ? -obs[r * 15 + i] : obs[r * 15 + i]) << r << " " << i;
    }
  }
  t.TransformAction(obs.data(), act.data(), act_out.data(), 2);
  EXPECT_EQ(act_out[0], -1.0f);
  EXPECT_EQ(act_out[1], 2.0f);
  EXPECT_EQ(act_out[6], -7.0f);
  EXPECT_THAT(CreateError("mirror_c", {{"obs_negate", "1 x"}}), HasSubstr("'obs_negate': expected a list of integers"));
}

// a plugin that fills the 512-byte error buffer with no NUL, or writes newlines
TEST(PluginLoader, PluginMessagesAreTerminatedAndOneLine) {
  const std::string filled = CreateError("rude", {{"error", "fill"}});
  const std::string x511(511, 'x');
  EXPECT_THAT(filled, HasSubstr("rejected its parameters: " + x511));
  // nothing after the 511 bytes the buffer holds: not a 512th 'x', no stack bytes
  EXPECT_EQ(filled.substr(filled.find(": rejected its parameters: ") + 27), x511) << "read past the buffer";

  const std::string lines = CreateError("rude", {{"error", "newlines"}});
  EXPECT_THAT(lines, HasSubstr("rejected its parameters: first line second line [31mthird line"));
  EXPECT_EQ(lines.find_first_of("\n\r\t\x1b\a"), std::string::npos) << lines;

  SymmetryTransform later("r", PluginLibrary::Open("rude", kTestDirs), {{"error", "fill_later"}}, 15, 6);
  std::vector<float> in(15, 0.5f), out(15), a(6), b(6);
  try {
    later.TransformObs(in.data(), out.data(), 1);
    FAIL();
  } catch (const PluginError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m, "plugin 'r': transform_obs failed: " + x511) << "read past the buffer";
  }
  SymmetryTransform nl("n", PluginLibrary::Open("rude", kTestDirs), {{"error", "newlines_later"}}, 15, 6);
  try {
    nl.TransformAction(in.data(), a.data(), b.data(), 1);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    EXPECT_THAT(e.what(), HasSubstr("transform_action failed: first line second line"));
  }
}

TEST(PluginLoader, RejectsAnUnknownParameterListingTheAccepted) {
  EXPECT_THAT(CreateError("reflection", {{"obs_negat", "1 4"}}),
              AllOf(HasSubstr("unknown parameter 'obs_negat'"), HasSubstr("accepted: obs_negate, action_negate")));
}

TEST(PluginLoader, ReportsABadParameterValue) {
  EXPECT_THAT(CreateError("reflection", {{"obs_negate", "1 x"}}),
              AllOf(HasSubstr("rejected its parameters"), HasSubstr("'obs_negate': expected a list of integers")));
  EXPECT_THAT(CreateError("reflection", {{"obs_negate", "1 15"}, {"action_negate", "0"}}),
              HasSubstr("index 15 is out of range"));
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

TEST(PluginLoader, ASymlinkLoopIsAPluginErrorSayingSo) {
  const std::string dir = testing::MakeTempDir();
  fs::create_symlink(dir + "/libsymx_b.so", dir + "/libsymx_a.so");
  fs::create_symlink(dir + "/libsymx_a.so", dir + "/libsymx_b.so");
  try {
    PluginLibrary::Open("a", {dir});
    FAIL() << "a symlink loop loaded";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(::testing::HasSubstr("libsymx_a.so: cannot resolve the plugin file"),
                                           ::testing::HasSubstr("symbolic links")));
  }
}

TEST(PluginText, KeepsUtf8AndShowsOtherBytesAsHex) {
  // dlerror text of a library with damaged symbol names holds raw bytes
  EXPECT_EQ(PluginText("caf\xc3\xa9 \xff\x80 \xe2\x82 ok"), "caf\xc3\xa9 \\xFF\\x80 \\xE2\\x82 ok");
  EXPECT_EQ(PluginText("\xed\xa0\x80"), "\\xED\\xA0\\x80");  // a UTF-16 surrogate is no UTF-8
  EXPECT_EQ(PluginText("\xf0\x9f\x98\x80!"), "\xf0\x9f\x98\x80!");
  EXPECT_EQ(PluginText("\xc3", 1), "\\xC3");                     // cut by the buffer's end
}

}  // namespace
}  // namespace symx
