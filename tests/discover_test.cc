// symx discover: the search on the real tasks (widowx_reach, point_mass,
// pendulum) with the real plugins, through the library and the real binary.
// It finds the paper's reflection and the full mirror on WidowX, the mirrors
// (and the diagonal swaps) on point_mass and the reflection on pendulum;
// every candidate it prints passes `symx verify` when pasted into a config;
// the identity is only the group's e0; bad input is one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "run_shell.h"
#include "symx/envs/task_registry.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_search.h"
#include "symx/common/yaml_reader.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int status;
  std::string out, err;
};

Result Symx(const std::string& args, const std::string& dir) {
  const std::string err_file = dir + "/stderr.txt";
  const testing::ShellResult r = testing::RunShell(std::string(SYMX_BINARY) + " " + args + " 2>" + err_file);
  std::string err;
  if (FILE* f = std::fopen(err_file.c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) err.append(buf, n);
    std::fclose(f);
  }
  return {r.status, r.output, err};
}

LinearCandidate Signs(const std::vector<int>& obs, const std::vector<int>& action) {
  LinearCandidate c{SignedPermutation::Identity(static_cast<int>(obs.size())),
                    SignedPermutation::Identity(static_cast<int>(action.size()))};
  c.obs.sign = obs;
  c.action.sign = action;
  return c;
}

const LinearCandidate kPaperReflection =
    Signs({1, -1, 1, 1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1}, {-1, 1, 1, 1, 1, 1});
const LinearCandidate kFullMirror = Signs({1, -1, 1, 1, -1, 1, 1, -1, 1, -1, 1, 1, 1, -1, 1}, {-1, 1, 1, 1, -1, 1});

bool Contains(const std::vector<LinearCandidate>& v, const LinearCandidate& c) {
  return std::find(v.begin(), v.end(), c) != v.end();
}

TEST(SymmetrySearch, FindsThePapersReflectionAndTheFullMirrorOnWidowX) {
  const SearchResult r = SearchSignedPermutations(*MakeTask("widowx_reach"), SearchOptions());
  EXPECT_TRUE(Contains(r.survivors, kPaperReflection));
  EXPECT_TRUE(Contains(r.survivors, kFullMirror));
  for (const auto& c : r.survivors) EXPECT_FALSE(c.IsIdentity());
  // xyz permuted 6 ways, obs[14] joint_6 (always 0) and the unused gripper action kept
  EXPECT_EQ(r.counts.axis_permutations, 6);
  EXPECT_EQ(r.counts.fixed_obs, std::vector<int>({14}));
  EXPECT_EQ(r.counts.fixed_actions, std::vector<int>({5}));
  EXPECT_EQ(r.counts.obs_tried, 6 * (1 << 14));
  EXPECT_EQ(r.counts.pairs_tried, r.counts.obs_realizable * (1 << 5));
  EXPECT_EQ(r.counts.pairs_passed, static_cast<int64_t>(r.survivors.size()) + 1) << "the identity passes too";
  EXPECT_LT(r.counts.seconds, 10.0);
}

TEST(SymmetrySearch, ComposesAsAChainAndGeneratesTheKleinGroupOnWidowX) {
  const LinearCandidate q5 = Signs({1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1, 1}, {1, 1, 1, 1, -1, 1});
  EXPECT_EQ(Compose(kPaperReflection, q5), kFullMirror);
  EXPECT_TRUE(Compose(kFullMirror, kFullMirror).IsIdentity());
  const std::vector<GroupElement> group = GenerateGroup({kPaperReflection, q5}, 15, 6);
  ASSERT_EQ(group.size(), 4u);
  EXPECT_TRUE(group[0].map.IsIdentity());
  EXPECT_TRUE(group[0].word.empty());
  EXPECT_EQ(group[3].map, kFullMirror);
  EXPECT_EQ(group[3].word, std::vector<int>({0, 1}));
}

TEST(SymmetrySearch, PermutationsComposeInChainOrder) {
  // a swap then a sign flip is not the flip then the swap
  LinearCandidate swap{SignedPermutation::Identity(2), SignedPermutation::Identity(1)};
  swap.obs.perm = {1, 0};
  const LinearCandidate flip = Signs({-1, 1}, {1});
  const float in[2] = {3, 5};
  float mid[2], out[2], both[2];
  swap.obs.Apply(in, mid);
  flip.obs.Apply(mid, out);
  Compose(swap, flip).obs.Apply(in, both);
  EXPECT_EQ(both[0], out[0]);
  EXPECT_EQ(both[1], out[1]);
  EXPECT_EQ(both[0], -5.0f);
}

