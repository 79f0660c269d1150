// IsolatedPlugin: a plugin instance in symx_plugin_server. Real plugins (the
// shipped reflection and rotation, tests/plugins/crashing.cc), real child processes.
#include "symx/runtime/isolated_plugin.h"

#include <dirent.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "symx/runtime/plugin_loader.h"

namespace symx {
namespace {

using Params = std::vector<std::pair<std::string, std::string>>;
// widowx_reach's presets: the shipped plugins have no default indices
const Params kReflect = {{"obs_negate", "1 4 7 9"}, {"action_negate", "0"}};
const Params kRotate = {{"vectors", "0 3 6"}, {"angle_index", "9"}};
constexpr int kObs = 15, kAct = 6;

std::string Crashing() { return std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_crashing.so"; }
std::string Shipped(const std::string& name) {
  return std::string(SYMX_PLUGIN_BUILD_DIR) + "/" + PluginFileName(name);
}

std::unique_ptr<IsolatedPlugin> StartCrashing(const std::string& name, const Params& params,
                                              double timeout_s = 30) {
  IsolatedPluginOptions options;
  options.timeout_s = timeout_s;
  return IsolatedPlugin::Start(name, Crashing(), params, kObs, kAct, options);
}

std::vector<float> Random(size_t n, uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::vector<float> v(n);
  for (float& x : v) x = u(gen);
  return v;
}

// the message of the PluginError that f throws ("" if none)
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

std::set<int> OpenFds(pid_t pid) {
  std::set<int> out;
  const std::string dir = pid == 0 ? "/proc/self/fd" : "/proc/" + std::to_string(pid) + "/fd";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] != '.' && std::atoi(e->d_name) != dirfd(d)) out.insert(std::atoi(e->d_name));
  }
  closedir(d);
  return out;
}

bool Reaped(pid_t pid) {
  int status;
  return waitpid(pid, &status, WNOHANG) < 0 && errno == ECHILD;
}

// The in-process transform and the isolated one give the same bits on random batches.
void ExpectIdentical(const std::string& library, const Params& params) {
  SCOPED_TRACE(library);
  SymmetryTransform local(library, PluginLibrary::Open(library, {SYMX_PLUGIN_BUILD_DIR}), params, kObs, kAct);
  auto remote = IsolatedPlugin::Start(library, Shipped(library), params, kObs, kAct);
  EXPECT_EQ(remote->state_dependent(), local.state_dependent());
  EXPECT_EQ(remote->flags(), local.library().descriptor().flags);
  uint32_t seed = 1;
  for (int64_t rows : {1, 7, 100, 1000}) {
    const auto obs = Random(rows * kObs, seed++), ref = Random(rows * kObs, seed++);
    const auto act = Random(rows * kAct, seed++);
    std::vector<float> a(rows * kObs), b(rows * kObs, -7.0f), c(rows * kAct), d(rows * kAct, -7.0f);
    local.TransformObs(obs.data(), a.data(), rows);
    remote->TransformObs(obs.data(), b.data(), rows);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0) << "transform_obs, rows " << rows;
    local.TransformObsWith(ref.data(), obs.data(), a.data(), rows);
    remote->TransformObsWith(ref.data(), obs.data(), b.data(), rows);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0) << "transform_obs_with, rows " << rows;
    local.TransformAction(obs.data(), act.data(), c.data(), rows);
    remote->TransformAction(obs.data(), act.data(), d.data(), rows);
    EXPECT_EQ(std::memcmp(c.data(), d.data(), c.size() * 4), 0) << "transform_action, rows " << rows;
  }
}

TEST(IsolatedPlugin, GivesTheInProcessBitsForReflectionAndRotation) {
  ExpectIdentical("reflection", kReflect);
  ExpectIdentical("reflection", {{"obs_negate", "1 4 7 9 13"}, {"action_negate", "0 4"}});
  ExpectIdentical("rotation", kRotate);  // state-dependent: transform_obs_with crosses too
  ExpectIdentical("rotation", {{"vectors", "0 3 6"}, {"angle_index", "9"}, {"angle_deg", "30"}});
}

