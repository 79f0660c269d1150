#include "results_folder.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "symx/common/csv.h"
#include "symx/common/text_util.h"

namespace symx {
namespace {

namespace fs = std::filesystem;

using Groups = std::map<std::pair<std::string, std::string>, std::set<std::string>>;  // (set, policy) -> models

std::string ReadWhole(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ResultsError(path + ": " + (fs::exists(path, ec) ? "not a regular file" : "no such file") +
                       " (expected a results folder of symx run)");
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw ResultsError(path + ": cannot read file");
  return text.str();
}

bool ParseNumber(const std::string& text, double* value) {
  const std::optional<double> parsed = ParseDouble(text);
  if (!parsed || !std::isfinite(*parsed)) return false;
  *value = *parsed;
  return true;
}

bool ParseInteger(const std::string& text, unsigned long long low, unsigned long long high,
                  unsigned long long* value) {
  if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    *value = std::stoull(text);
  } catch (const std::exception&) {
    return false;
  }
  return *value >= low && *value <= high;
}

// A JSON/YAML node of the expected kind, or one line naming the file and key.
YAML::Node Field(const YAML::Node& map, const std::string& key, const std::string& file, const std::string& where,
                 YAML::NodeType::value type, const char* expected) {
  const YAML::Node node = map.IsMap() ? map[key] : YAML::Node();
  if (!node.IsDefined() || node.Type() != type) {
    throw ResultsError(file + ": " + where + key + ": expected " + expected +
                       (node.IsDefined() ? "" : " (missing)"));
  }
  return node;
}

std::string Scalar(const YAML::Node& map, const std::string& key, const std::string& file,
                   const std::string& where = "") {
  return Field(map, key, file, where, YAML::NodeType::Scalar, "a string or number").Scalar();
}

YAML::Node LoadYaml(const std::string& file, const char* kind) {
  const std::string text = ReadWhole(file);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ResultsError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid " + kind + " (" +
                       OneLine(e.msg) + ")");
  }
}

// summary.json: what the run recorded; its groups, to check episodes.csv against
void ReadSummary(ResultsFolder* r, Groups* groups) {
  const std::string& f = r->summary_file;
  const YAML::Node root = LoadYaml(f, "JSON");
  if (!root.IsMap()) throw ResultsError(f + ": expected a JSON object");
  r->baseline = Scalar(root, "baseline", f);
  unsigned long long value = 0;
  if (!ParseInteger(Scalar(root, "episodes_per_model", f), 1, 1ull << 31, &value)) {
    throw ResultsError(f + ": episodes_per_model: expected a positive integer");
  }
  r->episodes_per_model = static_cast<int>(value);
  const YAML::Node st = Field(root, "statistics", f, "", YAML::NodeType::Map, "an object");
  double confidence = 0;
  if (!ParseInteger(Scalar(st, "resamples", f, "statistics."), 1, 1ull << 31, &value)) {
    throw ResultsError(f + ": statistics.resamples: expected a positive integer");
  }
  r->statistics.resamples = static_cast<int>(value);
  if (!ParseInteger(Scalar(st, "seed", f, "statistics."), 0, ~0ull, &value)) {
    throw ResultsError(f + ": statistics.seed: expected an integer 0..18446744073709551615");
  }
  r->statistics.seed = value;
  if (!ParseNumber(Scalar(st, "confidence", f, "statistics."), &confidence) || !(confidence > 0 && confidence < 1)) {
    throw ResultsError(f + ": statistics.confidence: expected a number in (0, 1)");
  }
  r->statistics.confidence = confidence;
  const YAML::Node list = Field(root, "groups", f, "", YAML::NodeType::Sequence, "a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "groups[" + std::to_string(i) + "].";
    if (!list[i].IsMap()) throw ResultsError(f + ": groups[" + std::to_string(i) + "]: expected an object");
    auto& models = (*groups)[{Scalar(list[i], "model_set", f, where), Scalar(list[i], "policy", f, where)}];
    const YAML::Node files = Field(list[i], "model_files", f, where, YAML::NodeType::Sequence, "a list");
    for (const YAML::Node& file : files) {
      if (!file.IsScalar()) throw ResultsError(f + ": " + where + "model_files: expected a list of strings");
      models.insert(fs::path(file.Scalar()).filename().string());
    }
  }
}

