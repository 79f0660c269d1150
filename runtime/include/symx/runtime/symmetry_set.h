// The plugins a run config declares: their libraries opened once per process,
// and sets of instances made from them. A plugin instance may keep state
// (the ABI allows it), so no instance is shared between threads: each job of
// `symx run` makes its own set with Instantiate().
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
  // creates one instance of each. Throws PluginError prefixed with the YAML
  // location.
  static SymmetrySet Load(const RunConfig& config, int obs_dim, int act_dim);

  // Fresh instances of the same plugins from the already open libraries.
  SymmetrySet Instantiate() const;

  const SymmetryTransform& Get(const std::string& name) const;
  bool Has(const std::string& name) const { return by_name_.count(name) != 0; }
  // the policy's candidates (identity excluded), labels like "rotate+reflect"
  std::vector<Candidate> CandidatesOf(const PolicyConfig& policy) const;
  const std::vector<std::unique_ptr<SymmetryTransform>>& transforms() const { return transforms_; }

 private:
  struct Declared {
    PluginConfig config;
    std::shared_ptr<PluginLibrary> library;
  };
  void Add(const Declared& plugin);

  std::vector<Declared> declared_;
  int obs_dim_ = 0, act_dim_ = 0;
  std::vector<std::unique_ptr<SymmetryTransform>> transforms_;
  std::map<std::string, const SymmetryTransform*> by_name_;
};

// "a+b" for a chain [a, b] (applied left to right to the observation)
std::string ChainLabel(const std::vector<std::string>& chain);

}  // namespace symx
