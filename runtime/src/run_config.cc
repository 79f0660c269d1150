#include "symx/runtime/run_config.h"

#include <limits.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <set>

#include "run_schema.h"
#include "symx/common/paths.h"
#include "symx/runtime/task_config.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

// measured with `symx run` (max RSS against episodes and batch): an episode's
// results with their CSV text, and one slot of a batch (simulation, policy
// buffers, model activations)
constexpr double kBytesPerEpisode = 300;
constexpr double kBytesPerBatchSlot = 4096;

// "1.2 GiB"
std::string Bytes(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024 && u < 4) {
    bytes /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), u ? "%.1f %s" : "%.0f %s", bytes, units[u]);
  return buf;
}

// a plugin parameter value: a scalar's text or a list's items joined by spaces
std::string ParamText(const YamlValue& v) {
  if (v.IsScalar()) return v.As<std::string>();
  if (v.IsSequence()) {
    std::string out;
    for (const YamlValue& item : v.Items()) {
      if (!item.IsScalar()) item.Fail("expected a scalar (plugin parameters are scalars or lists of scalars)");
      out += (out.empty() ? "" : " ") + item.As<std::string>();
    }
    return out;
  }
  v.Fail("expected a scalar or a list of scalars");
}

// Names become parts of file names (<set>__<model>__<policy>.csv) and of
// labels ("a+b", "label:steps|..."), so they are kept to a safe alphabet.
std::string SafeName(const YamlValue& where, const std::string& name, const char* what) {
  bool ok = !name.empty() && name.find("__") == std::string::npos;
  for (char c : name) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  if (!ok) {
    where.Fail(std::string("invalid ") + what + " name '" + name +
               "': use letters, digits, '_', '-' and '.', without '__'");
  }
  return name;
}

EnvConfig ReadEnv(const YamlValue& value) {
  const auto visit = [](auto& a, EnvConfig& e) { VisitEnvFields(a, e); };
  YamlMap m(value, TaskSectionKeys(value, SchemaKeysOf<EnvConfig>(visit)));
  EnvConfig env;
  env.task = ReadTaskSection(m);
  SchemaReader reader(m);
  VisitEnvFields(reader, env);
  if (env.episodes > kMaxEpisodes) {
    m.Child("episodes").Fail(std::to_string(env.episodes) + " episodes per job would need about " +
                             Bytes(static_cast<double>(env.episodes) * kBytesPerEpisode) +
                             " to hold their results (limit " + std::to_string(kMaxEpisodes) +
                             " per job; spread the episodes over several runs or seeds)");
  }
  const int at_once = env.batch > 0 ? std::min(env.batch, env.episodes) : env.episodes;
  if (at_once > kMaxBatch) {
    const std::string need = Bytes(static_cast<double>(at_once) * kBytesPerBatchSlot);
    const std::string fix = " (limit " + std::to_string(kMaxBatch) + " at once; set env.batch to at most " +
                            std::to_string(kMaxBatch) + ")";
    if (env.batch > 0) {
      m.Child("batch").Fail("stepping " + std::to_string(at_once) + " episodes at once would need about " +
                            need + " per worker thread" + fix);
    }
    // batch 0 (the default) steps all episodes at once: the key to set is env.batch
    const std::optional<YamlValue> batch = m.Find("batch");
    const YamlValue& where = batch ? *batch : m.value();
    YamlValue(where.node(), std::make_shared<std::string>(where.file()), "env.batch")
        .Fail("0 steps all " + std::to_string(at_once) + " episodes at once, which would need about " + need +
              " per worker thread" + fix);
  }
  return env;
}

std::vector<ModelSetConfig> ReadModels(const YamlValue& value, const std::string& dir) {
  std::vector<ModelSetConfig> sets;
  if (!value.IsMap()) value.Fail("expected a map of model set name -> file, glob or list of them");
  for (const auto& [name, patterns] : value.Entries()) {
    ModelSetConfig set{SafeName(patterns, name, "model set"), {}};
    for (const std::string& pattern : patterns.AsList<std::string>()) {
      std::vector<std::string> files = ExpandGlob(pattern, dir);
      if (files.empty()) {
        patterns.Fail("no model file matches '" + pattern + "' (resolved to " + ResolvePath(pattern, dir) + ")");
      }
      set.files.insert(set.files.end(), files.begin(), files.end());
    }
    if (set.files.empty()) patterns.Fail("model set '" + name + "' lists no files");
    sets.push_back(std::move(set));
  }
  if (sets.empty()) value.Fail("expected at least one model set");
  return sets;
}

