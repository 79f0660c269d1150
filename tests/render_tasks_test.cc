// symx render on the tasks other than WidowX (render/src/scene_*.cc): the
// reacher with one of its trained models (models/reacher) and its reflection
// preset, the pendulum and point_mass (whose scene is generated). The
// pictures are checked: the target's colour where the target projects through
// the task's default camera, frames that change as the arm moves, two runs
// that give identical frames.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "symx/render/caption.h"
#include "symx/render/episode.h"
#include "symx/render/offscreen.h"
#include "symx/render/render_command.h"
#include "symx/render/scene.h"
#include "symx/runtime/model.h"
#include "symx/runtime/symmetry_set.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

namespace fs = std::filesystem;

// the reacher's target (rgba 0.9 0.2 0.2); the arena's border (0.9 0.4 0.6) has far more blue
bool Reddish(const unsigned char* p) { return p[0] > 100 && p[1] * 2 < p[0] && p[2] * 2 < p[0]; }
// point_mass's goal (0.1 0.8 0.1)
bool Greenish(const unsigned char* p) { return p[1] > p[0] + 40 && p[1] > p[2] + 40; }

int Differing(const Image& a, const Image& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.rgb.size(); i += 3) {
    n += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
  }
  return n;
}

// the centroid of the pixels `pred` accepts; false if fewer than min_pixels
bool Centroid(const Image& image, bool (*pred)(const unsigned char*), int min_pixels, double* x, double* y) {
  double sx = 0, sy = 0;
  int n = 0;
  for (int py = 0; py < image.height; ++py) {
    for (int px = 0; px < image.width; ++px) {
      if (pred(image.rgb.data() + (py * image.width + px) * 3)) {
        sx += px + 0.5;
        sy += py + 0.5;
        ++n;
      }
    }
  }
  if (n < min_pixels) return false;
  *x = sx / n;
  *y = sy / n;
  return true;
}

class RenderTasksTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir(); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    return testing::WriteText(dir_ + "/" + name, text);
  }
  // the reacher with a trained model, base and reflection
  RunConfig Reacher() const {
    return LoadRunConfig(Write("reacher.yaml",
                               "env: {task: reacher, episodes: 4, seed: 1000}\n"
                               "models: {reacher: " SYMX_SOURCE_DIR "/models/reacher/a2c_seed000.pt}\n"
                               "plugin_path: [" SYMX_PLUGIN_BUILD_DIR "]\n"
                               "plugins: [{name: reflect, preset: reflection}]\n"
                               "policies: {base: {candidates: []}, reflection: {candidates: [reflect]}}\n"
                               "output: out\n"));
  }
  static RenderOptions Options(const std::string& model, std::vector<std::string> policies, int w, int h) {
    RenderOptions o;
    o.model = model;
    o.policies = std::move(policies);
    o.episode = 1;
    o.width = w;
    o.height = h;
    o.progress = false;
    return o;
  }

  // episode 1 of the config's first model under its first policy
  static RecordedEpisode Record(const RunConfig& config, const Scene& scene) {
    const TaskSpec& spec = config.env.task->spec();
    const auto model = ActorCriticModel::Load(config.model_sets[0].files[0], spec.obs_dim, spec.act_dim, spec.name);
    const SymmetrySet set = SymmetrySet::Load(config, spec.obs_dim, spec.act_dim);
    SymmetryPolicy policy(set.CandidatesOf(config.policies[0]), ChooseMode::kValue, spec.obs_dim, spec.act_dim,
                          spec.action_low, spec.action_high);
    policy.set_name(config.policies[0].name);
    return RecordEpisode(*model, policy, config.env, 1, scene);
  }

  std::string dir_;
};

