// A results folder of `symx run` read back (for `symx compare`): summary.json,
// episodes.csv (by column name) and the env of config.resolved.yaml, each
// checked; every problem is one line naming the file.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "symx/runtime/statistics.h"

namespace symx {

class ResultsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EpisodeOutcome {
  double episode_return = 0;
  bool success = false;
};

// (seed, episode) -> outcome: the episodes of one job
using JobEpisodes = std::map<std::pair<uint64_t, int>, EpisodeOutcome>;

struct ResultsFolder {
  std::string dir;
  std::string summary_file, episodes_file, config_file;  // paths as shown in messages
  std::string baseline;
  int episodes_per_model = 0;
  stats::BootstrapOptions statistics;  // as recorded in summary.json
  // env key -> its value as flow YAML ("fixed", "[-3.14, 3.14]")
  std::map<std::string, std::string> env;
  std::vector<std::string> model_sets, policies;  // first-seen order in episodes.csv
  // model set -> policy -> model file name (no folder) -> episodes
  std::map<std::string, std::map<std::string, std::map<std::string, JobEpisodes>>> jobs;
};

// Throws ResultsError ("<dir>/summary.json: ...") for a missing or malformed
// file, a missing column, a bad value, or summary.json and episodes.csv
// describing different jobs.
ResultsFolder ReadResultsFolder(const std::string& dir);

}  // namespace symx
