// The `symx` subcommands, as functions returning the process exit status, so
// that tests can call them in-process as well as through the binary. Every
// failure prints one line "symx <cmd>: <message>" to stderr.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "symx/runtime/verifier.h"

namespace symx {

struct RunOptions {
  std::string output;   // overrides the config's output folder
  int threads = 0;      // overrides the config's threads (0: keep)
  bool fresh = false;   // ignore finished jobs of an earlier run
  bool progress = true; // progress line on stderr when it is a terminal
  bool figures = true;  // false: skip drawing even if the config asks for it
  std::vector<std::string> policies;  // run only these policies of the config (empty: all)
  int episodes = 0;       // overrides env.episodes (0: keep), like RL Zoo's -n
  bool has_seed = false;  // seed overrides env.seed
  uint64_t seed = 0;
  bool single_process = false;  // never MPI, even under mpirun (the Python module's symx.run)
  std::string numerics;   // overrides the config's numerics ("": keep; else "exact" or "fast")
};

int RunCommand(const std::string& config_path, const RunOptions& options);
int PluginsCommand(const std::string& config_path);  // empty path: search path only
int TasksCommand();  // the task registry: sizes, config keys, metrics, presets
// only: a plugin name or composition label ("a+b"); empty = all of them
int VerifyCommand(const std::string& config_path, const std::string& only, const VerifyOptions& options);
// `symx discover CONFIG` (docs/discover.md): searches signed permutations and
// the `discover:` section's rotations of the config's task, prints those
// verify accepts as a config fragment; 1 with one line on bad input
int DiscoverCommand(const std::string& config_path);
// `symx import sb3 MODEL.zip [--vecnormalize FILE] -o OUT.pt` (docs/models.md):
// runs share/symx/sb3/import_sb3.py; one line on stderr on failure
struct ImportSb3Options {
  std::string model;         // the SB3 .zip
  std::string vecnormalize;  // VecNormalize pickle (empty: none)
  std::string output;        // OUT.pt; the sidecar OUT.json goes beside it
};
int ImportSb3Command(const ImportSb3Options& options);
std::string Sb3ImportScriptPath();  // empty if not found
// `symx compare A B`: two results folders, B - A per policy, paired by model
// file and episode (docs/statistics.md); 1 with one line when not comparable
struct CompareOptions {
  std::vector<std::string> policies;  // only these policies (empty: every policy both ran)
  bool json = false;                  // one JSON object instead of the table
};
int CompareCommand(const std::string& a_dir, const std::string& b_dir, const CompareOptions& options);
// `symx train`: the A2C trainer of models/ (models/include/symx/models/train_command.h)

// exit status of a run stopped by SIGINT/SIGTERM (finished jobs are kept)
inline constexpr int kExitInterrupted = 130;
// Exit statuses: 0 success, 1 bad input or failure (one line on stderr),
// 2 usage error (CLI), 3 `symx verify` found a transform that is not a
// symmetry, 130 interrupted (SIGINT/SIGTERM; finished jobs are kept).
inline constexpr int kExitNotASymmetry = 3;

}  // namespace symx
