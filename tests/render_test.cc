// symx render (render/): real MuJoCo model, real GL context, real
// TorchScript model and reflection plugin; the pictures are checked, not only
// the files: the goal's colour where the goal projects, frames that change as
// the arm moves, identical frames from two runs, the ghost, and one-line errors.
// ctest runs it twice: render_test (OSMesa, the default) and render_test_egl
// (MUJOCO_GL=egl: every check again on an EGL context).
#include <gtest/gtest.h>
#include <gmock/gmock.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "symx/envs/widowx_spec.h"
#include "symx/render/caption.h"
#include "symx/render/episode.h"
#include "symx/render/offscreen.h"
#include "symx/render/render_command.h"
#include "symx/render/scene.h"
#include "symx/runtime/model.h"
#include "symx/runtime/symmetry_set.h"
#include "temp_dir.h"
#include "test_models.h"
#include "render_fixture.h"
#include "run_shell.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int kW = 96, kH = 72;  // small panels: fast, also under the sanitizers

using Result = testing::ShellResult;

Result Symx(const std::string& args) {
  const std::string command = std::string(SYMX_BINARY) + " " + args + " 2>&1";
  return testing::RunShell(command);
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// the goal sphere (rgba 0.1 0.8 0.1): green well above red and blue
bool Greenish(const unsigned char* p) { return p[1] > p[0] + 40 && p[1] > p[2] + 40; }
// the ghost arm (0.25 0.45 1.0, translucent): blue well above red and green
bool Bluish(const unsigned char* p) { return p[2] > p[0] + 50 && p[2] > p[1] + 20; }

int Count(const Image& image, bool (*pred)(const unsigned char*)) {
  int n = 0;
  for (std::size_t i = 0; i < image.rgb.size(); i += 3) n += pred(image.rgb.data() + i);
  return n;
}

int Differing(const Image& a, const Image& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.rgb.size(); i += 3) {
    n += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
  }
  return n;
}

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    config_ = testing::WriteRenderFixture(dir_);  // tests/support/render_fixture.h
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunConfig Config(int steps = 12) const {
    RunConfig config = LoadRunConfig(config_);
    WidowXReachOptions options;
    options.episode_steps = steps;  // a short episode: a few frames
    config.env.task = std::make_shared<const WidowXReachTask>(options);
    return config;
  }
  RenderOptions Options() const {
    RenderOptions o;
    o.model = "set/m0";
    o.policies = {"base", "reflection"};
    o.episode = 2;
    o.width = kW;
    o.height = kH;
    o.progress = false;
    return o;
  }

  std::string dir_, config_;
};

// MUJOCO_GL picks the backend (egl under render_test_egl), OSMesa without it
TEST_F(RenderTest, RendersWithTheBackendMujocoGlNames) {
  const RunConfig config = Config();
  const std::shared_ptr<const Scene> scene = SceneFor(*config.env.task);
  OffscreenRenderer renderer(scene, kW, kH, scene->DefaultCamera(), GlBackendFromEnvironment());
  const char* env = std::getenv("MUJOCO_GL");
  const bool egl = env != nullptr && std::string(env) == "egl";
  EXPECT_EQ(renderer.Describe().rfind(egl ? "EGL" : "OSMesa", 0), 0u) << renderer.Describe();
}

TEST_F(RenderTest, GoalColourAppearsWhereTheGoalProjects) {
  UseSingleThreadedTorch();
  const RunConfig config = Config();
  const auto model = ActorCriticModel::Load(dir_ + "/models/m0.pt", kObsDim, kActDim);
  const SymmetrySet set = SymmetrySet::Load(config, kObsDim, kActDim);
  SymmetryPolicy policy(set.CandidatesOf(config.policies[0]), ChooseMode::kValue, kObsDim, kActDim,
                        kActionLow, kActionHigh);
  policy.set_name("base");
  const std::shared_ptr<const Scene> scene = SceneFor(*config.env.task);
  const RecordedEpisode episode = RecordEpisode(*model, policy, config.env, 2, *scene);
  OffscreenRenderer renderer(scene, 160, 120, scene->DefaultCamera(), GlBackendFromEnvironment());
  Image image{160, 120, std::vector<unsigned char>(160 * 120 * 3)};
  PanelContent panel = PanelOf(episode, 0, false);
  panel.caption_titles.clear();  // no caption over the goal
  renderer.Render(panel, image.rgb.data());
  ASSERT_TRUE(episode.frames[0].has_goal);
  // the state vector's goal (q1..q5, goal xyz) is where the scene puts it
  for (int k = 0; k < 3; ++k) EXPECT_EQ(episode.frames[0].goal[k], panel.state[kNumJoints + k]);
  const auto goal = renderer.Project(episode.frames[0].goal);
  ASSERT_GT(goal[0], 0);
  ASSERT_LT(goal[0], 160);
  ASSERT_GT(goal[1], 0);
  ASSERT_LT(goal[1], 120);
  // the centroid of the green pixels sits on the projected goal
  double sx = 0, sy = 0;
  int n = 0;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      if (Greenish(image.rgb.data() + (y * 160 + x) * 3)) {
        sx += x + 0.5;
        sy += y + 0.5;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 5) << "no goal-coloured pixels";
  EXPECT_NEAR(sx / n, goal[0], 4.0);
  EXPECT_NEAR(sy / n, goal[1], 4.0);
  // moving the goal moves the green: projected elsewhere, rendered elsewhere
  const std::array<double, 3> moved_goal = {0.15, -0.1, 0.3};
  std::copy(moved_goal.begin(), moved_goal.end(), panel.state.begin() + kNumJoints);
  renderer.Render(panel, image.rgb.data());
  const auto moved = renderer.Project(moved_goal);
  const int px = static_cast<int>(moved[0]), py = static_cast<int>(moved[1]);
  ASSERT_TRUE(px >= 0 && px < 160 && py >= 0 && py < 120);
  EXPECT_TRUE(Greenish(image.rgb.data() + (py * 160 + px) * 3));
  EXPECT_GT(std::hypot(moved[0] - goal[0], moved[1] - goal[1]), 5.0);
}

