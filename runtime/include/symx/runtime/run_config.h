// The run config of `symx run` / `symx verify` / `symx plugins` (schema in
// docs/configs.md), read strictly into plain structs: an unknown or missing
// key, a wrong type, an undeclared plugin or an empty model list is a
// ConfigError naming the file, line and YAML path. Relative paths resolve
// against the config file's folder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "symx/envs/task.h"
#include "symx/envs/widowx_task.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/statistics.h"
#include "symx/common/yaml_reader.h"

namespace symx {

struct EnvConfig {
  // the configured task (`task:` and its own keys); widowx_reach, fixed start, by default
  std::shared_ptr<const Task> task = std::make_shared<const WidowXReachTask>();
  int episodes = 100;          // per model and policy
  uint64_t seed = 0;           // episode k of every job uses stream (seed, k): paired comparisons
  int batch = 0;               // episodes stepped in lockstep; 0 = all of them
};

struct ModelSetConfig {
  std::string name;                // e.g. "exp1"
  std::vector<std::string> files;  // resolved, sorted
};

struct PluginConfig {
  std::string name;     // the name policies use
  std::string library;  // bare library name or path
  std::vector<std::pair<std::string, std::string>> params;  // values as text, lists space-joined
  bool isolate = false; // run each instance in a child process (docs/isolation.md)
  std::string where;    // "file:line: plugins[i]" for error messages
};

struct PolicyConfig {
  std::string name;
  std::vector<std::vector<std::string>> candidates;  // each a chain of plugin names
  ChooseMode mode = ChooseMode::kValue;
  std::vector<std::string> model_sets;  // which sets run this policy (all if empty in YAML)
};

struct RunConfig {
  std::string file;        // the config file as given
  std::string dir;         // its folder (absolute)
  EnvConfig env;
  std::vector<ModelSetConfig> model_sets;
  std::vector<std::string> plugin_path;  // extra plugin folders (absolute)
  std::vector<PluginConfig> plugins;
  std::vector<PolicyConfig> policies;
  std::string baseline;    // policy the summary compares against
  std::string output;      // results folder (absolute)
  int threads = 2;
  bool figures = true;     // draw PNG figures after the run (needs python3-matplotlib)
  std::string numerics = "exact";  // the native engine's tanh: "exact" (LibTorch's) or "fast" (model.h)
  stats::BootstrapOptions statistics;  // the summary's intervals; not in any job fingerprint
};

// What the config is read for: `symx run` needs models, policies and an
// output folder; `symx verify` and `symx plugins` need only the plugins.
enum class ConfigUse { kRun, kPluginsOnly };

// Bounds on the work a config asks for (docs/configs.md): a larger value is a
// ConfigError naming the key and the memory it would need.
constexpr int kMaxThreads = 256;        // `threads:` and -j
constexpr int kMaxEpisodes = 1000000;   // env.episodes, per job
constexpr int kMaxBatch = 100000;       // episodes stepped at once (env.batch, or all if 0)
constexpr int kMaxResamples = 100000;   // statistics.resamples (each profile keeps 101 per resample)
constexpr std::size_t kTempSuffixRoom = 40;  // of NAME_MAX, kept for ".tmp.<pid>.<thread>.<n>"

// Reads and checks a run config. Throws ConfigError.
RunConfig LoadRunConfig(const std::string& path, ConfigUse use = ConfigUse::kRun);

// The same checks on a parsed document: `file` names it in messages, relative
// paths resolve against `dir` (absolute). LoadRunConfig is Load + this.
RunConfig ReadRunConfig(const YamlDocument& doc, const std::string& file, const std::string& dir,
                        ConfigUse use = ConfigUse::kRun);

// Why `resolved` (given as `given`) cannot be a results folder, or "" if it
// can: empty, the config's own folder, or an existing file.
std::string OutputFolderProblem(const std::string& given, const std::string& resolved,
                                const std::string& config_dir);

// The resolved config (absolute paths, expanded model lists) as YAML.
std::string ResolvedConfigYaml(const RunConfig& config);

// The Markdown table of the run config's scalar keys (`env.episodes`,
// `threads`, `statistics.seed`, ...): key, default, accepted values, meaning.
// docs/configs.md holds it (a test checks).
std::string RunSchemaTables();

}  // namespace symx