TEST(IsolatedPlugin, GrowsTheSharedMemoryForBigBatchesAndServesSmallOnesAfter) {
  SymmetryTransform local("r", PluginLibrary::Open("rotation", {SYMX_PLUGIN_BUILD_DIR}), kRotate, kObs, kAct);
  auto remote = IsolatedPlugin::Start("r", Shipped("rotation"), kRotate, kObs, kAct);
  for (int64_t rows : {3, 100000, 5, 20000, 150000}) {  // 64 KiB at first; 150000 rows: 2 x 9 MB
    const auto obs = Random(rows * kObs, static_cast<uint32_t>(rows)), act = Random(rows * kAct, 9);
    std::vector<float> a(rows * kObs), b(rows * kObs), c(rows * kAct), d(rows * kAct);
    local.TransformObs(obs.data(), a.data(), rows);
    remote->TransformObs(obs.data(), b.data(), rows);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0) << "rows " << rows;
    local.TransformAction(obs.data(), act.data(), c.data(), rows);
    remote->TransformAction(obs.data(), act.data(), d.data(), rows);
    EXPECT_EQ(std::memcmp(c.data(), d.data(), c.size() * 4), 0) << "rows " << rows;
  }
}

TEST(IsolatedPlugin, ASegfaultInTransformObsNamesPluginCallAndSignalAndTheHostLives) {
  auto p = StartCrashing("boom", {{"fault", "segv"}, {"after", "2"}});
  const pid_t child = p->pid();
  const auto obs = Random(kObs * 4, 1);
  std::vector<float> out(obs.size());
  for (int i = 0; i < 2; ++i) {  // the first calls work: a correct mirror
    p->TransformObs(obs.data(), out.data(), 4);
    EXPECT_EQ(out[1], -obs[1]);
    EXPECT_EQ(out[2], obs[2]);
  }
  EXPECT_EQ(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 4); }),
            "plugin 'boom': crashed in transform_obs (SIGSEGV)");
  EXPECT_TRUE(Reaped(child));
  EXPECT_EQ(p->pid(), -1);
  // later calls fail at once with the same words, whatever the call
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 4); }),
            "plugin 'boom': crashed in transform_obs (SIGSEGV)");
  EXPECT_EQ(ErrorOf([&] { p->TransformAction(obs.data(), out.data(), out.data(), 1); }),
            "plugin 'boom': crashed in transform_obs (SIGSEGV)");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(100));
}

TEST(IsolatedPlugin, AnAbortInTransformActionNamesSigabrt) {
  auto p = StartCrashing("ab", {{"fault", "abort"}, {"in", "action"}});
  const auto obs = Random(kObs, 2), act = Random(kAct, 3);
  std::vector<float> out(kObs);
  p->TransformObs(obs.data(), out.data(), 1);  // only the action map aborts
  EXPECT_EQ(ErrorOf([&] { p->TransformAction(obs.data(), act.data(), out.data(), 1); }),
            "plugin 'ab': crashed in transform_action (SIGABRT)");
}

TEST(IsolatedPlugin, AnExitInsideACallSaysTheStatus) {
  auto p = StartCrashing("ex", {{"fault", "exit"}});
  const auto obs = Random(kObs, 2);
  std::vector<float> out(kObs);
  EXPECT_EQ(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 1); }),
            "plugin 'ex': exited with status 3 in transform_obs");
}

TEST(IsolatedPlugin, AHungCallIsKilledAfterTheTimeout) {
  auto p = StartCrashing("slow", {{"fault", "hang"}});
  p->set_timeout(0.3);
  const pid_t child = p->pid();
  const auto obs = Random(kObs, 2);
  std::vector<float> out(kObs);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 1); }),
            "plugin 'slow': hung in transform_obs (killed after 0.3 s)");
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(took, std::chrono::milliseconds(300));
  EXPECT_LT(took, std::chrono::seconds(5));
  EXPECT_TRUE(Reaped(child));
}