TEST_F(RenderTasksTest, ReacherTargetColourAppearsWhereTheTargetProjects) {
  UseSingleThreadedTorch();
  const RunConfig config = Reacher();
  const std::shared_ptr<const Scene> scene = SceneFor(*config.env.task);
  const RecordedEpisode episode = Record(config, *scene);
  ASSERT_EQ(episode.frames.size(), 51u);  // 50 steps and the state after the last
  const EpisodeFrame& first = episode.frames[0];
  ASSERT_TRUE(first.has_goal);
  // the target is the state's (x, y) at the target's height
  EXPECT_DOUBLE_EQ(first.goal[0], first.state[2]);
  EXPECT_DOUBLE_EQ(first.goal[1], first.state[3]);
  const int w = 320, h = 240;
  OffscreenRenderer renderer(scene, w, h, scene->DefaultCamera());
  Image image{w, h, std::vector<unsigned char>(w * h * 3)};
  PanelContent panel = PanelOf(episode, 0, false);
  panel.caption_titles.clear();
  panel.trail.clear();
  renderer.Render(panel, image.rgb.data());
  // the default camera shows the whole arena: its four corners project inside the picture
  for (double cx : {-0.3, 0.3}) {
    for (double cy : {-0.3, 0.3}) {
      const auto c = renderer.Project({cx, cy, 0.01});
      EXPECT_TRUE(c[0] > 0 && c[0] < w && c[1] > 0 && c[1] < h) << cx << ", " << cy;
    }
  }
  const auto target = renderer.Project(first.goal);
  double x = 0, y = 0;
  ASSERT_TRUE(Centroid(image, Reddish, 4, &x, &y)) << "no target-coloured pixels";
  EXPECT_NEAR(x, target[0], 3.0);
  EXPECT_NEAR(y, target[1], 3.0);
  // another target: the red moves with it
  panel.state[2] = -0.15;
  panel.state[3] = 0.12;
  renderer.Render(panel, image.rgb.data());
  const auto moved = renderer.Project({-0.15, 0.12, first.goal[2]});
  ASSERT_TRUE(Centroid(image, Reddish, 4, &x, &y));
  EXPECT_NEAR(x, moved[0], 3.0);
  EXPECT_NEAR(y, moved[1], 3.0);
  EXPECT_GT(std::hypot(moved[0] - target[0], moved[1] - target[1]), 20.0);
}

TEST_F(RenderTasksTest, ReacherFramesChangeAsTheArmMovesAndTwoRunsAreIdentical) {
  UseSingleThreadedTorch();
  const RunConfig config = Reacher();
  const RenderOptions options = Options("a2c_seed000", {"base", "reflection"}, 96, 72);
  const auto first = RenderPanels(config, options);
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(first[0].size(), 51u);
  EXPECT_GT(Differing(first[0][0], first[0][50]), 50);
  EXPECT_GT(Differing(first[0][10], first[0][11]), 0);
  const auto second = RenderPanels(config, options);
  for (std::size_t p = 0; p < first.size(); ++p) {
    for (std::size_t t = 0; t < first[p].size(); ++t) {
      ASSERT_EQ(first[p][t].rgb, second[p][t].rgb) << "policy " << p << ", frame " << t;
    }
  }
}

TEST_F(RenderTasksTest, PendulumAndPointMassRenderToo) {
  UseSingleThreadedTorch();
  // pendulum: a constant torque swings the rod; point_mass: a constant action moves the point
  testing::SaveLinearModel(dir_ + "/pendulum.pt", {0.0f, 0.0f, 0.0f}, 0.0f, {0.0f, 0.0f, 0.0f}, {2.0f});
  testing::SaveLinearModel(dir_ + "/point.pt", std::vector<float>(6, 0.0f), 0.0f, std::vector<float>(12, 0.0f),
                           {1.0f, 0.5f});
  const RunConfig pendulum = LoadRunConfig(Write("pendulum.yaml",
                                                 "env: {task: pendulum, episodes: 2, seed: 3}\n"
                                                 "models: {m: pendulum.pt}\n"
                                                 "policies: {base: {candidates: []}}\noutput: out\n"));
  const auto rod = RenderPanels(pendulum, Options("pendulum", {"base"}, 64, 48));
  ASSERT_EQ(rod[0].size(), 201u);
  EXPECT_GT(Differing(rod[0][0], rod[0][20]), 20);
  const RunConfig point = LoadRunConfig(Write("point.yaml",
                                              "env: {task: point_mass, episodes: 2, seed: 3}\n"
                                              "models: {m: point.pt}\n"
                                              "policies: {base: {candidates: []}}\noutput: out\n"));
  const auto panels = RenderPanels(point, Options("point", {"base"}, 96, 72));
  ASSERT_EQ(panels[0].size(), 51u);
  EXPECT_GT(Differing(panels[0][0], panels[0][50]), 20);
  // the generated scene puts the goal where the state says: its green where it projects
  const std::shared_ptr<const Scene> scene = SceneFor(*point.env.task);
  const RecordedEpisode episode = Record(point, *scene);
  EXPECT_DOUBLE_EQ(episode.frames[0].goal[0], episode.frames[0].state[2]);
  EXPECT_DOUBLE_EQ(episode.frames[0].goal[1], episode.frames[0].state[3]);
  OffscreenRenderer renderer(scene, 160, 120, scene->DefaultCamera());
  Image image{160, 120, std::vector<unsigned char>(160 * 120 * 3)};
  PanelContent panel = PanelOf(episode, 0, false);
  panel.caption_titles.clear();
  renderer.Render(panel, image.rgb.data());
  const auto goal = renderer.Project(episode.frames[0].goal);
  double x = 0, y = 0;
  ASSERT_TRUE(Centroid(image, Greenish, 4, &x, &y)) << "no goal-coloured pixels";
  EXPECT_NEAR(x, goal[0], 3.0);
  EXPECT_NEAR(y, goal[1], 3.0);
}

}  // namespace
}  // namespace symx
