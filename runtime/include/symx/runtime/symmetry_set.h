// The plugins a run config declares, opened and instantiated once, and the
// candidate lists of its policies built from them.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/run_config.h"

namespace symx {

class SymmetrySet {
 public:
  // Opens every declared plugin (a library named twice is loaded once) and
  // creates its instance. Throws PluginError prefixed with the YAML location.
  static SymmetrySet Load(const RunConfig& config, int obs_dim, int act_dim);

  const SymmetryTransform& Get(const std::string& name) const;
  bool Has(const std::string& name) const { return by_name_.count(name) != 0; }
  // the policy's candidates (identity excluded), labels like "rotate+reflect"
  std::vector<Candidate> CandidatesOf(const PolicyConfig& policy) const;
  const std::vector<std::unique_ptr<SymmetryTransform>>& transforms() const { return transforms_; }

 private:
  std::vector<std::unique_ptr<SymmetryTransform>> transforms_;
  std::map<std::string, const SymmetryTransform*> by_name_;
};

// "a+b" for a chain [a, b] (applied left to right to the observation)
std::string ChainLabel(const std::vector<std::string>& chain);

}  // namespace symx
