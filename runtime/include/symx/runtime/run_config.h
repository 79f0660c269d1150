// The run config of `symx run` / `symx verify` / `symx plugins` (schema in
// docs/configs.md), read strictly into plain structs: an unknown or missing
// key, a wrong type, an undeclared plugin or an empty model list is a
// ConfigError naming the file, line and YAML path. Relative paths resolve
// against the config file's folder.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "symx/envs/widowx_reach.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/yaml_reader.h"

namespace symx {

struct EnvConfig {
  std::string task = "widowx_reach";
  WidowXReachOptions options;  // start mode and base range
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
};

// What the config is read for: `symx run` needs models, policies and an
// output folder; `symx verify` and `symx plugins` need only the plugins.
enum class ConfigUse { kRun, kPluginsOnly };

// Reads and checks a run config. Throws ConfigError.
RunConfig LoadRunConfig(const std::string& path, ConfigUse use = ConfigUse::kRun);

// The resolved config (absolute paths, expanded model lists) as YAML.
std::string ResolvedConfigYaml(const RunConfig& config);

}  // namespace symx