TEST(IsolatedPlugin, ACrashInCreateIsReportedByStart) {
  EXPECT_EQ(ErrorOf([] { StartCrashing("c", {{"fault", "segv"}, {"in", "create"}}); }),
            "plugin 'c': crashed in create (SIGSEGV)");
  EXPECT_EQ(ErrorOf([] { StartCrashing("c", {{"fault", "hang"}, {"in", "create"}}, 0.2); }),
            "plugin 'c': hung in create (killed after 0.2 s)");
}

TEST(IsolatedPlugin, ALibraryThatCrashesWhileLoadingIsNamed) {
  ASSERT_EQ(setenv("SYMX_TEST_CRASH_ON_LOAD", "1", 1), 0);  // read by the child's copy of the environment
  const std::string message = ErrorOf([] { StartCrashing("l", {}); });
  unsetenv("SYMX_TEST_CRASH_ON_LOAD");
  EXPECT_EQ(message, "plugin 'l': crashed while loading (SIGSEGV)");
}

TEST(IsolatedPlugin, ARefusedCreateSaysWhatTheInProcessLoaderSays) {
  const Params bad = {{"obs_negate", "1"}, {"action_negate", "6"}};
  const std::string local = ErrorOf([&] {
    SymmetryTransform("m", PluginLibrary::Open("reflection", {SYMX_PLUGIN_BUILD_DIR}), bad, kObs, kAct);
  });
  ASSERT_THAT(local, testing::HasSubstr("rejected its parameters: parameter 'action_negate'"));
  EXPECT_EQ(ErrorOf([&] { IsolatedPlugin::Start("m", Shipped("reflection"), bad, kObs, kAct); }), local);
  EXPECT_EQ(ErrorOf([] { StartCrashing("c", {{"fault", "bogus"}}); }),
            "plugin 'c' (" + Crashing() +
                "): rejected its parameters: parameter 'fault': expected segv, abort, exit, hang, "
                "garbage or error, got 'bogus'");
}

TEST(IsolatedPlugin, APluginErrorComesBackOnOneLineAndTheInstanceLivesOn) {
  auto p = StartCrashing("e", {{"fault", "error"}, {"after", "1"}});
  const auto obs = Random(kObs, 2);
  std::vector<float> out(kObs);
  p->TransformObs(obs.data(), out.data(), 1);
  const std::string message = ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 1); });
  EXPECT_THAT(message, testing::StartsWith("plugin 'e': transform_obs failed: deliberate failure second line xxx"));
  EXPECT_EQ(message.find_first_of("\n\r"), std::string::npos);
  EXPECT_LT(message.size(), 600u);  // the plugin's 512-byte buffer, no more
  EXPECT_NE(p->pid(), -1);
  ASSERT_NE(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 1); }), "");  // still errs, still alive
  EXPECT_NE(p->pid(), -1);
}

TEST(IsolatedPlugin, GarbageOutputIsRefusedAsNanOrInf) {
  auto p = StartCrashing("g", {{"fault", "garbage"}});
  const auto obs = Random(kObs * 2, 2);
  std::vector<float> out(obs.size());
  EXPECT_EQ(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 2); }),
            "plugin 'g': transform_obs produced NaN or Inf at row 0, index 0");
}

