// `symx compare A B` end to end: real results folders written by `symx run`
// (real TorchScript models, real plugins) compared through the real binary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "symx/common/csv.h"
#include "run_shell.h"
#include "temp_dir.h"
#include "test_models.h"

namespace symx {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
namespace fs = std::filesystem;

testing::ShellResult Symx(const std::string& args) {
  return testing::RunShell(std::string(SYMX_BINARY) + " " + args + " 2>&1");
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// exactly one line, ending in a line feed
bool OneLine(const std::string& text) {
  return !text.empty() && text.back() == '\n' && std::count(text.begin(), text.end(), '\n') == 1;
}

class CompareTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    // the same file names in both sets: random actor-critics, and the shipped trained models
    fs::create_directories(dir_ + "/random");
    fs::create_directories(dir_ + "/trained");
    for (int m = 0; m < 3; ++m) {
      const std::string name = "/a2c_seed00" + std::to_string(m) + ".pt";
      testing::SaveRandomMlpModel(dir_ + "/random" + name, 10 + m);
      fs::copy_file(SYMX_SOURCE_DIR "/models/exp1" + name, dir_ + "/trained" + name);
    }
  }

  void TearDown() override { fs::remove_all(dir_); }

  // a run of `models` (a folder under dir_) into dir_/out; returns the folder
  std::string Run(const std::string& out, const std::string& models, const std::string& env = "start: fixed",
                  int episodes = 6, int seed = 1, const std::string& set = "exp1") {
    const std::string config = testing::WriteText(
        dir_ + "/" + out + ".yaml",
        "env: {" + env + ", episodes: " + std::to_string(episodes) + ", seed: " + std::to_string(seed) + "}\n"
        "models: {" + set + ": " + models + "/*.pt}\n"
        "plugins:\n"
        "  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}\n"
        "policies:\n"
        "  base: {candidates: []}\n"
        "  reflection: {candidates: [reflect_y]}\n"
        "output: " + out + "\nfigures: false\n");
    const testing::ShellResult r = Symx("run --no-progress " + config);
    EXPECT_EQ(r.status, 0) << r.output;
    return dir_ + "/" + out;
  }

  // `symx compare --json`, parsed
  YAML::Node CompareJson(const std::string& a, const std::string& b, const std::string& extra = "") {
    const testing::ShellResult r = testing::RunShell(std::string(SYMX_BINARY) + " compare --json " + a + " " + b +
                                                     " " + extra + " 2>/dev/null");
    EXPECT_EQ(r.status, 0) << r.output;
    return YAML::Load(r.output);
  }

  // the comparison of `policy` in a --json answer
  static YAML::Node Row(const YAML::Node& json, const std::string& policy) {
    for (const YAML::Node& row : json["comparisons"]) {
      if (row["policy"].as<std::string>() == policy) return row;
    }
    ADD_FAILURE() << "no comparison for " << policy;
    return YAML::Node();
  }

  std::string dir_;
};

TEST_F(CompareTest, IdenticalRunsGiveZeroDifference) {
  const std::string a = Run("a", "trained"), b = Run("b", "trained");
  const YAML::Node json = CompareJson(a, b);
  ASSERT_EQ(json["comparisons"].size(), 2u);
  for (const char* policy : {"base", "reflection"}) {
    const YAML::Node row = Row(json, policy);
    EXPECT_EQ(row["paired_models"].as<int>(), 3);
    EXPECT_EQ(row["paired_episodes_per_model"].as<int>(), 6);
    for (const char* metric : {"success_percent", "return"}) {
      const YAML::Node m = row[metric];
      EXPECT_EQ(m["a_mean"].as<double>(), m["b_mean"].as<double>()) << policy << " " << metric;
      EXPECT_EQ(m["difference"]["mean"].as<double>(), 0.0) << policy << " " << metric;
      EXPECT_LE(m["difference"]["mean_ci"][0].as<double>(), 0.0);
      EXPECT_GE(m["difference"]["mean_ci"][1].as<double>(), 0.0);
      EXPECT_EQ(m["probability_of_improvement"].as<double>(), 0.5);
      EXPECT_TRUE(m["wilcoxon"]["p"].IsNull());  // every difference is zero
    }
  }
  // the table says the same
  const testing::ShellResult table = Symx("compare " + a + " " + b);
  ASSERT_EQ(table.status, 0) << table.output;
  EXPECT_THAT(table.output, AllOf(HasSubstr("B - A [CI]"), HasSubstr("P(B > A)"), HasSubstr("start fixed"),
                                  HasSubstr("+0.00 [+0.00, +0.00]")));
  // one JSON object, nothing else on stdout
  const testing::ShellResult raw = testing::RunShell(std::string(SYMX_BINARY) + " compare --json " + a + " " + b);
  EXPECT_EQ(raw.output.front(), '{');
  EXPECT_EQ(raw.output.substr(raw.output.size() - 2), "}\n");
}