// `preset: NAME`: a plugin configuration the task ships (Task::Presets), its
// library and params; params given beside it replace or add to the preset's.
PluginPreset FindPreset(const YamlValue& where, const Task& task, const std::string& name) {
  const std::vector<PluginPreset> presets = task.Presets();
  for (const auto& p : presets) {
    if (p.name == name) return p;
  }
  std::vector<std::string> names;
  for (const auto& p : presets) names.push_back(p.name);
  where.Fail("task " + task.spec().name + " has no preset '" + name + "' (presets: " +
             (names.empty() ? std::string("none") : JoinNames(names)) + ")");
}

std::vector<PluginConfig> ReadPlugins(const YamlValue& value, const Task& task) {
  std::vector<PluginConfig> plugins;
  std::set<std::string> names;
  for (const YamlValue& item : value.Items()) {
    YamlMap m(item, {"name", "library", "preset", "params", "isolate"});
    PluginConfig p;
    p.name = SafeName(m.Child("name"), m.Get<std::string>("name"), "plugin");
    if (auto preset = m.Find("preset")) {
      const PluginPreset found = FindPreset(*preset, task, preset->As<std::string>());
      p.library = found.library;
      p.params = found.params;
      if (auto library = m.Find("library")) {
        if (library->As<std::string>() != found.library) {
          library->Fail("preset '" + found.name + "' is a configuration of library '" + found.library +
                        "', not '" + library->As<std::string>() + "' (leave library out)");
        }
      }
    } else {
      p.library = m.Get<std::string>("library");
    }
    p.isolate = m.Get<bool>("isolate", false);
    p.where = item.Where();
    if (p.name == "identity") m.Child("name").Fail("'identity' is built in; choose another name");
    if (!names.insert(p.name).second) {
      m.Child("name").Fail("two plugins are declared under the name '" + p.name + "'");
    }
    if (auto params = m.Find("params")) {
      if (!params->IsNull()) {
        for (const auto& entry : params->Entries()) {
          const std::string& key = entry.first;  // a named variable: lambdas may not capture bindings (C++17)
          const YamlValue& v = entry.second;
          auto same = std::find_if(p.params.begin(), p.params.end(), [&](const auto& kv) { return kv.first == key; });
          if (same != p.params.end()) {
            same->second = ParamText(v);  // given beside a preset: replaces its value
          } else {
            p.params.emplace_back(key, ParamText(v));
          }
        }
      }
    }
    plugins.push_back(std::move(p));
  }
  return plugins;
}

std::vector<PolicyConfig> ReadPolicies(const YamlValue& value, const std::vector<PluginConfig>& plugins,
                                       const std::vector<ModelSetConfig>& sets) {
  std::set<std::string> declared;
  for (const auto& p : plugins) declared.insert(p.name);
  auto check_plugin = [&](const YamlValue& v) {
    const std::string name = v.As<std::string>();
    if (!declared.count(name)) {
      std::vector<std::string> names(declared.begin(), declared.end());
      v.Fail("policy names undeclared plugin '" + name + "' (declared: " +
             (names.empty() ? std::string("none") : JoinNames(names)) + ")");
    }
    return name;
  };
  std::vector<PolicyConfig> policies;
  for (const auto& [name, body] : value.Entries()) {
    YamlMap m(body, {"candidates", "choose", "models"});
    PolicyConfig p;
    p.name = SafeName(body, name, "policy");
    for (const YamlValue& c : m.Child("candidates").Items()) {
      std::vector<std::string> chain;
      if (c.IsSequence()) {
        for (const YamlValue& link : c.Items()) chain.push_back(check_plugin(link));
        if (chain.empty()) c.Fail("a composition needs at least one plugin");
      } else {
        chain.push_back(check_plugin(c));
      }
      p.candidates.push_back(std::move(chain));
    }
    const std::string choose = m.Get<std::string>("choose", "value");
    if (!ParseChooseMode(choose, &p.mode)) {
      m.Child("choose").Fail("expected 'value', 'average', 'average_unclipped' or 'q', got '" + choose + "'");
    }
    if (auto models = m.Find("models")) {
      for (const YamlValue& s : models->Items()) {
        const std::string set = s.As<std::string>();
        bool known = false;
        for (const auto& ms : sets) known = known || ms.name == set;
        if (!known) s.Fail("unknown model set '" + set + "'");
        p.model_sets.push_back(set);
      }
      if (p.model_sets.empty()) models->Fail("expected at least one model set (a policy with none runs nowhere)");
    } else {
      for (const auto& ms : sets) p.model_sets.push_back(ms.name);
    }
    policies.push_back(std::move(p));
  }
  if (policies.empty()) value.Fail("expected at least one policy");
  return policies;
}