TEST(DiscoverConfig, RunAndVerifyAcceptTheVerifyAndDiscoverSections) {
  // read by verify_setup.cc and discover_command.cc; the run config reader lets them through
  const YamlDocument doc = YamlDocument::Parse(
      "env: {task: pendulum}\nverify: {steps: 5}\ndiscover: {prefilter_states: 4}\nplugins: []\n", "c.yaml");
  EXPECT_NO_THROW(ReadRunConfig(doc, "c.yaml", "/tmp", ConfigUse::kPluginsOnly));
}

class DiscoverCommandTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir(); }
  // discover on `config`, then `symx verify` on its output pasted below `env`
  Result DiscoverAndVerify(const std::string& config, const std::string& env, Result* verify) {
    const Result d = Symx("discover " + config, dir_);
    const std::string pasted = testing::WriteText(dir_ + "/pasted.yaml", env + "\n" + d.out);
    *verify = Symx("verify " + pasted, dir_);
    return d;
  }
  std::string dir_;
};

TEST_F(DiscoverCommandTest, WidowXReflectionFullMirrorAndRotationAllPassVerifyWhenPasted) {
  Result verify;
  const std::string env = "env: {task: widowx_reach, episodes: 100, seed: 0}";
  const Result d = DiscoverAndVerify(SYMX_SOURCE_DIR "/configs/discover.yaml", env, &verify);
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(d.err, "");
  EXPECT_THAT(d.out, AllOf(HasSubstr("- name: reflection\n"),
                           HasSubstr("params: {obs_signs: [1, -1, 1, 1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1], "
                                     "action_signs: [-1, 1, 1, 1, 1, 1]}"),
                           HasSubstr("(the task's preset 'reflection')"), HasSubstr("- name: full_mirror\n"),
                           HasSubstr("(the task's preset 'full_mirror')"), HasSubstr("- name: rotate_to_zero_9\n"),
                           HasSubstr("params: {vectors: [0, 3, 6], angle_index: 9}")));
  // the size of each stage
  EXPECT_THAT(d.out, AllOf(HasSubstr("observation maps tried 98304, realizable on 16 states 4"),
                           HasSubstr("pairs tried 128, one-step equivariant 4 (identity included)"),
                           HasSubstr("# rotations: 4 tried, 4 passed the prefilter")));
  // the fixed angles pass 16 states but not verify (the +-pi seam): rejected, not printed
  EXPECT_THAT(d.out, HasSubstr("4 accepted, 3 rejected (rotate_90_deg_9, rotate_180_deg_9, rotate_270_deg_9)"));
  EXPECT_THAT(d.out, Not(HasSubstr("name: rotate_90_deg_9")));
  EXPECT_THAT(d.out, AllOf(HasSubstr("generate: order 4\n"), HasSubstr("#   e0 = identity\n"),
                           HasSubstr("- [rotate_to_zero_9, full_mirror]")));
  EXPECT_EQ(verify.status, 0) << verify.out << verify.err;
  EXPECT_THAT(verify.out, HasSubstr("symx verify: all 7 transforms are symmetries of widowx_reach"));
}

TEST_F(DiscoverCommandTest, PointMassMirrorsAndDiagonalSwapsFormTheSquaresGroup) {
  const std::string env = "env: {task: point_mass}";
  const std::string config = testing::WriteText(dir_ + "/pm.yaml", env + "\n");
  Result verify;
  const Result d = DiscoverAndVerify(config, env, &verify);
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_THAT(d.out, AllOf(HasSubstr("- name: mirror_x\n"), HasSubstr("- name: mirror_y\n"),
                           HasSubstr("obs_permutation: [1, 0, 3, 2, 5, 4]"), HasSubstr("generate: order 8\n"),
                           HasSubstr("7 accepted, 0 rejected")));
  EXPECT_EQ(verify.status, 0) << verify.out << verify.err;
  EXPECT_THAT(verify.out, HasSubstr("all 7 transforms are symmetries of point_mass"));
}