TEST_F(RenderTest, FramesChangeAsTheArmMovesAndTwoRunsAreIdentical) {
  UseSingleThreadedTorch();
  const RunConfig config = Config();
  const auto first = RenderPanels(config, Options());
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(first[0].size(), 13u);  // 12 steps and the state after the last
  EXPECT_GT(Differing(first[0][0], first[0][12]), 200);
  EXPECT_GT(Differing(first[0][5], first[0][6]), 0);
  const auto second = RenderPanels(config, Options());
  for (std::size_t p = 0; p < first.size(); ++p) {
    for (std::size_t t = 0; t < first[p].size(); ++t) {
      ASSERT_EQ(first[p][t].rgb, second[p][t].rgb) << "policy " << p << ", frame " << t;
    }
  }
  // the film strip: a row per policy, a column per 5th frame and the last (0, 5, 10, 12)
  const auto strip = Compose(first, OutputKind::kPng, 5);
  ASSERT_EQ(strip.size(), 1u);
  EXPECT_EQ(strip[0].width, 4 * kW + 3 * 2);
  EXPECT_EQ(strip[0].height, 2 * kH + 2);
  const auto frames = Compose(first, OutputKind::kGif, 5);
  ASSERT_EQ(frames.size(), 13u);
  EXPECT_EQ(frames[0].width, 2 * kW + 2);
  // through ffmpeg: a GIF, and no temporary file left
  const std::string gif = dir_ + "/clip.gif";
  EncodeFrames(frames, OutputKind::kGif, 10, gif);
  std::ifstream g(gif, std::ios::binary);
  std::string magic(6, '\0');
  g.read(magic.data(), 6);
  EXPECT_EQ(magic, "GIF89a");
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST_F(RenderTest, GhostDrawsTheWinningViewOnlyWhenAskedAndWhenItWon) {
  UseSingleThreadedTorch();
  const RunConfig config = Config();
  RenderOptions options = Options();
  const auto plain = RenderPanels(config, options);
  options.ghost = true;
  const auto ghost = RenderPanels(config, options);
  // base: the identity always wins, nothing to draw; reflection wins from step 1 here
  EXPECT_EQ(plain[0][6].rgb, ghost[0][6].rgb);
  EXPECT_EQ(Count(plain[1][6], Bluish), 0);
  EXPECT_GT(Count(ghost[1][6], Bluish), 10);
}

TEST_F(RenderTest, WritesThePngStripThroughTheBinary) {
  const std::string png = dir_ + "/strip.png";
  const std::string common = config_ + " --model m0 --policy base --policy reflection --episode 1 --size 32x24 --no-progress ";
  Result r = Symx("render " + common + "--every 50 -o " + png);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ms per frame"));
  // IHDR: width and height of 3 columns (0, 50, 100) x 2 rows with 2-pixel gaps
  std::ifstream in(png, std::ios::binary);
  std::vector<unsigned char> head(24);
  in.read(reinterpret_cast<char*>(head.data()), 24);
  ASSERT_EQ(std::string(head.begin() + 1, head.begin() + 4), "PNG");
  EXPECT_EQ((head[16] << 24) | (head[17] << 16) | (head[18] << 8) | head[19], 3 * 32 + 2 * 2);
  EXPECT_EQ((head[20] << 24) | (head[21] << 16) | (head[22] << 8) | head[23], 2 * 24 + 2);
}

TEST_F(RenderTest, BadInputIsOneLineAndNoFile) {
  const std::string out = dir_ + "/x.png";
  const std::string base = "render " + config_ + " --no-progress ";
  struct Case {
    std::string args;
    int status;
    std::string message;
  } cases[] = {
      {"--model nosuch --policy base --episode 0 -o " + out, 1, "--model nosuch: no such model"},
      {"--model m0 --policy nosuch --episode 0 -o " + out, 1, "--policy nosuch: no such policy (have: base, reflection)"},
      {"--model m0 --policy base --episode 5 -o " + out, 1, "--episode 5: expected 0..4"},
      {"--model m0 --policy base --episode -1 -o " + out, 2, "--episode"},
      {"--model m0 --policy base --episode 0 -o " + dir_ + "/x.avi", 1, "expected an output ending in .png"},
      {"--model m0 --policy base --episode 0 -o " + dir_ + "/no/such/x.png", 1, "does not exist"},
      {"--model m0 --policy base --episode 0 --size 10x10 -o " + out, 2, "--size: expected WxH"},
      {"--model m0 --policy base --episode 0 --camera 1,2 -o " + out, 2, "--camera: expected AZIMUTH,ELEVATION,DISTANCE"},
      {"--model m0 --policy base --episode 0 --gl vulkan -o " + out, 2, "--gl: expected osmesa, egl or auto, got 'vulkan'"},
  };
  for (const Case& c : cases) {
    const Result r = Symx(base + c.args);
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(Lines(r.output), 1) << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

}  // namespace
}  // namespace symx
