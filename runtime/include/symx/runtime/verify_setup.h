// What `symx verify` and `symx discover` share: the verify options a config
// asks for (its `verify:` section, then the command line) and the states the
// task really visits (its starts, and a model's rollouts).
#pragma once

#include <string>
#include <vector>

#include "symx/runtime/run_config.h"
#include "symx/runtime/verifier.h"

namespace symx {

// The config's `verify:` section (keys steps, states, clip_states, tolerance,
// seed), read strictly: a bad key or value is a ConfigError "file:line:
// verify.key: ...". Keys in options->from_cli are left as the CLI set them.
void ReadVerifySection(const std::string& config_path, VerifyOptions* options);

// The options `symx verify` uses for this config: the given ones with the
// config's task and run batch and its verify: keys.
VerifyOptions VerifyOptionsFor(const std::string& config_path, const RunConfig& config, const VerifyOptions& given);

// The states the task really visits: its start states, and with
// options.model the states that model's base policy visits.
std::vector<TaskStateSet> VerifyTaskSets(const RunConfig& config, const VerifyOptions& options);

}  // namespace symx
