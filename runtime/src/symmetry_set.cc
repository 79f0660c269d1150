#include "symx/runtime/symmetry_set.h"

namespace symx {

SymmetrySet SymmetrySet::Load(const RunConfig& config, int obs_dim, int act_dim) {
  std::vector<std::string> dirs = {config.dir};
  dirs.insert(dirs.end(), config.plugin_path.begin(), config.plugin_path.end());
  const std::vector<std::string> search = PluginSearchPath(dirs);
  std::map<std::string, std::shared_ptr<PluginLibrary>> libraries;
  SymmetrySet set;
  set.obs_dim_ = obs_dim;
  set.act_dim_ = act_dim;
  for (const PluginConfig& p : config.plugins) {
    try {
      auto& library = libraries[p.library];
      if (!library) library = PluginLibrary::Open(p.library, search);
      set.declared_.push_back({p, library});
      set.Add(set.declared_.back());
    } catch (const PluginError& e) {
      throw PluginError(p.where + ": " + e.what());
    }
  }
  return set;
}

SymmetrySet SymmetrySet::Instantiate() const {
  SymmetrySet set;
  set.obs_dim_ = obs_dim_;
  set.act_dim_ = act_dim_;
  set.declared_ = declared_;
  for (const Declared& d : declared_) {
    try {
      set.Add(d);
    } catch (const PluginError& e) {
      throw PluginError(d.config.where + ": " + e.what());
    }
  }
  return set;
}

void SymmetrySet::Add(const Declared& plugin) {
  TransformOptions options;
  options.isolate = plugin.config.isolate;
  transforms_.push_back(std::make_unique<SymmetryTransform>(plugin.config.name, plugin.library,
                                                            plugin.config.params, obs_dim_, act_dim_, options));
  by_name_[plugin.config.name] = transforms_.back().get();
}

const SymmetryTransform& SymmetrySet::Get(const std::string& name) const {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) throw PluginError("no plugin declared under the name '" + name + "'");
  return *it->second;
}

std::vector<Candidate> SymmetrySet::CandidatesOf(const PolicyConfig& policy) const {
  std::vector<Candidate> out;
  for (const auto& chain : policy.candidates) {
    Candidate c{ChainLabel(chain), {}};
    for (const auto& name : chain) c.chain.push_back(&Get(name));
    out.push_back(std::move(c));
  }
  return out;
}

std::string ChainLabel(const std::vector<std::string>& chain) { return JoinNames(chain, "+"); }

}  // namespace symx
