// symx landscape (render/src/landscape*.cc, scripts/plot_landscape.py): the
// numbers against the critic called directly on observations the task builds
// (a trained reacher model, a linear WidowX critic whose landscape is known in
// closed form), the symmetry through the real reflection plugin, the PNG's
// size, and one-line errors that leave no file.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "symx/common/atomic_file.h"
#include "symx/envs/reacher.h"
#include "symx/envs/widowx_spec.h"
#include "symx/render/landscape.h"
#include "symx/runtime/model.h"
#include "symx/runtime/symmetry_set.h"
#include "run_shell.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

testing::ShellResult Symx(const std::string& args) {
  return testing::RunShell(std::string(SYMX_BINARY) + " " + args + " 2>&1");
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

class LandscapeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    reacher_ = testing::WriteText(dir_ + "/reacher.yaml",
                                  "env: {task: reacher, episodes: 4, seed: 1000}\n"
                                  "models: {reacher: " SYMX_SOURCE_DIR "/models/reacher/a2c_seed000.pt}\n"
                                  "plugin_path: [" SYMX_PLUGIN_BUILD_DIR "]\n"
                                  "plugins: [{name: reflect, preset: reflection}, {name: reflect2, preset: reflection}]\n"
                                  "policies: {base: {candidates: []}, reflection: {candidates: [reflect]},\n"
                                  "           both: {candidates: [reflect, reflect2]}}\n"
                                  "output: out\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string dir_, reacher_;
};

TEST_F(LandscapeTest, ReacherValuesAreTheCriticsOnTheTasksObservations) {
  UseSingleThreadedTorch();
  const RunConfig config = LoadRunConfig(reacher_);
  const Task& task = *config.env.task;
  const auto model = ActorCriticModel::Load(config.model_sets[0].files[0], 10, 2, "reacher");
  const SymmetrySet set = SymmetrySet::Load(config, 10, 2);
  const Candidate g = ResolveSymmetry(config, set, "reflect");
  const GoalSlice slice = GoalSliceOf(task, std::nullopt);
  const int n = 21;
  const Landscape l = ComputeLandscape(*model, g, task, slice, n);
  ASSERT_EQ(l.v.size(), static_cast<std::size_t>(n * n));
  EXPECT_EQ(l.x.front(), -kReacherTargetRadius);
  EXPECT_EQ(l.x.back(), kReacherTargetRadius);
  ASSERT_EQ(l.y[n / 2], 0.0);  // the mirror plane is a row of the grid
  // the arm at q = 0 at rest, the target at (x, y), through the reacher's own batch; the
  // reflection y -> -y by hand (sin q0, sin q1, target y, v0, v1, dy negated); the critic
  // called directly, as one batch of the same rows (a batch's size can change a float's last bit)
  ReacherBatch batch(1, ReacherOptions{});
  std::vector<float> obs, mirrored;
  std::vector<std::size_t> cells;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const std::size_t c = static_cast<std::size_t>(iy) * n + ix;
      const double x = l.x[ix], y = l.y[iy];
      if (std::hypot(x, y) >= kReacherTargetRadius) {
        EXPECT_FALSE(l.inside[c]);
        EXPECT_TRUE(std::isnan(l.v[c]));
        continue;
      }
      ASSERT_TRUE(l.inside[c]) << x << ", " << y;
      cells.push_back(c);
      const double state[6] = {0, 0, x, y, 0, 0};
      batch.SetState(0, state);
      std::vector<float> o(batch.observations(), batch.observations() + 10);
      obs.insert(obs.end(), o.begin(), o.end());
      for (int i : {2, 3, 5, 6, 7, 9}) o[i] = -o[i];
      mirrored.insert(mirrored.end(), o.begin(), o.end());
    }
  }
  const int inside = static_cast<int>(cells.size());
  std::vector<float> v(inside), v_g(inside);
  model->Value(obs.data(), inside, v.data());
  model->Value(mirrored.data(), inside, v_g.data());
  double max_gap = 0;
  for (int k = 0; k < inside; ++k) {
    const std::size_t c = cells[k];
    const int iy = static_cast<int>(c / n), ix = static_cast<int>(c % n);
    EXPECT_EQ(l.v[c], v[k]) << l.x[ix] << ", " << l.y[iy];
    EXPECT_EQ(l.v_g[c], v_g[k]) << l.x[ix] << ", " << l.y[iy];
    max_gap = std::max(max_gap, std::fabs(static_cast<double>(l.v_g[c] - l.v[c])));
    // on the mirror plane the reflected view is the view itself
    if (iy == n / 2) {
      EXPECT_EQ(l.v_g[c], l.v[c]) << l.x[ix];
    }
    // and the mirror image of a goal swaps the two views
    const std::size_t mirror = static_cast<std::size_t>(n - 1 - iy) * n + ix;
    EXPECT_FLOAT_EQ(l.v_g[c], l.v[mirror]) << l.x[ix] << ", " << l.y[iy];
  }
  EXPECT_GT(inside, 200);
  // the learned critic is not symmetric
  EXPECT_GT(max_gap, 0.05);
  // the CSV carries the same numbers, a float32 exactly
  const std::string csv = LandscapeCsv(l);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "x,y,inside,v,v_g,gap");
  EXPECT_EQ(Lines(csv), n * n + 1);
}