// Job files are <set>__<model stem>__<policy>.csv (JobFileName in results.cc)
// and are written through "<name>.tmp.<pid>.<thread>.<n>": all of it must fit
// in one file name, or the job would fail only after it ran.
void CheckJobFileNames(const RunConfig& c, const YamlMap& top) {
  const std::size_t limit = NAME_MAX - kTempSuffixRoom;
  for (const auto& policy : c.policies) {
    for (const auto& set : c.model_sets) {
      if (std::find(policy.model_sets.begin(), policy.model_sets.end(), set.name) == policy.model_sets.end()) {
        continue;
      }
      for (const auto& file : set.files) {
        const std::string name = set.name + "__" + fs::path(file).stem().string() + "__" + policy.name + ".csv";
        if (name.size() > limit) {
          const YAML::Node& root = top.value().node();
          const YamlValue where(root["policies"][policy.name], std::make_shared<std::string>(c.file),
                                "policies." + policy.name);
          where.Fail("job file name '" + name + "' is " + std::to_string(name.size()) + " bytes; at most " +
                     std::to_string(limit) + " fit in a file name (NAME_MAX " + std::to_string(NAME_MAX) +
                     ", less room for a temporary suffix): shorten the model set, model file or policy name");
        }
      }
    }
  }
}

// statistics: {resamples, seed, confidence}: how the summary's intervals are drawn
stats::BootstrapOptions ReadStatistics(const YamlValue& value) {
  const auto visit = [](auto& a, stats::BootstrapOptions& o) { VisitStatisticsFields(a, o); };
  YamlMap m(value, SchemaKeysOf<stats::BootstrapOptions>(visit));
  stats::BootstrapOptions o;
  SchemaReader reader(m);
  VisitStatisticsFields(reader, o);
  return o;
}

// the top level's keys: the sections, then the schema's fields
std::vector<std::string> TopKeys() {
  const auto visit = [](auto& a, RunConfig& c) { VisitRunFields(a, c); };
  return SchemaKeysOf<RunConfig>(visit, {"env", "models", "plugin_path", "plugins", "policies", "baseline", "output",
                                   "statistics",
                                   "verify", "discover"});  // read by verify_setup.cc and discover_command.cc
}

}  // namespace

RunConfig ReadRunConfig(const YamlDocument& doc, const std::string& file, const std::string& dir,
                        ConfigUse use) {
  RunConfig c;
  c.file = file;
  c.dir = dir;
  YamlMap top(doc.root(), TopKeys());
  const bool run = use == ConfigUse::kRun;
  if (run || top.Has("env")) c.env = ReadEnv(top.Child("env"));
  if (run || top.Has("models")) c.model_sets = ReadModels(top.Child("models"), c.dir);
  if (auto pp = top.Find("plugin_path")) {
    for (const std::string& d : pp->AsList<std::string>()) {
      const std::string resolved = ResolvePath(d, c.dir);
      std::error_code ec;
      if (!fs::is_directory(resolved, ec)) {
        pp->Fail("plugin folder '" + d + "' does not exist (resolved to " + resolved + ")");
      }
      c.plugin_path.push_back(resolved);
    }
  }
  if (auto plugins = top.Find("plugins")) {
    if (!plugins->IsNull()) c.plugins = ReadPlugins(*plugins, *c.env.task);
  }
  if (run || top.Has("policies")) c.policies = ReadPolicies(top.Child("policies"), c.plugins, c.model_sets);
  c.baseline = top.Get<std::string>("baseline", "");
  if (c.baseline.empty()) {
    for (const auto& p : c.policies) {
      if (p.candidates.empty()) {
        c.baseline = p.name;
        break;
      }
    }
  } else {
    bool found = false;
    for (const auto& p : c.policies) found = found || p.name == c.baseline;
    if (!found) top.Child("baseline").Fail("no policy named '" + c.baseline + "'");
  }
  if (run || top.Has("output")) {
    const YamlValue output = top.Child("output");
    c.output = ResolvePath(output.As<std::string>(), c.dir);
    const std::string problem = OutputFolderProblem(output.As<std::string>(), c.output, c.dir);
    if (!problem.empty()) output.Fail(problem);
  }
  SchemaReader reader(top);
  VisitRunFields(reader, c);
  if (auto statistics = top.Find("statistics")) c.statistics = ReadStatistics(*statistics);
  CheckJobFileNames(c, top);
  return c;
}

