// Contract 3: strict run configs; each bad input's message is asserted.
#include "symx/runtime/run_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "symx/common/paths.h"
#include "temp_dir.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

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
  - {name: rotate_base, preset: rotation}
policies:
  base: {candidates: []}
  combined: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average}
output: out
)";

TEST_F(RunConfigTest, ReadsAGoodConfigAndResolvesPaths) {
  const RunConfig c = LoadRunConfig(Write(kGood));
  const auto* widowx = dynamic_cast<const WidowXReachTask*>(c.env.task.get());
  ASSERT_NE(widowx, nullptr);
  EXPECT_EQ(widowx->options().start, StartMode::kRandomBase);
  EXPECT_EQ(widowx->options().base_low, -1.5);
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
  EXPECT_EQ(dynamic_cast<const WidowXReachTask&>(*again.env.task).options().base_high, 1.5);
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
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\nplugins: [{name: r, preset: reflection}]\n"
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
                    "plugins: [{name: r, preset: reflection}, {name: r, preset: rotation}]\n"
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
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\nplugins: [{name: 'r+s', preset: reflection}]\n"
                    "policies: {p: {candidates: []}}\noutput: o\n"),
              HasSubstr("invalid plugin name 'r+s'"));
}

TEST_F(RunConfigTest, PolicyOnAnUnknownModelSet) {
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: [], models: [b]}}\noutput: o\n"),
              HasSubstr("policies.base.models[0]: unknown model set 'b'"));
}

// the rest of a good config around one changed part
std::string With(const std::string& env, const std::string& tail = "output: o\n") {
  return "env: " + env + "\nmodels: {a: models/a.pt}\npolicies: {base: {candidates: []}}\n" + tail;
}

TEST_F(RunConfigTest, ThreadsAreBoundedLikeTheOption) {
  EXPECT_THAT(Error(With("{}", "output: o\nthreads: 100000\n")),
              HasSubstr("run.yaml:5: threads: expected 1 to 256 worker threads, got 100000"));
  EXPECT_THAT(Error(With("{}", "output: o\nthreads: 0\n")), HasSubstr("threads: expected 1 to 256 worker threads, got 0"));
  EXPECT_EQ(LoadRunConfig(Write(With("{}", "output: o\nthreads: 256\n"))).threads, 256);
}

TEST_F(RunConfigTest, StatisticsSettingsAreOptionalCheckedAndResolved) {
  const RunConfig defaults = LoadRunConfig(Write(With("{}")));
  EXPECT_EQ(defaults.statistics.resamples, 2000);
  EXPECT_EQ(defaults.statistics.seed, 0u);
  EXPECT_EQ(defaults.statistics.confidence, 0.95);
  const RunConfig c =
      LoadRunConfig(Write(With("{}", "output: o\nstatistics: {resamples: 500, seed: 3, confidence: 0.9}\n")));
  EXPECT_EQ(c.statistics.resamples, 500);
  EXPECT_EQ(c.statistics.seed, 3u);
  EXPECT_EQ(c.statistics.confidence, 0.9);
  EXPECT_THAT(ResolvedConfigYaml(c), HasSubstr("statistics:\n  resamples: 500\n  seed: 3\n  confidence: 0.9"));
  EXPECT_THAT(ResolvedConfigYaml(c), Not(HasSubstr("0.9000"))) << "written as given, not to 17 digits";
  EXPECT_THAT(Error(With("{}", "output: o\nstatistics: {resamples: 0}\n")),
              HasSubstr("run.yaml:5: statistics.resamples: expected 1 to 100000 bootstrap resamples, got 0"));
  EXPECT_THAT(Error(With("{}", "output: o\nstatistics: {confidence: 95}\n")),
              HasSubstr("statistics.confidence: expected a confidence level between 0 and 1 (e.g. 0.95)"));
  EXPECT_THAT(Error(With("{}", "output: o\nstatistics: {reps: 10}\n")), HasSubstr("statistics"));
}

TEST_F(RunConfigTest, WorkIsBoundedAndTheMessageNamesKeyAndMemory) {
  EXPECT_THAT(Error(With("{episodes: 2000000000, batch: 100}")),
              AllOf(HasSubstr("run.yaml:1: env.episodes: 2000000000 episodes per job would need about 558.8 GiB"),
                    HasSubstr("(limit 1000000 per job")));
  EXPECT_THAT(Error(With("{episodes: 500000, batch: 200000}")),
              AllOf(HasSubstr("env.batch: stepping 200000 episodes at once would need about 781.2 MiB per worker thread"),
                    HasSubstr("set env.batch to at most 100000")));
  // batch 0 (the default) means all episodes at once: the message names env.batch
  EXPECT_THAT(Error(With("{episodes: 500000}")),
              HasSubstr("env.batch: 0 steps all 500000 episodes at once, which would need about 1.9 GiB"));
  const RunConfig ok = LoadRunConfig(Write(With("{episodes: 1000000, batch: 100000}")));
  EXPECT_EQ(ok.env.episodes, 1000000);
}