TEST_F(LandscapeTest, WidowXSliceAtZWithALinearCriticIsKnownInClosedForm) {
  UseSingleThreadedTorch();
  // V = -(goal y) + 0.1 (goal z) + 0.5 q2: the reflection (obs 1, 4, 7, 9 negated) flips the first term only
  std::vector<float> w(kObsDim, 0.0f);
  w[kObsGoal + 1] = -1.0f;
  w[kObsGoal + 2] = 0.1f;
  w[kObsJoints + 1] = 0.5f;
  testing::SaveLinearModel(dir_ + "/lin.pt", w, 0.0f, std::vector<float>(kActDim * kObsDim, 0.0f),
                           std::vector<float>(kActDim, 0.0f));
  const std::string path = testing::WriteText(dir_ + "/w.yaml",
                                              "env: {task: widowx_reach, episodes: 2, seed: 1}\n"
                                              "models: {m: lin.pt}\n"
                                              "plugin_path: [" SYMX_PLUGIN_BUILD_DIR "]\n"
                                              "plugins: [{name: reflect_y, library: reflection, "
                                              "params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}]\n"
                                              "policies: {reflection: {candidates: [reflect_y]}}\n"
                                              "output: out\n");
  const RunConfig config = LoadRunConfig(path);
  const auto model = ActorCriticModel::Load(dir_ + "/lin.pt", kObsDim, kActDim);
  const SymmetrySet set = SymmetrySet::Load(config, kObsDim, kActDim);
  const Candidate g = ResolveSymmetry(config, set, "reflection");  // a policy with one candidate
  EXPECT_EQ(g.label, "reflect_y");
  const GoalSlice slice = GoalSliceOf(*config.env.task, 0.3);
  const Landscape l = ComputeLandscape(*model, g, *config.env.task, slice, 5);
  EXPECT_EQ(l.x.front(), kGoalLow[0]);
  EXPECT_EQ(l.y.back(), kGoalHigh[1]);
  const double q2 = 0.5 * kStartPose[1];  // the arm at its start pose
  for (int iy = 0; iy < 5; ++iy) {
    for (int ix = 0; ix < 5; ++ix) {
      const std::size_t c = static_cast<std::size_t>(iy) * 5 + ix;
      ASSERT_TRUE(l.inside[c]);
      EXPECT_NEAR(l.v[c], -l.y[iy] + 0.03 + q2, 1e-6);
      EXPECT_NEAR(l.v_g[c], l.y[iy] + 0.03 + q2, 1e-6);
    }
  }
  EXPECT_THROW(GoalSliceOf(*config.env.task, 0.5), ConfigError);
}

TEST_F(LandscapeTest, WritesThePngCsvAndJsonThroughTheBinary) {
  const std::string png = dir_ + "/land.png";
  const auto r = Symx("landscape " + reacher_ + " --model a2c_seed000 --symmetry reflect --grid 9 -o " + png);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("reflect wins at"));
  // IHDR: 13.5 x 4.4 inches at 110 dpi
  std::ifstream in(png, std::ios::binary);
  std::vector<unsigned char> head(24);
  in.read(reinterpret_cast<char*>(head.data()), 24);
  ASSERT_EQ(std::string(head.begin() + 1, head.begin() + 4), "PNG");
  EXPECT_EQ((head[16] << 24) | (head[17] << 16) | (head[18] << 8) | head[19], 1485);
  EXPECT_EQ((head[20] << 24) | (head[21] << 16) | (head[22] << 8) | head[23], 484);
  const std::string csv = ReadFile(dir_ + "/land.csv");
  EXPECT_EQ(Lines(csv), 9 * 9 + 1);
  const std::string json = ReadFile(dir_ + "/land.json");
  EXPECT_THAT(json, HasSubstr("\"grid\": 9"));
  EXPECT_THAT(json, HasSubstr("\"symmetry\": \"reflect\""));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