TEST_F(CompareTest, BetterModelsShowAsAPositiveDifference) {
  const std::string a = Run("a", "random"), b = Run("b", "trained");
  const YAML::Node json = CompareJson(a, b, "--policy base");
  ASSERT_EQ(json["comparisons"].size(), 1u);
  const YAML::Node s = Row(json, "base")["success_percent"];
  EXPECT_GT(s["b_mean"].as<double>(), s["a_mean"].as<double>() + 40);
  EXPECT_GT(s["difference"]["mean"].as<double>(), 40);
  EXPECT_GT(s["difference"]["mean_ci"][0].as<double>(), 0);  // the interval excludes 0
  EXPECT_EQ(s["probability_of_improvement"].as<double>(), 1.0);  // every trained model beats every random one
  EXPECT_EQ(s["sign_test"]["positive"].as<int>(), 3);
  const YAML::Node r = Row(json, "base")["return"];
  EXPECT_GT(r["difference"]["mean"].as<double>(), 0);
  EXPECT_GT(r["difference"]["mean_ci"][0].as<double>(), 0);
  // B - A: the other way round, the sign flips
  const YAML::Node back = CompareJson(b, a, "--policy base");
  EXPECT_DOUBLE_EQ(Row(back, "base")["success_percent"]["difference"]["mean"].as<double>(),
                   -s["difference"]["mean"].as<double>());
  EXPECT_EQ(Row(back, "base")["success_percent"]["probability_of_improvement"].as<double>(), 0.0);
}

TEST_F(CompareTest, PairsTheEpisodesBothFoldersRan) {
  // 6 episodes against the first 3 of the same seed: those 3 are paired
  const std::string a = Run("a", "trained", "start: fixed", 6), b = Run("b", "trained", "start: fixed", 3);
  const YAML::Node json = CompareJson(a, b);
  const YAML::Node row = Row(json, "base");
  EXPECT_EQ(row["paired_episodes_per_model"].as<int>(), 3);
  EXPECT_EQ(row["success_percent"]["difference"]["mean"].as<double>(), 0.0);
  // episodes.csv is read by column name: columns reordered and one added give the same answer
  const auto rows = ParseCsv(Read(a + "/episodes.csv"));
  ASSERT_TRUE(rows);
  std::string shuffled;
  for (const auto& r : *rows) {
    std::vector<std::string> fields(r.rbegin(), r.rend());
    fields.push_back(&r == &rows->front() ? "task_metric" : "7");
    shuffled += CsvRow(fields) + "\n";
  }
  testing::WriteText(a + "/episodes.csv", shuffled);
  const YAML::Node again = CompareJson(a, b);
  EXPECT_EQ(YAML::Dump(again["comparisons"]), YAML::Dump(json["comparisons"]));
}

TEST_F(CompareTest, TwoModelSetsOfOneTaskArePaired) {
  const std::string a = Run("a", "random", "start: fixed", 6, 1, "random"),
                    b = Run("b", "trained", "start: fixed", 6, 1, "trained");
  const YAML::Node row = Row(CompareJson(a, b), "base");
  EXPECT_EQ(row["model_set"].as<std::string>(), "random|trained");
  EXPECT_EQ(row["paired_models"].as<int>(), 3);
}