TEST_F(RunConfigTest, OutputMustBeARealResultsFolder) {
  EXPECT_THAT(Error(With("{}", "output: ''\n")), HasSubstr("run.yaml:4: output: expected a results folder, got ''"));
  EXPECT_THAT(Error(With("{}", "output: .\n")), HasSubstr("output: '.' is the config's own folder"));
  EXPECT_THAT(Error(With("{}", "output: " + dir_ + "/\n")), HasSubstr("is the config's own folder"));
  EXPECT_THAT(Error(With("{}", "output: models/a.pt\n")), HasSubstr("output: 'models/a.pt' exists and is not a folder"));
  EXPECT_EQ(LoadRunConfig(Write(With("{}", "output: models\n"))).output, dir_ + "/models");
}

TEST_F(RunConfigTest, ASecondDocumentIsRefused) {
  EXPECT_THAT(Error(With("{}") + "---\nenv: {episodes: 5}\n"),
              HasSubstr("run.yaml:5: a second YAML document (after '---'): a config is one document"));
  EXPECT_THAT(Error(With("{}") + "---\n"), HasSubstr("a second YAML document"));
  EXPECT_EQ(LoadRunConfig(Write("---\n" + With("{episodes: 3}"))).env.episodes, 3);  // one document, marked
}

TEST_F(RunConfigTest, LargeFilesAreRefusedBeforeParsing) {
  // 17 MiB of comment: refused by its size
  {
    std::ofstream out(dir_ + "/run.yaml");
    out << With("{}");
    const std::string line(1023, '#');
    for (int i = 0; i < 17 * 1024; ++i) out << line << "\n";
  }
  try {
    LoadRunConfig(dir_ + "/run.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("run.yaml: config file is 178258"), HasSubstr(" bytes, larger than 16 MiB")));
  }
  // an endless device is read only up to the bound
  const auto start = std::chrono::steady_clock::now();
  try {
    LoadRunConfig("/dev/zero");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/zero: config is larger than 16 MiB"));
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  // a folder, and a FIFO with no writer (must not hang)
  try {
    LoadRunConfig(dir_);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir_ + ": is a folder, not a config file"));
  }
  ASSERT_EQ(::mkfifo((dir_ + "/fifo.yaml").c_str(), 0600), 0);
  try {
    LoadRunConfig(dir_ + "/fifo.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fifo.yaml: (top level): expected a map"));
  }
}

TEST_F(RunConfigTest, DeepNestingSaysSoWithoutCrashing) {
  // flow lists, flow maps and block lists; deep enough for yaml-cpp's own guard and far beyond
  for (int depth : {65, 600, 100000}) {
    const std::string flow = "env: " + std::string(depth, '[') + std::string(depth, ']') + "\n";
    EXPECT_THAT(Error(flow), HasSubstr("run.yaml:1: nesting too deep (limit 64 levels)")) << depth;
    std::string maps = "env: ";
    for (int i = 0; i < depth; ++i) maps += "{a: ";
    maps += "1" + std::string(depth, '}') + "\n";
    EXPECT_THAT(Error(maps), HasSubstr("nesting too deep (limit 64 levels)")) << depth;
  }
  std::string block = "env:\n";
  for (int i = 0; i < 700; ++i) block += std::string(2 * i + 2, ' ') + "- \n";
  EXPECT_THAT(Error(block), HasSubstr("nesting too deep (limit 64 levels)"));
  // 64 levels are fine for the reader (the key is then wrong, not the file)
  EXPECT_THAT(Error("env: {task: " + std::string(62, '[') + std::string(62, ']') + "}\n"),
              HasSubstr("env.task: expected a string, got a list"));
}