// numerics: fast in the config: the critic symx run would compute (Eigen's tanh), said in the JSON;
// the same grid to ~1e-6, but not the exact run's digits
TEST_F(LandscapeTest, FollowsTheConfigsNumerics) {
  const std::string fast = testing::WriteText(dir_ + "/fast.yaml", ReadFile(reacher_) + "numerics: fast\n");
  const auto exact_run = Symx("landscape " + reacher_ + " --model a2c_seed000 --symmetry reflect --grid 9 -o " +
                              dir_ + "/exact.png");
  ASSERT_EQ(exact_run.status, 0) << exact_run.output;
  const auto fast_run =
      Symx("landscape " + fast + " --model a2c_seed000 --symmetry reflect --grid 9 -o " + dir_ + "/fast.png");
  ASSERT_EQ(fast_run.status, 0) << fast_run.output;
  EXPECT_THAT(ReadFile(dir_ + "/exact.json"), HasSubstr("\"numerics\": \"exact\""));
  EXPECT_THAT(ReadFile(dir_ + "/fast.json"), HasSubstr("\"numerics\": \"fast\""));
  const std::string exact_csv = ReadFile(dir_ + "/exact.csv"), fast_csv = ReadFile(dir_ + "/fast.csv");
  EXPECT_NE(exact_csv, fast_csv);
  std::istringstream a(exact_csv), b(fast_csv);
  std::string line_a, line_b;
  std::getline(a, line_a);
  std::getline(b, line_b);
  double worst = 0;
  int cells = 0;
  while (std::getline(a, line_a) && std::getline(b, line_b)) {
    double xa, ya, va, vga, xb, yb, vb, vgb;
    int ia, ib;
    if (std::sscanf(line_a.c_str(), "%lf,%lf,%d,%lf,%lf", &xa, &ya, &ia, &va, &vga) != 5 || ia == 0) continue;
    ASSERT_EQ(std::sscanf(line_b.c_str(), "%lf,%lf,%d,%lf,%lf", &xb, &yb, &ib, &vb, &vgb), 5) << line_b;
    EXPECT_EQ(xa, xb);
    EXPECT_EQ(ya, yb);
    worst = std::max({worst, std::fabs(va - vb), std::fabs(vga - vgb)});
    ++cells;
  }
  EXPECT_GT(cells, 10);
  EXPECT_LT(worst, 1e-4);
}

TEST_F(LandscapeTest, BadInputIsOneLineAndNoFile) {
  const std::string pendulum = testing::WriteText(dir_ + "/pendulum.yaml",
                                                  "env: {task: pendulum, episodes: 2, seed: 1}\n"
                                                  "models: {m: " SYMX_SOURCE_DIR "/models/reacher/a2c_seed000.pt}\n"
                                                  "policies: {base: {candidates: []}}\noutput: out\n");
  const std::string out = dir_ + "/x.png";
  const std::string base = "landscape " + reacher_ + " ";
  struct Case {
    std::string args;
    int status;
    std::string message;
  } cases[] = {
      {base + "--model nosuch --symmetry reflect -o " + out, 1, "--model nosuch: no such model"},
      {base + "--model a2c_seed000 --symmetry nosuch -o " + out, 1,
       "--symmetry nosuch: no such plugin, chain of plugins or policy (plugins: reflect, reflect2; policies with one candidate: reflection)"},
      {base + "--model a2c_seed000 --symmetry both -o " + out, 1, "--symmetry both: policy 'both' has 2 candidates"},
      {base + "--model a2c_seed000 --symmetry reflect --z 0.3 -o " + out, 1, "--z: task 'reacher' has its goals in a plane"},
      {base + "--model a2c_seed000 --symmetry reflect -o " + dir_ + "/x.jpg", 1, "expected an output ending in .png"},
      {base + "--model a2c_seed000 --symmetry reflect -o " + dir_ + "/no/x.png", 1, "does not exist"},
      {base + "--model a2c_seed000 --symmetry reflect --grid 1 -o " + out, 2, "--grid"},
      // 2 x 2 goals: the disk's bounding box's corners, all outside the disk
      {base + "--model a2c_seed000 --symmetry reflect --grid 2 -o " + out, 1, "--grid 2: no goal of the grid lies in reacher's goal set"},
      {"landscape " + pendulum + " --model a2c_seed000 --symmetry g -o " + out, 1, "task 'pendulum' has no goal to sweep"},
  };
  for (const Case& c : cases) {
    const auto r = Symx(c.args);
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(Lines(r.output), 1) << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(dir_ + "/x.csv")) << c.args;
  }
  // --z outside widowx_reach's goal box
  const std::string widowx = testing::WriteText(dir_ + "/w.yaml",
                                                "env: {task: widowx_reach, episodes: 2, seed: 1}\n"
                                                "models: {m: " SYMX_SOURCE_DIR "/models/exp1/a2c_seed000.pt}\n"
                                                "plugin_path: [" SYMX_PLUGIN_BUILD_DIR "]\n"
                                                "plugins: [{name: r, library: reflection, params: {obs_negate: [1], action_negate: [0]}}]\n"
                                                "policies: {base: {candidates: []}}\noutput: out\n");
  const auto r = Symx("landscape " + widowx + " --model a2c_seed000 --symmetry r --z 0.5 -o " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.output, HasSubstr("--z 0.5: expected 0.26..0.39"));
  EXPECT_EQ(Lines(r.output), 1) << r.output;
}

}  // namespace
}  // namespace symx