// per model file: success % and mean return over its episodes in episodes.csv, for `policy`
std::map<std::string, std::pair<double, double>> Scores(const std::string& folder, const std::string& policy) {
  const auto rows = ParseCsv(Read(folder + "/episodes.csv"));
  EXPECT_TRUE(rows && !rows->empty());
  const std::vector<std::string>& header = rows->front();
  const auto col = [&](const char* name) { return std::find(header.begin(), header.end(), name) - header.begin(); };
  std::map<std::string, std::pair<double, double>> sums;
  std::map<std::string, int> n;
  for (std::size_t i = 1; i < rows->size(); ++i) {
    const auto& r = (*rows)[i];
    if (r[col("policy")] != policy) continue;
    auto& s = sums[r[col("model")]];
    s.first += 100 * std::stod(r[col("success")]);
    s.second += std::stod(r[col("return")]);
    ++n[r[col("model")]];
  }
  for (auto& [model, s] : sums) s = {s.first / n[model], s.second / n[model]};
  return sums;
}

TEST_F(CompareTest, NoCommonModelFileOnTheSameEpisodesIsComparedUnpaired) {
  // 4 random models under other names against the 3 trained ones, same env and seed
  fs::create_directories(dir_ + "/others");
  for (int m = 0; m < 4; ++m) testing::SaveRandomMlpModel(dir_ + "/others/r" + std::to_string(m) + ".pt", 30 + m);
  const std::string a = Run("a", "others"), b = Run("b", "trained");
  const YAML::Node json = CompareJson(a, b);
  EXPECT_EQ(json["pairing"].as<std::string>(), "unpaired");
  EXPECT_THAT(json["unpaired_because"].as<std::string>(),
              HasSubstr("no common model files (" + a + "/episodes.csv has r0.pt, r1.pt, r2.pt, r3.pt; " + b +
                        "/episodes.csv has a2c_seed000.pt"));
  EXPECT_THAT(json["statistics"]["difference"].as<std::string>(), HasSubstr("unpaired (by model, not by episode)"));
  ASSERT_EQ(json["comparisons"].size(), 2u);
  std::vector<double> holm_inputs;
  for (const char* policy : {"base", "reflection"}) {
    const YAML::Node row = Row(json, policy);
    EXPECT_EQ(row["models_a"].as<int>(), 4);
    EXPECT_EQ(row["models_b"].as<int>(), 3);
    EXPECT_EQ(row["paired_models"].as<int>(), 0);
    EXPECT_EQ(row["episodes_per_model"].as<int>(), 6);
    // the two samples of per-model scores, read back from episodes.csv here
    const auto sa = Scores(a, policy), sb = Scores(b, policy);
    ASSERT_EQ(sa.size(), 4u);
    ASSERT_EQ(sb.size(), 3u);
    for (const auto& [metric, second] : {std::pair<const char*, bool>{"success_percent", false}, {"return", true}}) {
      std::vector<double> xa, xb;
      for (const auto& [model, s] : sa) xa.push_back(second ? s.second : s.first);
      for (const auto& [model, s] : sb) xb.push_back(second ? s.second : s.first);
      double mean_a = 0, mean_b = 0, u = 0;
      for (double v : xa) mean_a += v / xa.size();
      for (double v : xb) mean_b += v / xb.size();
      for (double vb : xb) {
        for (double va : xa) u += vb > va ? 1 : vb == va ? 0.5 : 0;
      }
      const YAML::Node m = row[metric];
      EXPECT_NEAR(m["a_mean"].as<double>(), mean_a, 1e-6) << policy << " " << metric;
      EXPECT_NEAR(m["b_mean"].as<double>(), mean_b, 1e-6) << policy << " " << metric;
      EXPECT_NEAR(m["difference"]["mean"].as<double>(), mean_b - mean_a, 1e-6) << policy << " " << metric;
      EXPECT_LE(m["difference"]["mean_ci"][0].as<double>(), mean_b - mean_a + 1e-6);
      EXPECT_GE(m["difference"]["mean_ci"][1].as<double>(), mean_b - mean_a - 1e-6);
      EXPECT_EQ(m["mann_whitney"]["u"].as<double>(), u) << policy << " " << metric;
      EXPECT_NEAR(m["probability_of_improvement"].as<double>(), u / 12, 1e-9);
      EXPECT_LE(m["probability_of_improvement_ci"][0].as<double>(), u / 12 + 1e-9);
      EXPECT_GE(m["probability_of_improvement_ci"][1].as<double>(), u / 12 - 1e-9);
      EXPECT_GE(m["mann_whitney"]["p_holm"].as<double>(), m["mann_whitney"]["p"].as<double>());
      if (second) {
        // returns have no ties: exact p over the C(7, 3) = 35 ways to pick B's 3 of the 7 scores
        std::vector<double> pooled = xb;
        pooled.insert(pooled.end(), xa.begin(), xa.end());
        int at_least = 0;
        const double big = std::max(u, 12 - u);
        for (unsigned mask = 0; mask < 128; ++mask) {
          if (__builtin_popcount(mask) != 3) continue;
          double v = 0;
          for (int i = 0; i < 7; ++i) {
            for (int j = 0; j < 7; ++j) v += (mask >> i & 1) && !(mask >> j & 1) && pooled[i] > pooled[j];
          }
          at_least += v >= big;
        }
        EXPECT_EQ(m["mann_whitney"]["method"].as<std::string>(), "exact");
        EXPECT_NEAR(m["mann_whitney"]["p"].as<double>(), std::min(1.0, 2.0 * at_least / 35), 1e-9) << policy;
      }
    }
  }
  // trained beats random: every trained model's success above every random one's
  const YAML::Node base = Row(json, "base")["success_percent"];
  EXPECT_EQ(base["probability_of_improvement"].as<double>(), 1.0);
  EXPECT_GT(base["difference"]["mean_ci"][0].as<double>(), 0);
  // the table says it is unpaired and why
  const testing::ShellResult table = Symx("compare " + a + " " + b);
  ASSERT_EQ(table.status, 0) << table.output;
  EXPECT_THAT(table.output, AllOf(HasSubstr("UNPAIRED (by model, not by episode): no common model files ("),
                                  HasSubstr("resampling A's and B's models independently"),
                                  HasSubstr("Mann-Whitney p (Holm)"), HasSubstr("A models B models")));
  // the seed recorded in A's summary.json gives the same intervals again
  EXPECT_EQ(YAML::Dump(CompareJson(a, b)["comparisons"]), YAML::Dump(json["comparisons"]));
  // a paired comparison says it is paired
  EXPECT_EQ(CompareJson(b, b)["pairing"].as<std::string>(), "by model file and episode");
}