TEST(IsolatedPlugin, AChildKilledFromOutsideIsReportedAndSigpipeSparesTheHost) {
  auto p = StartCrashing("k", {});
  const pid_t child = p->pid();
  ASSERT_EQ(kill(child, SIGKILL), 0);
  // wait until it is a zombie, so that the request meets a closed socket: EPIPE, and no SIGPIPE
  // (MSG_NOSIGNAL; Linux raises none for SEQPACKET anyway, but the host must live either way)
  for (int i = 0; i < 500; ++i) {
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string pid_text, comm, state;
    stat >> pid_text >> comm >> state;
    if (state == "Z") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto obs = Random(kObs, 2);
  std::vector<float> out(kObs);
  EXPECT_EQ(ErrorOf([&] { p->TransformObs(obs.data(), out.data(), 1); }),
            "plugin 'k': crashed in transform_obs (SIGKILL)");
  EXPECT_TRUE(Reaped(child));
}

TEST(IsolatedPlugin, DestructionReapsTheChildAndLeaksNoDescriptor) {
  const std::set<int> before = OpenFds(0);
  // a descriptor opened without O_CLOEXEC must not reach the child either
  const int leaky = open("/dev/null", O_RDONLY);
  ASSERT_GE(leaky, 0);
  auto p = IsolatedPlugin::Start("r", Shipped("reflection"), kReflect, kObs, kAct);
  const pid_t child = p->pid();
  ASSERT_GT(child, 0);
  EXPECT_EQ(OpenFds(child), (std::set<int>{0, 1, 2, 3, 4}));
  p.reset();
  EXPECT_TRUE(Reaped(child));
  EXPECT_EQ(kill(child, 0), -1);
  close(leaky);
  EXPECT_EQ(OpenFds(0), before);
  // and after a crash
  auto q = StartCrashing("boom", {{"fault", "segv"}});
  std::vector<float> obs(kObs), out(kObs);
  EXPECT_NE(ErrorOf([&] { q->TransformObs(obs.data(), out.data(), 1); }), "");
  q.reset();
  EXPECT_EQ(OpenFds(0), before);
}

TEST(IsolatedPlugin, ACrashInDestroyIsOneLineOnStderr) {
  auto p = StartCrashing("d", {{"fault", "abort"}, {"in", "destroy"}});
  const pid_t child = p->pid();
  testing::internal::CaptureStderr();
  p.reset();  // a destructor cannot throw
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "symx: plugin 'd': crashed in destroy (SIGABRT)\n");
  EXPECT_TRUE(Reaped(child));
}

TEST(IsolatedPlugin, LoadsAnAlreadyOpenLibraryDescriptor) {
  const int fd = open(Shipped("reflection").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  IsolatedPluginOptions options;
  options.library_fd = fd;
  auto p = IsolatedPlugin::Start("r", Shipped("reflection"), kReflect, kObs, kAct, options);
  EXPECT_EQ(OpenFds(p->pid()), (std::set<int>{0, 1, 2, 3, 4, 5}));
  SymmetryTransform local("r", PluginLibrary::Open("reflection", {SYMX_PLUGIN_BUILD_DIR}), kReflect, kObs, kAct);
  const auto obs = Random(kObs * 3, 5);
  std::vector<float> a(obs.size()), b(obs.size());
  local.TransformObs(obs.data(), a.data(), 3);
  p->TransformObs(obs.data(), b.data(), 3);
  EXPECT_EQ(a, b);
  close(fd);
}

TEST(IsolatedPlugin, SaysWhenTheServerOrTheLibraryCannotStart) {
  IsolatedPluginOptions options;
  options.server_path = "/nonexistent/symx_plugin_server";
  EXPECT_EQ(ErrorOf([&] { IsolatedPlugin::Start("r", Shipped("reflection"), kReflect, kObs, kAct, options); }),
            "plugin 'r': cannot start the plugin server /nonexistent/symx_plugin_server: No such file or "
            "directory");
  const std::string text = std::string(SYMX_SOURCE_DIR) + "/README.md";
  EXPECT_THAT(ErrorOf([&] { IsolatedPlugin::Start("t", text, {}, kObs, kAct); }),
              testing::StartsWith("plugin 't' (" + text + "): cannot load shared library: "));
  EXPECT_TRUE(std::ifstream(DefaultPluginServerPath()).good()) << DefaultPluginServerPath();
}

TEST(IsolatedPlugin, InstancesOnSeveralThreadsEachKeepTheirOwnChild) {
  SymmetryTransform local("r", PluginLibrary::Open("rotation", {SYMX_PLUGIN_BUILD_DIR}), kRotate, kObs, kAct);
  std::vector<std::thread> threads;
  std::vector<int> mismatches(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      auto p = IsolatedPlugin::Start("r", Shipped("rotation"), kRotate, kObs, kAct);
      for (int i = 0; i < 50; ++i) {
        const auto obs = Random(kObs * 10, static_cast<uint32_t>(100 * t + i));
        std::vector<float> a(obs.size()), b(obs.size());
        local.TransformObs(obs.data(), a.data(), 10);
        p->TransformObs(obs.data(), b.data(), 10);
        mismatches[t] += a != b;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches, std::vector<int>(4, 0));
}

}  // namespace
}  // namespace symx