TEST_F(DiscoverCommandTest, PendulumReflectionOverSeveralStepsAndNoIdentity) {
  const std::string env = "env: {task: pendulum}\nverify: {steps: 10, states: 500}";
  const std::string config = testing::WriteText(dir_ + "/p.yaml", env + "\n");
  Result verify;
  const Result d = DiscoverAndVerify(config, env, &verify);
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_THAT(d.out, AllOf(HasSubstr("(500 interior states"), HasSubstr("10 steps"),
                           HasSubstr("params: {obs_signs: [1, -1, -1], action_signs: [-1]}"),
                           HasSubstr("generate: order 2\n"), HasSubstr("1 accepted, 0 rejected")));
  EXPECT_THAT(d.out, Not(HasSubstr("obs_signs: [1, 1, 1], action_signs: [1]"))) << "the identity is no symmetry found";
  EXPECT_EQ(verify.status, 0) << verify.out << verify.err;
  EXPECT_THAT(verify.out, HasSubstr("10 steps from each state"));
}

// the reacher (a torque-driven task): over 20 physics-driven steps the search
// finds the reflection y -> -y (its preset), the reflection x -> -x (q0 -> pi -
// q0) and their product, the rotation by 180 degrees: the Klein four-group.
TEST_F(DiscoverCommandTest, ReacherReflectionsAndTheHalfTurnOverTwentySteps) {
  const std::string env = "env: {task: reacher}\nverify: {steps: 20, states: 500, clip_states: 100}";
  const std::string config = testing::WriteText(dir_ + "/r.yaml", env + "\n");
  Result verify;
  const Result d = DiscoverAndVerify(config, env, &verify);
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_THAT(d.out, AllOf(HasSubstr("(the task's preset 'reflection')"),
                           HasSubstr("params: {obs_signs: [1, 1, -1, -1, 1, -1, -1, -1, 1, -1], action_signs: [-1, -1]}"),
                           HasSubstr("params: {obs_signs: [-1, 1, 1, -1, -1, 1, -1, -1, -1, 1], action_signs: [-1, -1]}"),
                           HasSubstr("params: {obs_signs: [-1, 1, -1, 1, -1, -1, 1, 1, -1, -1], action_signs: [1, 1]}"),
                           HasSubstr("20 steps"), HasSubstr("3 accepted, 0 rejected"), HasSubstr("generate: order 4\n")));
  EXPECT_EQ(verify.status, 0) << verify.out << verify.err;
  EXPECT_THAT(verify.out, HasSubstr("all 3 transforms are symmetries of reacher"));
}

TEST_F(DiscoverCommandTest, PrintsNothingThatVerifyRejects) {
  // over 50 steps the pendulum's instability grows the reflection's float
  // rounding past 1e-4 (docs/verify.md): the one-step prefilter passes it, verify does not
  const std::string config = testing::WriteText(dir_ + "/p50.yaml", "env: {task: pendulum}\nverify: {steps: 50}\n");
  const Result d = Symx("discover " + config, dir_);
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_THAT(d.out, AllOf(HasSubstr("one-step equivariant 2 (identity included)"),
                           HasSubstr("50 steps, tolerance 1.0e-04): 0 accepted, 1 rejected (reflection)"),
                           HasSubstr("plugins: []\n"), Not(HasSubstr("- name:"))));
  const std::string pasted = testing::WriteText(dir_ + "/v.yaml", "env: {task: pendulum}\nplugins: [{name: r, preset: reflection}]\nverify: {steps: 50}\n");
  EXPECT_EQ(Symx("verify " + pasted, dir_).status, 3) << "verify rejects it too";
}

TEST_F(DiscoverCommandTest, BadInputIsOneLineNamingTheFileLineAndKey) {
  Result r = Symx("discover " + dir_ + "/missing.yaml", dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "symx discover: " + dir_ + "/missing.yaml: cannot open file\n");

  const std::string bad = testing::WriteText(dir_ + "/bad.yaml", "env: {task: pendulum}\ndiscover:\n  rotation: []\n");
  r = Symx("discover " + bad, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "symx discover: " + bad +
                       ":3: discover: unknown key 'rotation' (accepted: prefilter_states, permute_axes, rotations)\n");

  const std::string index = testing::WriteText(
      dir_ + "/index.yaml", "env: {task: pendulum}\ndiscover:\n  rotations:\n    - {vectors: [0], angle_index: 3}\n");
  r = Symx("discover " + index, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "symx discover: " + index + ":4: discover.rotations[0].angle_index: expected an observation index 0..2, got 3\n");

  const std::string steps = testing::WriteText(dir_ + "/steps.yaml", "env: {task: pendulum}\nverify: {steps: 0}\n");
  r = Symx("discover " + steps, dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "symx discover: " + steps + ":2: verify.steps: expected an integer 1..1000, got 0\n");

  EXPECT_EQ(Symx("discover", dir_).status, 2) << "usage: the config is required";
}

}  // namespace
}  // namespace symx
