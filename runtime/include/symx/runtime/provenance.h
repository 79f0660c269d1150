// Where a run's results came from (summary.json's "provenance"): which symx,
// built from which commit, when and on how many cores, how long it took, and
// the SHA-256 of every model file and plugin library it used.
#pragma once

#include <string>
#include <vector>

#include "symx/common/machine.h"

namespace symx {

// Written into a generated source at build time (cmake/SymxBuildInfo.cmake).
const char* SymxVersion();    // the project's version, e.g. "0.1.0"
const char* SymxGitCommit();  // HEAD's hash, "<hash>-dirty" with uncommitted changes
                              // to tracked files, "unknown" outside a git checkout

struct FileHash {
  std::string path, sha256;
};

// Another rank of an MPI run: where it ran and what of its machine sets the
// last bits of the jobs it computed (it says so in its hello, run_plan.h).
struct RankMachine {
  int rank = 0;
  std::string host;
  MachineInfo machine;
};

struct Provenance {
  std::string version, git_commit;
  std::string date;                 // UTC, ISO 8601: 2026-12-14T02:05:09Z
  unsigned cores = 0;               // std::thread::hardware_concurrency (0: unknown)
  MachineInfo machine;  // its part in the last bits (symx/common/machine.h): rank 0's under MPI
  std::vector<RankMachine> other_ranks;  // under MPI, every other rank's (set by the caller), by rank
  int native_models = 0, torchscript_models = 0;  // the run's models by engine (set by the caller)
  int fast_models = 0;  // of them, those on Eigen's tanh (numerics: fast; model.h): the others are exact
  double wall_seconds = 0;          // from the process's start to now
  double evaluation_seconds = 0;    // running the jobs (not those reused from jobs/)
  std::vector<FileHash> models, plugins;
};

// Seconds since this process started (since the runtime was loaded).
double SecondsSinceProcessStart();
// Now in UTC, ISO 8601 to the second.
std::string UtcTimestamp();

// Fills every field; hashes each file once (first-seen order, repeats
// dropped). Throws std::runtime_error naming a file that cannot be read.
Provenance MakeProvenance(const std::vector<std::string>& model_files,
                          const std::vector<std::string>& plugin_files, double evaluation_seconds);

// The object's JSON text, its lines indented by `indent` (the opening brace not).
std::string ProvenanceJson(const Provenance& p, const std::string& indent);

}  // namespace symx
