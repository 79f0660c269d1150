// plugins/planar_rotation through the real loader: the rotation of (x, y)
// pairs on known vectors (by -atan2 of a reference pair, and by a fixed
// angle), against the reacher's own rotated state, and its parameter errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "symx/envs/reacher.h"
#include "symx/runtime/plugin_loader.h"

namespace symx {
namespace {

using ::testing::HasSubstr;
using Params = std::vector<std::pair<std::string, std::string>>;

constexpr int kObs = 10, kAct = 2;

std::unique_ptr<SymmetryTransform> Make(const Params& params, int obs_dim = kObs) {
  return std::make_unique<SymmetryTransform>(
      "rot", PluginLibrary::Open("planar_rotation", {SYMX_TEST_PLUGIN_DIR, SYMX_PLUGIN_BUILD_DIR}), params,
      obs_dim, kAct);
}

std::vector<float> Obs(const SymmetryTransform& t, const std::vector<float>& in) {
  std::vector<float> out(in.size());
  t.TransformObs(in.data(), out.data(), static_cast<int64_t>(in.size() / t.obs_dim()));
  return out;
}

std::string Refusal(const Params& params, int obs_dim = kObs) {
  try {
    Make(params, obs_dim);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::vector<float> ReacherObs(const double* state) {
  ReacherBatch env(1, {});
  env.SetState(0, state);
  return std::vector<float>(env.observations(), env.observations() + kObs);
}

TEST(PlanarRotationPlugin, RotatesPairsByMinusTheReferenceAngle) {
  auto t = Make({{"pairs", "0 2 4 5"}, {"angle_from", "4 5"}});
  EXPECT_TRUE(t->state_dependent());
  EXPECT_FALSE(t->claims_involution());
  // reference (4, 5) = (0, 2): azimuth 90 degrees, so every pair turns by -90: (x, y) -> (y, -x)
  const std::vector<float> o = {0.6f, 0.3f, 0.8f, -0.1f, 0.0f, 2.0f, 7.0f, -7.0f, 0.5f, 0.25f};
  const auto m = Obs(*t, o);
  EXPECT_NEAR(m[0], 0.8, 1e-7);
  EXPECT_NEAR(m[2], -0.6, 1e-7);
  EXPECT_NEAR(m[4], 2.0, 1e-7);  // the reference vector lands on +x
  EXPECT_NEAR(m[5], 0.0, 1e-7);
  for (int i : {1, 3, 6, 7, 8, 9}) EXPECT_EQ(m[i], o[i]) << "index " << i << " is in no pair";
  // actions unchanged
  const std::vector<float> a = {0.7f, -1.5f};
  std::vector<float> out(2);
  t->TransformAction(o.data(), a.data(), out.data(), 1);
  EXPECT_EQ(out, a);
  // with another reference row, that row's angle is used: (4, 5) = (-1, 0), azimuth 180
  std::vector<float> ref = o;
  ref[4] = -1.0f;
  ref[5] = 0.0f;
  std::vector<float> with(kObs);
  t->TransformObsWith(ref.data(), o.data(), with.data(), 1);
  EXPECT_NEAR(with[0], -0.6, 1e-7);
  EXPECT_NEAR(with[2], -0.8, 1e-7);
  EXPECT_NEAR(with[5], -2.0, 1e-7);
}

TEST(PlanarRotationPlugin, ByMinusQ0GivesTheReachersStateWithQ0ZeroAndTheSceneTurned) {
  auto t = Make({{"pairs", "0 2 4 5 8 9"}, {"angle_from", "0 2"}});
  const double q0 = 2.3;
  const double s[6] = {q0, -0.7, 0.12, -0.09, 1.5, -3.0};
  const auto m = Obs(*t, ReacherObs(s));
  const double c = std::cos(-q0), sn = std::sin(-q0);
  const double turned[6] = {0.0, -0.7, c * s[2] - sn * s[3], sn * s[2] + c * s[3], 1.5, -3.0};
  const auto expected = ReacherObs(turned);
  for (int i = 0; i < kObs; ++i) EXPECT_NEAR(m[i], expected[i], 2e-7) << "index " << i;
}

TEST(PlanarRotationPlugin, FixedAngleFourTimesNinetyIsTheIdentity) {
  auto t = Make({{"pairs", "0 2 8 9"}, {"angle_deg", "90"}});
  const std::vector<float> o = {0.6f, 0.3f, 0.8f, -0.1f, 0.1f, 0.2f, 7.0f, -7.0f, 0.5f, 0.25f};
  const auto once = Obs(*t, o);
  EXPECT_NEAR(once[0], -0.8, 1e-7);  // (x, y) -> (-y, x)
  EXPECT_NEAR(once[2], 0.6, 1e-7);
  EXPECT_NEAR(once[8], -0.25, 1e-7);
  EXPECT_NEAR(once[9], 0.5, 1e-7);
  const auto four = Obs(*t, Obs(*t, Obs(*t, once)));
  for (int i = 0; i < kObs; ++i) EXPECT_NEAR(four[i], o[i], 1e-6) << "index " << i;
  // batches: each row by its own angle
  auto by_ref = Make({{"pairs", "4 5"}, {"angle_from", "4 5"}});
  std::vector<float> two(2 * kObs, 0.0f);
  two[4] = 0.0f, two[5] = 1.0f;                 // row 0: azimuth 90
  two[kObs + 4] = -3.0f, two[kObs + 5] = 0.0f;  // row 1: azimuth 180
  const auto r = Obs(*by_ref, two);
  EXPECT_NEAR(r[4], 1.0, 1e-7);
  EXPECT_NEAR(r[kObs + 4], 3.0, 1e-6);
  EXPECT_NEAR(r[kObs + 5], 0.0, 1e-6);
}

TEST(PlanarRotationPlugin, BadParametersGiveOneLineNamingThem) {
  EXPECT_THAT(Refusal({{"angle_from", "0 2"}}), HasSubstr("parameter 'pairs' is required"));
  EXPECT_THAT(Refusal({{"pairs", "0 2 4"}, {"angle_from", "0 2"}}),
              HasSubstr("parameter 'pairs': expected a flat list of x, y index pairs (an even count, at least 2), got 3"));
  EXPECT_THAT(Refusal({{"pairs", ""}, {"angle_from", "0 2"}}), HasSubstr("got 0 indices"));
  EXPECT_THAT(Refusal({{"pairs", "0 2 2 5"}, {"angle_from", "0 2"}}), HasSubstr("parameter 'pairs': index 2 repeats"));
  EXPECT_THAT(Refusal({{"pairs", "0 12"}, {"angle_from", "0 2"}}),
              HasSubstr("parameter 'pairs': index 12 is out of range for dimension 10"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}}), HasSubstr("'angle_from' and 'angle_deg': give exactly one"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}, {"angle_from", "0 2"}, {"angle_deg", "90"}}),
              HasSubstr("give exactly one"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}, {"angle_from", "0"}}),
              HasSubstr("parameter 'angle_from': expected two indices [x, y], got 1"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}, {"angle_from", "4 4"}}), HasSubstr("parameter 'angle_from': index 4 repeats"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}, {"angle_from", "4 10"}}), HasSubstr("index 10 is out of range"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}, {"angle_deg", "ninety"}}),
              HasSubstr("parameter 'angle_deg': expected a number, got 'ninety'"));
  EXPECT_THAT(Refusal({{"pairs", "0 2"}, {"angle_deg", "1e400"}}), HasSubstr("parameter 'angle_deg'"));
  EXPECT_THAT(Refusal({{"pairs", "x 2"}, {"angle_deg", "90"}}), HasSubstr("parameter 'pairs': expected a list of integers"));
  const std::string one = Refusal({{"pairs", "0 2 4"}, {"angle_from", "0 2"}});
  EXPECT_EQ(one.find('\n'), std::string::npos) << one;
}

}  // namespace
}  // namespace symx
