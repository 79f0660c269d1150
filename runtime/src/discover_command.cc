// symx discover CONFIG (docs/discover.md): searches signed permutations of the
// config's task (symmetry_search.h) and declared rotations, runs `symx
// verify`'s checks on the survivors and prints those it accepts as a config
// fragment (plugins: and a policy with the group they generate).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "symx/runtime/commands.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_search.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/common/text_util.h"
#include "symx/runtime/verify_setup.h"
#include "symx/common/yaml_reader.h"

namespace symx {
namespace {

struct RotationFamily {
  std::vector<int> vectors;
  int angle_index = 0;
  bool by_state = true;              // by -obs[angle_index] (to 0), the paper's rotation
  std::vector<double> angles_deg;    // fixed angles to try besides
};

struct DiscoverSection {
  SearchOptions search;
  std::vector<RotationFamily> rotations;
};

DiscoverSection ReadDiscoverSection(const std::string& path, const TaskSpec& spec) {
  DiscoverSection d;
  const YamlDocument doc = YamlDocument::Load(path);
  const YamlValue root = doc.root();
  if (!root.IsMap() || !root.node()["discover"]) return d;
  const YamlValue section(root.node()["discover"], std::make_shared<std::string>(root.file()), "discover");
  if (section.IsNull()) return d;
  const YamlMap map(section, {"prefilter_states", "permute_axes", "rotations"});
  if (const auto v = map.Find("prefilter_states")) {
    const int n = v->As<int>();
    if (n < 1 || n > 10000) v->Fail("expected an integer 1..10000, got " + std::to_string(n));
    d.search.prefilter_states = n;
  }
  d.search.permute_axes = map.Get<bool>("permute_axes", true);
  if (const auto list = map.Find("rotations")) {
    if (!list->IsSequence()) list->Fail("expected a list of {vectors, angle_index, by_state, angles_deg}");
    for (const YamlValue& item : list->Items()) {
      const YamlMap r(item, {"vectors", "angle_index", "by_state", "angles_deg"});
      RotationFamily f;
      f.vectors = r.Child("vectors").AsList<int>();
      for (int v : f.vectors) {
        if (v < 0 || v + 1 >= spec.obs_dim) {
          r.Child("vectors").Fail("xyz vector at " + std::to_string(v) + ": expected 0.." +
                                  std::to_string(spec.obs_dim - 2) + " (x and y inside the observation)");
        }
      }
      f.angle_index = r.Get<int>("angle_index");
      if (f.angle_index < 0 || f.angle_index >= spec.obs_dim) {
        r.Child("angle_index").Fail("expected an observation index 0.." + std::to_string(spec.obs_dim - 1) +
                                    ", got " + std::to_string(f.angle_index));
      }
      f.by_state = r.Get<bool>("by_state", true);
      if (const auto a = r.Find("angles_deg")) {
        f.angles_deg = a->AsList<double>();
        for (double x : f.angles_deg) {
          if (!std::isfinite(x)) a->Fail("expected finite angles in degrees");
        }
      }
      d.rotations.push_back(f);
    }
  }
  return d;
}

std::string Ints(const std::vector<int>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + std::to_string(v[i]);
  return s;
}

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", x);
  return buf;
}

// what a signed permutation does, by index names
std::string Describe(const LinearCandidate& c, const TaskSpec& spec) {
  std::vector<std::string> parts;
  auto side = [&](const SignedPermutation& p, bool obs) {
    for (std::size_t i = 0; i < p.perm.size(); ++i) {
      const std::string name = obs ? spec.ObsName(static_cast<int>(i)) : spec.ActionName(static_cast<int>(i));
      const int from = p.perm[i];
      if (from != static_cast<int>(i)) {
        parts.push_back(name + " <- " + (p.sign[i] < 0 ? "-" : "") +
                        (obs ? spec.ObsName(from) : spec.ActionName(from)));
      } else if (p.sign[i] < 0) {
        parts.push_back("-" + name);
      }
    }
  };
  side(c.obs, true);
  side(c.action, false);
  return JoinNames(parts);
}

// the candidate as the task's reflection-type preset it equals, if any
std::string PresetName(const LinearCandidate& c, const Task& task) {
  const TaskSpec& spec = task.spec();
  for (const PluginPreset& p : task.Presets()) {
    LinearCandidate q{SignedPermutation::Identity(spec.obs_dim), SignedPermutation::Identity(spec.act_dim)};
    if (p.library != "reflection") continue;
    bool ok = true;
    for (const auto& [key, value] : p.params) {
      std::istringstream in(value);
      int i = 0;
      while (in >> i) {
        if (key == "obs_negate" && i >= 0 && i < spec.obs_dim) q.obs.sign[i] = -1;
        else if (key == "action_negate" && i >= 0 && i < spec.act_dim) q.action.sign[i] = -1;
        else ok = false;
      }
    }
    if (ok && q == c) return p.name;
  }
  return "";
}

std::string SignsText(const std::vector<int>& v) { return Ints(v, " "); }

PluginConfig LinearPlugin(const std::string& name, const LinearCandidate& c) {
  PluginConfig p;
  p.name = name;
  p.library = "permutation";
  if (!c.obs.IsPermutationIdentity()) p.params.push_back({"obs_permutation", Ints(c.obs.perm, " ")});
  p.params.push_back({"obs_signs", SignsText(c.obs.sign)});
  if (!c.action.IsPermutationIdentity()) p.params.push_back({"action_permutation", Ints(c.action.perm, " ")});
  p.params.push_back({"action_signs", SignsText(c.action.sign)});
  p.where = "discover: " + name;
  return p;
}

std::string PluginYaml(const PluginConfig& p) {
  std::string out = "  - name: " + p.name + "\n    library: " + p.library + "\n    params: {";
  for (std::size_t i = 0; i < p.params.size(); ++i) {
    const auto& [key, value] = p.params[i];
    const bool list = key != "angle_index" && key != "angle_deg";
    std::string v = value;
    if (list) {
      std::string joined;
      std::istringstream in(value);
      std::string item;
      while (in >> item) joined += (joined.empty() ? "" : ", ") + item;
      v = "[" + joined + "]";
    }
    out += (i ? ", " : "") + key + ": " + v;
  }
  return out + "}\n";
}

// "realizable 0, equivariance 2.4e-07 (step 1), ..." over every judged set
std::string Residuals(const VerifyReport& r) {
  std::vector<std::pair<std::string, double>> worst;
  auto add = [&](const std::vector<CheckResult>& checks) {
    for (const auto& c : checks) {
      if (!c.judged) continue;
      bool found = false;
      for (auto& w : worst) {
        if (w.first == c.name) {
          w.second = std::max(w.second, c.max_residual);
          found = true;
        }
      }
      if (!found) worst.push_back({c.name, c.max_residual});
    }
  };
  add(r.interior);
  for (const auto& s : r.task_sets) add(s.checks);
  std::string out;
  for (const auto& [name, x] : worst) out += (out.empty() ? "" : ", ") + name + " " + Num(x);
  return out;
}

// the options of the cheap prefilter of a plugin candidate (rotations)
VerifyOptions PrefilterOptions(const VerifyOptions& o, int states) {
  VerifyOptions p = o;
  p.states = states;
  p.clip_states = 0;
  p.steps = 1;
  p.run_batch = 1;
  p.model.clear();
  return p;
}

}  // namespace