// episodes.csv, by column name (other columns may come and go)
void ReadEpisodes(ResultsFolder* r) {
  const std::string& f = r->episodes_file;
  const auto rows = ParseCsv(ReadWhole(f));
  if (!rows) throw ResultsError(f + ": not valid CSV (an unterminated quote or text after a closing quote)");
  if (rows->empty()) throw ResultsError(f + ": empty (expected a header and one row per episode)");
  const std::vector<std::string>& header = rows->front();
  const std::vector<std::string> needed = {"model_set", "model", "policy", "episode", "seed", "return", "success"};
  std::vector<std::size_t> at;
  for (const std::string& name : needed) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw ResultsError(f + ": no column '" + name + "' in the header (expected " + JoinNames(needed) + ")");
    }
    at.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  for (std::size_t i = 1; i < rows->size(); ++i) {
    const std::vector<std::string>& row = (*rows)[i];
    const std::string where = f + ": row " + std::to_string(i + 1) + ": ";
    if (row.size() != header.size()) {
      throw ResultsError(where + "expected " + std::to_string(header.size()) + " fields, got " +
                         std::to_string(row.size()));
    }
    const std::string &set = row[at[0]], &model = row[at[1]], &policy = row[at[2]];
    if (set.empty() || model.empty() || policy.empty()) throw ResultsError(where + "empty model_set, model or policy");
    unsigned long long episode = 0, seed = 0;
    double ret = 0;
    if (!ParseInteger(row[at[3]], 0, 1ull << 31, &episode)) {
      throw ResultsError(where + "episode: expected an integer >= 0, got '" + row[at[3]] + "'");
    }
    if (!ParseInteger(row[at[4]], 0, ~0ull, &seed)) {
      throw ResultsError(where + "seed: expected an integer 0..18446744073709551615, got '" + row[at[4]] + "'");
    }
    if (!ParseNumber(row[at[5]], &ret)) {
      throw ResultsError(where + "return: expected a finite number, got '" + row[at[5]] + "'");
    }
    if (row[at[6]] != "0" && row[at[6]] != "1") {
      throw ResultsError(where + "success: expected 0 or 1, got '" + row[at[6]] + "'");
    }
    if (std::find(r->model_sets.begin(), r->model_sets.end(), set) == r->model_sets.end()) r->model_sets.push_back(set);
    if (std::find(r->policies.begin(), r->policies.end(), policy) == r->policies.end()) r->policies.push_back(policy);
    const std::string name = fs::path(model).filename().string();
    JobEpisodes& job = r->jobs[set][policy][name];
    const auto key = std::make_pair(static_cast<uint64_t>(seed), static_cast<int>(episode));
    if (!job.emplace(key, EpisodeOutcome{ret, row[at[6]] == "1"}).second) {
      throw ResultsError(where + set + "/" + name + "/" + policy + ": episode " + row[at[3]] + " (seed " + row[at[4]] +
                         ") appears twice");
    }
  }
  if (r->jobs.empty()) throw ResultsError(f + ": no episodes (only a header)");
}

void CheckAgree(const ResultsFolder& r, const Groups& groups) {
  const std::string both = r.summary_file + " and " + r.episodes_file + " disagree: ";
  for (const auto& [key, models] : groups) {
    const auto set = r.jobs.find(key.first);
    const bool has = set != r.jobs.end() && set->second.count(key.second) > 0;
    std::set<std::string> listed;
    if (has) {
      for (const auto& [name, episodes] : set->second.at(key.second)) listed.insert(name);
    }
    if (listed != models) {
      throw ResultsError(both + key.first + "/" + key.second + " has " + std::to_string(models.size()) +
                         " models in the summary, " + std::to_string(listed.size()) + " in the episodes");
    }
  }
  for (const auto& [set, policies] : r.jobs) {
    for (const auto& [policy, models] : policies) {
      if (!groups.count({set, policy})) throw ResultsError(both + set + "/" + policy + " is not in the summary");
      for (const auto& [name, episodes] : models) {
        if (static_cast<int>(episodes.size()) != r.episodes_per_model) {
          throw ResultsError(both + set + "/" + name + "/" + policy + " has " + std::to_string(episodes.size()) +
                             " episodes, episodes_per_model is " + std::to_string(r.episodes_per_model));
        }
      }
    }
  }
}

void ReadEnv(ResultsFolder* r) {
  const std::string& f = r->config_file;
  const YAML::Node root = LoadYaml(f, "YAML");
  const YAML::Node env = Field(root, "env", f, "", YAML::NodeType::Map, "a map");
  for (const auto& entry : env) {
    YAML::Emitter out;
    out << YAML::Flow << entry.second;
    r->env[entry.first.Scalar()] = out.c_str();
  }
}

}  // namespace

ResultsFolder ReadResultsFolder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ResultsError(dir + ": " + (fs::exists(dir, ec) ? "not a folder" : "no such folder") +
                       " (expected a results folder of symx run)");
  }
  ResultsFolder r;
  r.dir = dir;
  const fs::path base(dir);
  r.summary_file = (base / "summary.json").string();
  r.episodes_file = (base / "episodes.csv").string();
  r.config_file = (base / "config.resolved.yaml").string();
  Groups groups;
  ReadSummary(&r, &groups);
  ReadEpisodes(&r);
  CheckAgree(r, groups);
  ReadEnv(&r);
  return r;
}

}  // namespace symx