TEST_F(RunConfigTest, AliasesCannotMultiplyTheWork) {
  // each level doubles: 2^25 nodes once expanded
  std::string text = "x0: &x0 [a, a]\n";
  for (int i = 1; i <= 25; ++i) {
    text += "x" + std::to_string(i) + ": &x" + std::to_string(i) + " [*x" + std::to_string(i - 1) + ", *x" +
            std::to_string(i - 1) + "]\n";
  }
  EXPECT_THAT(Error(text), HasSubstr("too many YAML nodes (limit 1000000"));
  // an alias counts as deep as what it stands for
  const std::string deep = "a: &a [[[[[[[[[[1]]]]]]]]]]\n";
  EXPECT_THAT(Error(deep + "c: " + std::string(55, '[') + "*a" + std::string(55, ']') + "\n"),
              HasSubstr("nesting too deep"));
}

TEST_F(RunConfigTest, AKeyMustBeAScalar) {
  EXPECT_THAT(Error("[a]: 1\n"), HasSubstr("run.yaml:1: (top level): a key must be a scalar (a name), got a list"));
  EXPECT_THAT(Error("env: {{a: 1}: 2}\n"), HasSubstr("env: a key must be a scalar (a name), got a map"));
  EXPECT_THAT(Error(With("{}", "output: o\npolicies2: {p: {candidates: []}}\n")), HasSubstr("unknown key 'policies2'"));
  EXPECT_THAT(Error("env: {}\nmodels: {[a]: models/a.pt}\n"), HasSubstr("models: a key must be a scalar"));
  EXPECT_THAT(Error("env: {}\nmodels: {a: models/a.pt}\nplugins: [{name: r, library: reflection, params: {[x]: 1}}]\n"),
              HasSubstr("plugins[0].params: a key must be a scalar"));
}

TEST_F(RunConfigTest, JobFileNamesThatCannotExistFailWhenTheConfigIsRead) {
  const std::string policy(120, 'p');
  const std::string set(100, 's');
  EXPECT_THAT(Error("env: {}\nmodels: {" + set + ": models/a.pt}\npolicies: {" + policy +
                    ": {candidates: []}}\noutput: o\n"),
              AllOf(HasSubstr("run.yaml:3: policies." + policy + ": job file name '" + set + "__a__" + policy +
                              ".csv' is 229 bytes; at most 215 fit in a file name (NAME_MAX 255"),
                    HasSubstr("shorten the model set, model file or policy name")));
  // just under the bound is fine
  LoadRunConfig(Write("env: {}\nmodels: {" + set + ": models/a.pt}\npolicies: {" + std::string(106, 'p') +
                      ": {candidates: []}}\noutput: o\n"));
}

TEST_F(RunConfigTest, GlobCharactersInFileNames) {
  testing::WriteText(dir_ + "/models/model[1].pt", "x");
  testing::WriteText(dir_ + "/models/model1.pt", "x");
  testing::WriteText(dir_ + "/models/we*rd?.pt", "x");
  // a pattern that names a file exactly is that file, not a glob
  const RunConfig exact = LoadRunConfig(
      Write("env: {}\nmodels: {a: 'models/model[1].pt'}\npolicies: {base: {candidates: []}}\noutput: o\n"));
  EXPECT_EQ(exact.model_sets[0].files, std::vector<std::string>{dir_ + "/models/model[1].pt"});
  // found through a glob, written out resolved, read back: the same files
  const RunConfig c = LoadRunConfig(Write("env: {}\nmodels: {a: 'models/*.pt'}\npolicies: {base: {candidates: []}}\noutput: o\n"));
  ASSERT_EQ(c.model_sets[0].files.size(), 5u);
  testing::WriteText(dir_ + "/resolved.yaml", ResolvedConfigYaml(c));
  const RunConfig again = LoadRunConfig(dir_ + "/resolved.yaml");
  EXPECT_EQ(again.model_sets[0].files, c.model_sets[0].files);
  EXPECT_EQ(GlobEscape("/m/we*rd?[1]\\.pt"), "/m/we\\*rd\\?\\[1\\]\\\\.pt");
}

// One description per field (runtime/src/run_schema.h) drives the reader,
// the resolved config, the fingerprint and this table.
TEST(RunSchema, DocsHoldTheTableItPrints) {
  const std::string table = RunSchemaTables();
  EXPECT_THAT(table, HasSubstr("| `env.episodes` | `100` | at least 1 episode (at most 1000000 per job) |"));
  EXPECT_THAT(table, HasSubstr("| `statistics.confidence` | `0.95` | a confidence level between 0 and 1"));
  std::ifstream in(std::string(SYMX_SOURCE_DIR) + "/docs/configs.md");
  std::stringstream docs;
  docs << in.rdbuf();
  EXPECT_THAT(docs.str(), HasSubstr(table));
}

}  // namespace
}  // namespace symx