int DiscoverCommand(const std::string& config_path) {
  try {
    const RunConfig config = LoadRunConfig(config_path, ConfigUse::kPluginsOnly);
    const VerifyOptions options = VerifyOptionsFor(config_path, config, VerifyOptions());
    const Task& task = *options.task;
    const TaskSpec& spec = task.spec();
    DiscoverSection section = ReadDiscoverSection(config_path, spec);
    section.search.tolerance = options.tolerance;
    section.search.seed = options.seed;

    const std::vector<TaskStateSet> task_sets = VerifyTaskSets(config, options);

    // 1. signed permutations, prefiltered on a few states
    const SearchResult found = SearchSignedPermutations(task, section.search);
    const SearchCounts& n = found.counts;

    // 2. every survivor and rotation candidate as a real plugin
    RunConfig plugins = config;
    plugins.plugins.clear();
    plugins.policies.clear();
    std::vector<std::string> linear_names;
    std::map<std::string, int> taken;
    for (std::size_t i = 0; i < found.survivors.size(); ++i) {
      std::string name = PresetName(found.survivors[i], task);
      if (name.empty() || taken.count(name)) name = "found_" + std::to_string(i + 1);
      taken[name] = 1;
      linear_names.push_back(name);
      plugins.plugins.push_back(LinearPlugin(name, found.survivors[i]));
    }
    std::vector<std::string> rotation_names;
    for (std::size_t f = 0; f < section.rotations.size(); ++f) {
      const RotationFamily& r = section.rotations[f];
      std::vector<std::pair<std::string, std::string>> base = {{"vectors", Ints(r.vectors, " ")},
                                                               {"angle_index", std::to_string(r.angle_index)}};
      std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> tries;
      if (r.by_state) tries.push_back({"rotate_to_zero_" + std::to_string(r.angle_index), base});
      for (double a : r.angles_deg) {
        auto params = base;
        params.push_back({"angle_deg", Num(a)});
        std::string label = Num(a);
        for (char& ch : label) ch = (ch == '-' ? 'm' : ch == '.' ? 'p' : ch);
        tries.push_back({"rotate_" + label + "_deg_" + std::to_string(r.angle_index), params});
      }
      for (auto& [name, params] : tries) {
        if (section.rotations.size() > 1) name += "_" + std::to_string(f + 1);
        PluginConfig p;
        p.name = name;
        p.library = "rotation";
        p.params = params;
        p.where = "discover.rotations[" + std::to_string(f) + "]";
        plugins.plugins.push_back(p);
        rotation_names.push_back(name);
      }
    }
    const SymmetrySet set = SymmetrySet::Load(plugins, spec.obs_dim, spec.act_dim);

    // 3. the real verifier, as `symx verify` runs it with the config's verify options
    const auto verify_start = std::chrono::steady_clock::now();
    std::vector<LinearCandidate> accepted;
    std::vector<std::string> accepted_names, rejected;
    std::map<std::string, std::string> residuals;
    for (std::size_t i = 0; i < found.survivors.size(); ++i) {
      const VerifyReport r = VerifySymmetry(linear_names[i], {&set.Get(linear_names[i])}, options, task_sets);
      residuals[linear_names[i]] = Residuals(r);
      if (r.passed) {
        accepted.push_back(found.survivors[i]);
        accepted_names.push_back(linear_names[i]);
      } else {
        rejected.push_back(linear_names[i]);
      }
    }
    int rotations_prefiltered = 0;
    std::vector<std::string> rotations_accepted;
    const VerifyOptions cheap = PrefilterOptions(options, section.search.prefilter_states);
    for (const auto& name : rotation_names) {
      if (!VerifySymmetry(name, {&set.Get(name)}, cheap).passed) continue;
      ++rotations_prefiltered;
      const VerifyReport r = VerifySymmetry(name, {&set.Get(name)}, options, task_sets);
      residuals[name] = Residuals(r);
      (r.passed ? rotations_accepted : rejected).push_back(name);
    }

    // 4. the group of the accepted signed permutations; compositions with rotations verified too
    const std::vector<GroupElement> group = GenerateGroup(accepted, spec.obs_dim, spec.act_dim);
    std::vector<std::vector<std::string>> chains;  // the group policy's candidates
    std::vector<std::string> group_lines;
    for (std::size_t e = 0; e < group.size(); ++e) {
      std::string named;
      for (std::size_t a = 0; a < accepted.size(); ++a) {
        if (accepted[a] == group[e].map) named = accepted_names[a];
      }
      std::vector<std::string> word;
      for (int g : group[e].word) word.push_back(accepted_names[g]);
      std::string line = "#   e" + std::to_string(e) + " = ";
      if (group[e].word.empty()) {
        line += "identity";
      } else {
        line += (named.empty() ? ChainLabel(word) + " (not found alone)" : named) + ": " + Describe(group[e].map, spec);
        chains.push_back(named.empty() ? word : std::vector<std::string>{named});
      }
      group_lines.push_back(line);
    }
    std::vector<std::string> composition_rejected;
    for (const auto& rot : rotations_accepted) {
      chains.push_back({rot});
      for (const auto& name : accepted_names) {
        const std::vector<std::string> chain = {rot, name};
        const VerifyReport r = VerifySymmetry(ChainLabel(chain), {&set.Get(rot), &set.Get(name)}, options, task_sets);
        if (r.passed) {
          chains.push_back(chain);
        } else {
          composition_rejected.push_back(ChainLabel(chain));
        }
      }
    }
    const double verify_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - verify_start).count();

    // 5. the report: a config fragment, the search in comments
    std::string out;
    char line[1024];
    std::snprintf(line, sizeof(line), "# symx discover %s: task %s (observation dim %d, action dim %d)\n",
                  config_path.c_str(), spec.name.c_str(), spec.obs_dim, spec.act_dim);
    out += line;
    std::vector<std::string> fixed;
    for (int i : n.fixed_obs) fixed.push_back(spec.ObsName(i) + " (0 on every state)");
    for (int j : n.fixed_actions) fixed.push_back(spec.ActionName(j) + " (no effect)");
    out += "# signed permutations: " + std::to_string(n.axis_permutations) + " axis permutation" +
           (n.axis_permutations == 1 ? "" : "s") + " x " +
           std::to_string(spec.obs_dim - static_cast<int>(n.fixed_obs.size())) + " observation signs, " +
           std::to_string(spec.act_dim - static_cast<int>(n.fixed_actions.size())) + " action signs" +
           (fixed.empty() ? "" : "; sign kept: " + JoinNames(fixed)) + "\n";
    std::snprintf(line, sizeof(line),
                  "#   observation maps tried %lld, realizable on %d states %lld; (observation, action) pairs "
                  "tried %lld, one-step equivariant %lld (identity included); %.2f s\n",
                  static_cast<long long>(n.obs_tried), section.search.prefilter_states,
                  static_cast<long long>(n.obs_realizable), static_cast<long long>(n.pairs_tried),
                  static_cast<long long>(n.pairs_passed), n.seconds);
    out += line;
    std::snprintf(line, sizeof(line), "# rotations: %zu tried, %d passed the prefilter (%d states)\n",
                  rotation_names.size(), rotations_prefiltered, section.search.prefilter_states);
    out += line;
    std::snprintf(line, sizeof(line),
                  "# verified as symx verify does (%d interior states, %d %s, %zu start states, %d step%s, tolerance "
                  "%.1e): %zu accepted, %zu rejected%s; %.2f s\n",
                  options.states, options.clip_states, spec.near_bounds.c_str(), task_sets[0].states.size(),
                  options.steps, options.steps == 1 ? "" : "s", options.tolerance,
                  accepted.size() + rotations_accepted.size(), rejected.size(),
                  rejected.empty() ? "" : (" (" + JoinNames(rejected) + ")").c_str(), verify_seconds);
    out += line;
    if (accepted.empty() && rotations_accepted.empty()) {
      out += "# no symmetry found in this family\nplugins: []\n";
      std::printf("%s", out.c_str());
      std::fflush(stdout);
      return 0;
    }
    out += "plugins:\n";
    for (std::size_t a = 0; a < accepted_names.size(); ++a) {
      const std::string& name = accepted_names[a];
      const std::string preset = PresetName(accepted[a], task);
      out += "  # " + Describe(accepted[a], spec) + (preset.empty() ? "" : " (the task's preset '" + preset + "')") + "\n";
      out += "  # residuals: " + residuals[name] + "\n";
      out += PluginYaml(LinearPlugin(name, accepted[a]));
    }
    for (const auto& name : rotations_accepted) {
      for (const auto& p : plugins.plugins) {
        if (p.name != name) continue;
        out += "  # residuals: " + residuals[name] + "\n";
        out += PluginYaml(p);
      }
    }
    out += "# the group the signed permutations generate: order " + std::to_string(group.size()) + "\n";
    for (const auto& l : group_lines) out += l + "\n";
    if (!rotations_accepted.empty()) {
      out += "# rotations: a continuous family, not enumerated; listed with their compositions with each element above" +
             std::string(composition_rejected.empty() ? "" : " (rejected: " + JoinNames(composition_rejected) + ")") + "\n";
    }
    out += "policies:\n  discovered_group:\n    candidates:\n";
    for (const auto& chain : chains) {
      std::string items;
      for (const auto& c : chain) items += (items.empty() ? "" : ", ") + c;
      out += "      - [" + items + "]\n";
    }
    std::printf("%s", out.c_str());
    std::fflush(stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "symx discover: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
