// Contract 3: strict run configs; each bad input's message is asserted.
#include "symx/runtime/run_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

class RunConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    std::filesystem::create_directories(dir_ + "/models");
    testing::WriteText(dir_ + "/models/a.pt", "x");
    testing::WriteText(dir_ + "/models/b.pt", "x");
  }
  std::string Write(const std::string& text) { return testing::WriteText(dir_ + "/run.yaml", text); }
  std::string Error(const std::string& text) {
    try {
      LoadRunConfig(Write(text));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  std::string dir_;
};

constexpr const char* kGood = R"(
env: {start: random_base, base_range: [-1.5, 1.5], episodes: 10, seed: 4}
models:
  exp1: models/*.pt
plugins:
  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}
  - {name: rotate_base, library: rotation}
policies:
  base: {candidates: []}
  combined: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average}
output: out
)";

TEST_F(RunConfigTest, ReadsAGoodConfigAndResolvesPaths) {
  const RunConfig c = LoadRunConfig(Write(kGood));
  EXPECT_EQ(c.env.options.start, StartMode::kRandomBase);
  EXPECT_EQ(c.env.options.base_low, -1.5);
  EXPECT_EQ(c.env.episodes, 10);
  EXPECT_EQ(c.env.seed, 4u);
  ASSERT_EQ(c.model_sets.size(), 1u);
  EXPECT_EQ(c.model_sets[0].files, (std::vector<std::string>{dir_ + "/models/a.pt", dir_ + "/models/b.pt"}));
  ASSERT_EQ(c.plugins.size(), 2u);
  EXPECT_EQ(c.plugins[0].params[0], (std::pair<std::string, std::string>{"obs_negate", "1 4 7 9"}));
  ASSERT_EQ(c.policies.size(), 2u);
  EXPECT_EQ(c.policies[1].candidates,
            (std::vector<std::vector<std::string>>{{"reflect_y"}, {"rotate_base"}, {"rotate_base", "reflect_y"}}));
  EXPECT_EQ(c.policies[1].mode, ChooseMode::kAverage);
  EXPECT_EQ(c.baseline, "base");
  EXPECT_EQ(c.output, dir_ + "/out");
  // the resolved config reads back to the same thing
  const std::string resolved = ResolvedConfigYaml(c);
  EXPECT_THAT(resolved, HasSubstr(dir_ + "/models/a.pt"));
  testing::WriteText(dir_ + "/resolved.yaml", resolved);
  const RunConfig again = LoadRunConfig(dir_ + "/resolved.yaml");
  EXPECT_EQ(again.policies[1].candidates, c.policies[1].candidates);
  EXPECT_EQ(again.model_sets[0].files, c.model_sets[0].files);
  EXPECT_EQ(again.env.options.base_high, 1.5);
}

TEST_F(RunConfigTest, MissingFile) {
  try {
    LoadRunConfig(dir_ + "/nope.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nope.yaml: cannot open file"));
  }
}

TEST_F(RunConfigTest, SyntaxErrorNamesTheLine) {
  EXPECT_THAT(Error("env: {episodes: 3}\nmodels: [a\npolicies: {}\n"),
              AllOf(HasSubstr("run.yaml:"), HasSubstr("YAML syntax error")));
  EXPECT_THAT(Error("env:\n  episodes: 3\n   seed: 1\n"), HasSubstr("run.yaml:3: YAML syntax error"));
}

TEST_F(RunConfigTest, UnknownKeyListsTheAcceptedOnes) {
  EXPECT_THAT(Error("env: {episodes: 3, sed: 1}\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: []}}\noutput: o\n"),
              AllOf(HasSubstr("run.yaml:1: env: unknown key 'sed'"), HasSubstr("accepted: task, start, base_range")));
}

TEST_F(RunConfigTest, WrongType) {
  EXPECT_THAT(Error("env: {episodes: many}\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: []}}\noutput: o\n"),
              HasSubstr("env.episodes: expected an integer, got 'many'"));
  EXPECT_THAT(Error("env: {start: fix}\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: []}}\noutput: o\n"),
              HasSubstr("env.start: expected 'fixed' or 'random_base', got 'fix'"));
}

TEST_F(RunConfigTest, MissingRequiredKey) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: []}}\n"),
              AllOf(HasSubstr("missing required key 'output'"), HasSubstr("accepted: env, models")));
}

TEST_F(RunConfigTest, PolicyNamingAnUndeclaredPlugin) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\nplugins: [{name: r, library: reflection}]\n"
                    "policies: {p: {candidates: [r, [r, rotate]]}}\noutput: o\n"),
              AllOf(HasSubstr("policies.p.candidates[1][1]"), HasSubstr("undeclared plugin 'rotate' (declared: r)")));
}

TEST_F(RunConfigTest, EmptyModelList) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: nothing/*.pt}\npolicies: {base: {candidates: []}}\noutput: o\n"),
              AllOf(HasSubstr("models.a"), HasSubstr("no model file matches 'nothing/*.pt'"),
                    HasSubstr(dir_ + "/nothing/*.pt")));
  EXPECT_THAT(Error("env: {}\nmodels: {a: []}\npolicies: {base: {candidates: []}}\noutput: o\n"),
              HasSubstr("model set 'a' lists no files"));
}

TEST_F(RunConfigTest, RelativePathThatDoesNotExist) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\nplugin_path: [../no_plugins]\n"
                    "policies: {base: {candidates: []}}\noutput: o\n"),
              AllOf(HasSubstr("plugin_path"), HasSubstr("plugin folder '../no_plugins' does not exist")));
}

TEST_F(RunConfigTest, TwoPluginsUnderOneName) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\n"
                    "plugins: [{name: r, library: reflection}, {name: r, library: rotation}]\n"
                    "policies: {base: {candidates: []}}\noutput: o\n"),
              AllOf(HasSubstr("plugins[1].name"), HasSubstr("two plugins are declared under the name 'r'")));
}

TEST_F(RunConfigTest, ARepeatedKeyIsAnError) {
  // yaml-cpp keeps one of two equal keys silently; two policies under one name would share job files
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\npolicies:\n  p: {candidates: []}\n  p: {candidates: []}\noutput: o\n"),
              HasSubstr("run.yaml:5: policies: key 'p' appears twice"));
  EXPECT_THAT(Error("env: {episodes: 3, episodes: 4}\nmodels: {a: models/a.pt}\npolicies: {b: {candidates: []}}\noutput: o\n"),
              HasSubstr("env: key 'episodes' appears twice"));
}

TEST_F(RunConfigTest, NamesMustBeSafeInFileNames) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\npolicies: {my__policy: {candidates: []}}\noutput: o\n"),
              HasSubstr("invalid policy name 'my__policy'"));
  EXPECT_THAT(Error("env: {}\nmodels: {a/b: models/a.pt}\npolicies: {p: {candidates: []}}\noutput: o\n"),
              HasSubstr("invalid model set name 'a/b'"));
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\nplugins: [{name: 'r+s', library: reflection}]\n"
                    "policies: {p: {candidates: []}}\noutput: o\n"),
              HasSubstr("invalid plugin name 'r+s'"));
}

TEST_F(RunConfigTest, PolicyOnAnUnknownModelSet) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: [], models: [b]}}\noutput: o\n"),
              HasSubstr("policies.base.models[0]: unknown model set 'b'"));
}

}  // namespace
}  // namespace symx
