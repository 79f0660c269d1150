// The GL backends of symx render (render/src/gl_context*.cc): the real
// binary with --gl and MUJOCO_GL, EGL's pictures against OSMesa's, a real
// EGL failure (glvnd pointed at no vendor library, as in a container with
// the loader but no libegl-mesa0 or GPU driver; Mesa's EGL without its DRI
// driver), and the one-backend-per-process rule
// in this process. The picture checks themselves run on EGL as
// RenderTest.*.egl (render_test under MUJOCO_GL=egl).
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "symx/envs/widowx_spec.h"
#include "symx/envs/widowx_task.h"
#include "symx/render/gl_context.h"
#include "symx/render/offscreen.h"
#include "symx/render/scene.h"
#include "render_fixture.h"
#include "run_shell.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// glvnd reads its vendor list from here: a file that does not exist leaves
// libEGL.so.1 without any EGL implementation
const std::string kNoEglVendor = "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/no_vendor.json ";

testing::ShellResult Symx(const std::string& env, const std::string& args) {
  return testing::RunShell("env -u MUJOCO_GL " + env + SYMX_BINARY + " " + args + " 2>&1");
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// "llvmpipe (LLVM 15.0.6, 256 bits)" out of the summary line's "(EGL surfaceless Mesa, llvmpipe (...))"
std::string Renderer(const std::string& summary) {
  const std::size_t at = summary.find("llvmpipe");
  if (at == std::string::npos) return "";
  return summary.substr(at, summary.find(')', at) + 1 - at);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class RenderEglTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    config_ = testing::WriteRenderFixture(dir_);  // tests/support/render_fixture.h
  }
  void TearDown() override { fs::remove_all(dir_); }

  // the whole 100-step episode 1 under both policies, every 10th frame as a strip
  std::string Args(const std::string& out) const {
    return "render " + config_ + " --model m0 --policy base --policy reflection --episode 1 --size 96x72 " +
           "--every 10 --no-progress -o " + out;
  }
  // quicker: one policy, small panels, three columns
  std::string SmallArgs(const std::string& out) const {
    return "render " + config_ + " --model m0 --policy reflection --episode 1 --size 48x36 --every 50 --no-progress -o " +
           out;
  }

  std::string dir_, config_;
};

TEST_F(RenderEglTest, EglAndOsMesaRenderTheSameEpisodeToTheSameBytes) {
  const std::string egl = dir_ + "/egl.png", osmesa = dir_ + "/osmesa.png";
  const auto e = Symx("", Args(egl) + " --gl egl");
  ASSERT_EQ(e.status, 0) << e.output;
  EXPECT_THAT(e.output, HasSubstr("(EGL"));
  const auto o = Symx("", Args(osmesa) + " --gl osmesa");
  ASSERT_EQ(o.status, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("(OSMesa"));
  // the same Mesa llvmpipe rasterises both here (OSMesa's gallium frontend and
  // EGL's DRI one; MuJoCo draws into its own multisampled FBO either way), and
  // the PNG encoder is bit-exact: identical frames, identical files. A GPU
  // behind EGL would draw other pixels; then only the picture checks hold.
  const std::string renderer = Renderer(e.output);
  if (renderer.rfind("llvmpipe", 0) != 0 || renderer != Renderer(o.output)) {
    GTEST_SKIP() << "EGL and OSMesa are not the same llvmpipe here: " << e.output << o.output;
  }
  const std::string a = ReadFile(egl), b = ReadFile(osmesa);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "EGL and OSMesa film strips differ";
}

TEST_F(RenderEglTest, MujocoGlPicksTheBackendAndGlOverridesIt) {
  const std::string out = dir_ + "/strip.png";
  auto r = Symx("MUJOCO_GL=egl ", SmallArgs(out));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(EGL"));
  r = Symx("", SmallArgs(out));  // neither: OSMesa
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(OSMesa"));
  r = Symx("MUJOCO_GL=auto ", SmallArgs(out));  // auto: EGL first
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(EGL"));
  r = Symx("MUJOCO_GL=glfw ", SmallArgs(out) + " --gl osmesa");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(OSMesa"));
  fs::remove(out);
  // a value symx cannot use: one line naming the variable, no file
  r = Symx("MUJOCO_GL=glfw ", SmallArgs(out));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("MUJOCO_GL=glfw: symx renders headless; expected osmesa, egl or auto"));
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(RenderEglTest, EglFailuresAreOneLineAndAutoFallsBackToOsMesa) {
  const std::string out = dir_ + "/strip.png";
  auto r = Symx(kNoEglVendor, SmallArgs(out) + " --gl egl");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("symx render: --gl egl: no EGL display: "));
  EXPECT_THAT(r.output, HasSubstr("(apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)"));
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Mesa's EGL without its DRI driver (swrast_dri.so, libgl1-mesa-dri): eglInitialize fails,
  // and Mesa's own warnings are kept off stderr
  r = Symx("LIBGL_DRIVERS_PATH=/nonexistent ", SmallArgs(out) + " --gl egl");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--gl egl: no EGL display: EGL surfaceless Mesa: eglInitialize failed (EGL_NOT_INITIALIZED)"));
  EXPECT_THAT(r.output, HasSubstr("libgl1-mesa-dri)"));
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // auto: EGL fails, OSMesa draws; MuJoCo's GL loader must then use OSMesa's
  // functions, not EGL's (libEGL stays RTLD_LOCAL until it has a context):
  // the same bytes as a plain OSMesa run
  r = Symx(kNoEglVendor, SmallArgs(out) + " --gl auto");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(OSMesa"));
  const std::string reference = dir_ + "/osmesa.png";
  r = Symx("", SmallArgs(reference) + " --gl osmesa");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(ReadFile(out) == ReadFile(reference));
}

TEST(RenderEglProcessTest, OneBackendPerProcess) {
  const WidowXReachTask task;
  const std::shared_ptr<const Scene> scene = SceneFor(task);
  {
    OffscreenRenderer egl(scene, 64, 48, scene->DefaultCamera(), GlBackend::kEgl);
    EXPECT_EQ(egl.Describe().rfind("EGL", 0), 0u) << egl.Describe();
  }
  // MuJoCo 2.2 has bound its GL functions to EGL's: OSMesa is refused, auto stays EGL
  try {
    OffscreenRenderer osmesa(scene, 64, 48, scene->DefaultCamera(), GlBackend::kOsMesa);
    ADD_FAILURE() << "OSMesa after EGL in one process was not refused";
  } catch (const RenderError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--gl osmesa: this process already renders with egl"));
    EXPECT_THAT(e.what(), HasSubstr("one backend per process"));
  }
  OffscreenRenderer later(scene, 64, 48, scene->DefaultCamera(), GlBackend::kAuto);
  EXPECT_EQ(later.Describe().rfind("EGL", 0), 0u) << later.Describe();
}

TEST(GlBackendTest, ParsesMujocoGlNames) {
  GlBackend b = GlBackend::kAuto;
  ASSERT_TRUE(ParseGlBackend("osmesa", &b));
  EXPECT_EQ(b, GlBackend::kOsMesa);
  ASSERT_TRUE(ParseGlBackend("egl", &b));
  EXPECT_EQ(b, GlBackend::kEgl);
  ASSERT_TRUE(ParseGlBackend("auto", &b));
  EXPECT_EQ(b, GlBackend::kAuto);
  EXPECT_FALSE(ParseGlBackend("EGL", &b));
  EXPECT_FALSE(ParseGlBackend("glfw", &b));
  EXPECT_FALSE(ParseGlBackend("", &b));
}

}  // namespace
}  // namespace symx