TEST_F(CompareTest, IncomparableFoldersGiveOneLine) {
  const std::string a = Run("a", "trained");
  struct Case {
    std::string folder, expected;
  };
  const std::string other_start = Run("start", "trained", "start: random_base");
  const std::string other_seed = Run("seed", "trained", "start: fixed", 6, 2);
  // other model files on another seed: neither paired nor unpaired
  fs::create_directories(dir_ + "/renamed");
  testing::SaveRandomMlpModel(dir_ + "/renamed/other.pt", 1);
  const std::string other_models = Run("models", "renamed", "start: fixed", 6, 2);
  for (const Case& c : {
           Case{other_start, "symx compare: not comparable: env.start is 'fixed' in " + a +
                                 "/config.resolved.yaml but 'random_base' in " + other_start +
                                 "/config.resolved.yaml\n"},
           Case{other_seed, "symx compare: not comparable: different episodes: exp1/a2c_seed000.pt/base has no "
                            "(seed, episode) in both " + a + "/episodes.csv and " + other_seed +
                                "/episodes.csv (env.seed '1' and '2')\n"},
           Case{other_models, "symx compare: not comparable: no common model files (" + a +
                                  "/episodes.csv has a2c_seed000.pt, a2c_seed001.pt, a2c_seed002.pt; " +
                                  other_models + "/episodes.csv has other.pt) and different episodes (env.seed '1' "
                                  "and '2', env.episodes '6' and '6'): an unpaired comparison needs the same seed "
                                  "and episodes\n"},
       }) {
    const testing::ShellResult r = Symx("compare " + a + " " + c.folder);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_EQ(r.output, c.expected);
  }
  // no common policy (a run of one policy against another's)
  const std::string only_base = dir_ + "/only_base", only_reflection = dir_ + "/only_reflection";
  ASSERT_EQ(Symx("run --no-progress --policy base -o " + only_base + " " + dir_ + "/a.yaml").status, 0);
  ASSERT_EQ(Symx("run --no-progress --policy reflection -o " + only_reflection + " " + dir_ + "/a.yaml").status, 0);
  const testing::ShellResult none = Symx("compare " + only_base + " " + only_reflection);
  EXPECT_EQ(none.status, 1);
  EXPECT_EQ(none.output, "symx compare: not comparable: no common policy (" + only_base + "/episodes.csv has base; " +
                             only_reflection + "/episodes.csv has reflection)\n");
  const testing::ShellResult missing = Symx("compare " + a + " " + only_base + " --policy reflection");
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(missing.output, "symx compare: --policy reflection: not in " + only_base + "/episodes.csv (have: base)\n");
}

