#include "symx/runtime/symmetry_set.h"

namespace symx {

SymmetrySet SymmetrySet::Load(const RunConfig& config, int obs_dim, int act_dim) {
  std::vector<std::string> dirs = {config.dir};
  dirs.insert(dirs.end(), config.plugin_path.begin(), config.plugin_path.end());
  const std::vector<std::string> search = PluginSearchPath(dirs);
  std::map<std::string, std::shared_ptr<PluginLibrary>> libraries;
  SymmetrySet set;
  for (const PluginConfig& p : config.plugins) {
    try {
      auto& library = libraries[p.library];
      if (!library) library = PluginLibrary::Open(p.library, search);
      set.transforms_.push_back(
          std::make_unique<SymmetryTransform>(p.name, library, p.params, obs_dim, act_dim));
      set.by_name_[p.name] = set.transforms_.back().get();
    } catch (const PluginError& e) {
      throw PluginError(p.where + ": " + e.what());
    }
  }
  return set;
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
