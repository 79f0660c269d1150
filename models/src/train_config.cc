#include "train_config.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "symx/common/paths.h"
#include "symx/runtime/task_config.h"
#include "symx/common/yaml_reader.h"
#include "batched_mlp.h"
#include "hyperparameters.h"
#include "train_schema.h"

namespace fs = std::filesystem;

namespace symx {
namespace {

// beside `task:` and the task's own keys: the sections, then the schema's fields
std::vector<std::string> RootKeys() {
  const auto visit = [](auto& a, TrainConfig& c) { VisitTrainFields(a, c); };
  return SchemaKeysOf<TrainConfig>(visit, {"seeds", "output", "hyperparameters"});
}

// environments one ensemble may step at once (models x n_envs, models x eval_episodes)
constexpr int64_t kMaxEnsembleSlots = 1000000;

// `seeds`: {first, count} or a list of distinct seeds
std::vector<uint64_t> ParseSeeds(const YamlValue& seeds) {
  std::vector<uint64_t> out;
  if (seeds.IsMap()) {
    const YamlMap s(seeds, {"first", "count"});
    const uint64_t first = s.Get<uint64_t>("first", 0);
    const int64_t count = s.Get<int64_t>("count");
    if (count < 1 || count > 100000) s.Child("count").Fail("expected a count from 1 to 100000");
    // seeds are uint64: first + count - 1 must not wrap past 2^64 - 1 to 0
    constexpr uint64_t kMaxSeed = std::numeric_limits<uint64_t>::max();
    if (first > kMaxSeed - static_cast<uint64_t>(count - 1)) {
      s.Child("count").Fail(fmt::format(
          "seeds.first {} with seeds.count {} runs past the largest seed {} (expected "
          "seeds.first + seeds.count - 1 <= {})",
          first, count, kMaxSeed, kMaxSeed));
    }
    for (int64_t i = 0; i < count; ++i) out.push_back(first + static_cast<uint64_t>(i));
    return out;
  }
  out = seeds.AsList<uint64_t>();
  if (out.empty()) seeds.Fail("expected {first, count} or a non-empty list of seeds");
  std::vector<uint64_t> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    seeds.Fail("expected distinct seeds (a seed is listed twice)");
  }
  return out;
}

// `output`: a folder (created later), resolved against the config's folder
std::string ParseOutput(const YamlValue& output, const std::string& config_path) {
  fs::path out = output.As<std::string>();
  if (out.empty()) output.Fail("expected a folder path");
  const std::string resolved = ResolvePath(out.string(), fs::path(config_path).parent_path().string());
  std::error_code ec;
  if (fs::exists(resolved, ec) && !fs::is_directory(resolved, ec)) {
    output.Fail("expected a folder, but '" + resolved + "' is a file");
  }
  return resolved;
}

// `hyperparameters`: each key overrides the default in `p` (the schema: hyperparameters.h)
void ParseHyperparameters(const YamlValue& value, A2CHyperParams& p) {
  SchemaKeys keys;
  VisitHyperParams(keys, p);
  const YamlMap h(value, keys.keys);
  SchemaReader reader(h);
  VisitHyperParams(reader, p);
  // 0 used to mean "no clipping" silently; SB3 has no such convention
  if (p.max_grad_norm == 0.0) {
    h.Child("max_grad_norm")
        .Fail("expected a norm > 0, got 0 (omit the key for the default 0.5, or use a large "
              "value such as 1e12 to effectively disable clipping)");
  }
}

// An ensemble steps all its models' environments at once, in training and in
// its final evaluation: bound what that asks for, as env.batch is for symx run.
void CheckEnsembleSlots(const YamlMap& map, const TrainConfig& c) {
  const int64_t models = std::min<int64_t>(c.ensemble, static_cast<int64_t>(c.seeds.size()));
  const auto bound = [&](const char* key, int64_t per_model, const char* what) {
    const int64_t slots = models * per_model;
    if (slots <= kMaxEnsembleSlots) return;
    const std::string message = fmt::format(
        "an ensemble of {} models would step {} environments at once {} (limit {}): lower ensemble or {}",
        models, slots, what, kMaxEnsembleSlots, key);
    if (auto v = map.Find("ensemble")) v->Fail(message);
    map.value().Fail(message);
  };
  bound("hyperparameters.n_envs", c.hp.n_envs, "while training");
  bound("eval_episodes", c.eval_episodes, "in its evaluation");
}

}  // namespace

TrainConfig ParseConfig(const std::string& path) {
  TrainConfig c;
  c.file = path;
  const YamlDocument doc = YamlDocument::Load(path);
  const YamlValue root = doc.root();
  if (!root.IsMap()) root.Fail("expected a map of training settings");
  const YamlMap map(root, TaskSectionKeys(root, RootKeys()));
  map.Child("task");  // required here: a model is trained for one named task
  c.task = ReadTaskSection(map);
  c.seeds = ParseSeeds(map.Child("seeds"));
  SchemaReader reader(map);
  VisitTrainFields(reader, c);
  c.output = ParseOutput(map.Child("output"), path);
  if (auto hv = map.Find("hyperparameters")) ParseHyperparameters(*hv, c.hp);
  CheckEnsembleSlots(map, c);
  // Eigen's tanh is a native kernel: without them (no AVX2, SYMX_TRAIN_ENGINE=libtorch) say so
  // before any model is trained, rather than train exact models under a fast config
  std::string why;
  if (c.FastTanh() && !NativeTrainingKernels(&why)) {
    map.Child("numerics").Fail("fast needs the native training engine, which cannot run here: " + why);
  }
  return c;
}

}  // namespace symx