TEST_F(CompareTest, BadFilesAreOneLineNamingTheFile) {
  const std::string a = Run("a", "trained");
  struct Case {
    std::string file, content, expected;  // content "" removes the file
  };
  const std::string summary = Read(a + "/summary.json"), episodes = Read(a + "/episodes.csv");
  std::string no_success = episodes;
  no_success.replace(no_success.find(",success,"), 9, ",succeeded,");
  std::string bad_return = episodes;
  const std::size_t line2 = bad_return.find('\n') + 1;
  {  // row 2's return (the 6th field) becomes nan; no field before it holds a comma
    std::size_t at = line2;
    for (int field = 0; field < 5; ++field) at = bad_return.find(',', at) + 1;
    bad_return.replace(at, bad_return.find(',', at) - at, "nan");
  }
  const std::string no_row = episodes.substr(0, episodes.rfind('\n', episodes.size() - 2) + 1);
  for (const Case& c : {
           Case{"summary.json", "", a + "/summary.json: no such file (expected a results folder of symx run)"},
           Case{"summary.json", summary.substr(0, summary.size() / 2), a + "/summary.json:"},
           Case{"summary.json", "[1, 2]\n", a + "/summary.json: expected a JSON object"},
           Case{"summary.json", "{\"baseline\": \"base\"}\n", a + "/summary.json: episodes_per_model: expected"},
           Case{"episodes.csv", "", a + "/episodes.csv: no such file"},
           Case{"episodes.csv", "model_set,\"model\n", a + "/episodes.csv: not valid CSV"},
           Case{"episodes.csv", no_success, a + "/episodes.csv: no column 'success' in the header"},
           Case{"episodes.csv", bad_return, a + "/episodes.csv: row 2: return: expected a finite number, got 'nan'"},
           Case{"episodes.csv", no_row, a + "/summary.json and " + a + "/episodes.csv disagree: exp1/a2c_seed002.pt/"
                                        "reflection has 5 episodes, episodes_per_model is 6"},
           Case{"config.resolved.yaml", "", a + "/config.resolved.yaml: no such file"},
           Case{"config.resolved.yaml", "models: {}\n", a + "/config.resolved.yaml: env: expected a map (missing)"},
       }) {
    const std::string path = a + "/" + c.file;
    const std::string original = Read(path);
    if (c.content.empty()) {
      fs::remove(path);
    } else {
      testing::WriteText(path, c.content);
    }
    for (const std::string& args : {a + " " + a, "--json " + a + " " + a}) {
      const testing::ShellResult r = Symx("compare " + args);
      EXPECT_EQ(r.status, 1) << c.expected;
      EXPECT_TRUE(OneLine(r.output)) << r.output;
      EXPECT_THAT(r.output, HasSubstr("symx compare: " + c.expected)) << c.file;
    }
    testing::WriteText(path, original);
  }
  EXPECT_EQ(Symx("compare " + a + " " + a).status, 0);  // every file put back
  const testing::ShellResult no_folder = Symx("compare " + a + " " + dir_ + "/nothing");
  EXPECT_EQ(no_folder.status, 1);
  EXPECT_EQ(no_folder.output,
            "symx compare: " + dir_ + "/nothing: no such folder (expected a results folder of symx run)\n");
}

TEST_F(CompareTest, UsageErrorsAreOneLineWithStatus2) {
  for (const std::string args : {"compare", "compare onlyone", "compare a b c", "compare a b --policy ''",
                                  "compare a b --policy base --policy base",
                                  "compare a b --bogus"}) {
    const testing::ShellResult r = Symx(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_TRUE(OneLine(r.output)) << r.output;
    EXPECT_THAT(r.output, MatchesRegex("symx: .*\\(see symx compare --help\\)\n")) << args;
  }
  const testing::ShellResult help = Symx("help compare");
  EXPECT_EQ(help.status, 0);
  EXPECT_THAT(help.output, AllOf(HasSubstr("results_a"), HasSubstr("--json"), HasSubstr("--policy")));
}

}  // namespace
}  // namespace symx
