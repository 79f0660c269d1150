// `symx train` under mpirun (docs/scale-out.md): what a rank other than 0
// sends back for each ensemble it trained: the files (.csv, .pt, .json, in
// the order a one-process run writes them) and the summary lines; rank 0
// writes them into the output folder. Internal to models/.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace symx {

struct EnsembleFiles {
  std::vector<std::pair<std::string, std::string>> files;  // file name (no folder), contents
  std::vector<std::string> lines;                          // the summary line of each model
};

std::string PackEnsembleFiles(const EnsembleFiles& files);
// Throws std::runtime_error for a malformed message or a file name that is
// not a plain name in its folder.
EnsembleFiles UnpackEnsembleFiles(const std::string& bytes);

// An ensemble's seeds as a job's payload, and back (throws on bad text).
std::string SeedsText(const std::vector<uint64_t>& seeds);
std::vector<uint64_t> ParseSeeds(const std::string& text);

}  // namespace symx