RunConfig LoadRunConfig(const std::string& path, ConfigUse use) {
  const YamlDocument doc = YamlDocument::Load(path);
  std::error_code ec;
  fs::path absolute = fs::absolute(fs::path(path), ec);
  if (ec) throw ConfigError(path + ": cannot resolve the config's folder: " + ec.message());
  return ReadRunConfig(doc, path, absolute.parent_path().lexically_normal().string(), use);
}

std::string OutputFolderProblem(const std::string& given, const std::string& resolved, const std::string& config_dir) {
  if (given.empty()) return "expected a results folder, got ''";
  if (fs::path(resolved).lexically_normal() == fs::path(config_dir).lexically_normal() ||
      fs::path(resolved + "/").lexically_normal() == fs::path(config_dir + "/").lexically_normal()) {
    return "'" + given + "' is the config's own folder; name a results folder inside it (e.g. results)";
  }
  std::error_code ec;
  const fs::file_status st = fs::status(resolved, ec);
  if (!ec && fs::exists(st) && !fs::is_directory(st)) return "'" + given + "' exists and is not a folder";
  return "";
}

std::string ResolvedConfigYaml(const RunConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "env" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "task" << YAML::Value << c.env.task->spec().name;
  EmitTaskOptions(out, *c.env.task);
  RunConfig copy = c;  // the archives take the fields by reference
  SchemaYamlWriter fields(out);
  VisitEnvFields(fields, copy.env);
  out << YAML::EndMap;
  out << YAML::Key << "models" << YAML::Value << YAML::BeginMap;
  for (const auto& s : c.model_sets) {
    out << YAML::Key << s.name << YAML::Value << YAML::BeginSeq;
    for (const auto& f : s.files) out << GlobEscape(f);  // reads back as these files, whatever their names
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  out << YAML::Key << "plugin_path" << YAML::Value << YAML::BeginSeq;
  for (const auto& d : c.plugin_path) out << d;
  out << YAML::EndSeq;
  out << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : c.plugins) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name << YAML::Key << "library"
        << YAML::Value << p.library << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
    for (const auto& [k, v] : p.params) out << YAML::Key << k << YAML::Value << v;
    out << YAML::EndMap;
    if (p.isolate) out << YAML::Key << "isolate" << YAML::Value << true;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "policies" << YAML::Value << YAML::BeginMap;
  for (const auto& p : c.policies) {
    out << YAML::Key << p.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "candidates" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& chain : p.candidates) {
      if (chain.size() == 1) {
        out << chain[0];
      } else {
        out << YAML::Flow << chain;
      }
    }
    out << YAML::EndSeq;
    out << YAML::Key << "choose" << YAML::Value << ChooseModeName(p.mode);
    out << YAML::Key << "models" << YAML::Value << YAML::Flow << p.model_sets;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "baseline" << YAML::Value << c.baseline;
  out << YAML::Key << "output" << YAML::Value << c.output;
  VisitRunFields(fields, copy);
  out << YAML::Key << "statistics" << YAML::Value << YAML::BeginMap;
  VisitStatisticsFields(fields, copy.statistics);
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace symx

namespace symx {

std::string RunSchemaTables() {
  RunConfig defaults;
  SchemaTable env("env."), top, statistics("statistics.");
  VisitEnvFields(env, defaults.env);
  VisitRunFields(top, defaults);
  VisitStatisticsFields(statistics, defaults.statistics);
  return SchemaTable::Header() + env.rows() + top.rows() + statistics.rows();
}

}  // namespace symx
