#include "symx/runtime/provenance.h"

#include <chrono>
#include <ctime>
#include <thread>

#include "symx/common/machine.h"
#include "symx/common/sha256.h"
#include "symx/common/text_util.h"

namespace symx {
namespace {

// set during static initialisation, before main: the process's start
const std::chrono::steady_clock::time_point kProcessStart = std::chrono::steady_clock::now();

std::vector<FileHash> HashFiles(const std::vector<std::string>& files) {
  std::vector<FileHash> out;
  for (const std::string& f : files) {
    bool seen = false;
    for (const FileHash& h : out) seen = seen || h.path == f;
    if (!seen) out.push_back({f, Sha256FileHex(f)});
  }
  return out;
}

std::string HashesJson(const std::vector<FileHash>& hashes, const std::string& indent) {
  if (hashes.empty()) return "{}";
  std::string out = "{\n";
  for (std::size_t i = 0; i < hashes.size(); ++i) {
    out += indent + "  " + JsonString(hashes[i].path) + ": " + JsonString(hashes[i].sha256) +
           (i + 1 < hashes.size() ? ",\n" : "\n");
  }
  return out + indent + "}";
}

}  // namespace

double SecondsSinceProcessStart() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - kProcessStart).count();
}

std::string UtcTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

Provenance MakeProvenance(const std::vector<std::string>& model_files,
                          const std::vector<std::string>& plugin_files, double evaluation_seconds) {
  Provenance p;
  p.version = SymxVersion();
  p.git_commit = SymxGitCommit();
  p.date = UtcTimestamp();
  p.cores = std::thread::hardware_concurrency();
  p.machine = ThisMachine();
  p.evaluation_seconds = evaluation_seconds;
  p.models = HashFiles(model_files);
  p.plugins = HashFiles(plugin_files);
  p.wall_seconds = SecondsSinceProcessStart();  // last: hashing is part of the run
  return p;
}

std::string ProvenanceJson(const Provenance& p, const std::string& indent) {
  const std::string in = indent + "  ";
  std::string out = "{\n";
  out += in + "\"symx_version\": " + JsonString(p.version) + ",\n";
  out += in + "\"git_commit\": " + JsonString(p.git_commit) + ",\n";
  out += in + "\"date_utc\": " + JsonString(p.date) + ",\n";
  out += in + "\"cores\": " + std::to_string(p.cores) + ",\n";
  out += in + "\"machine\": " + MachineJson(p.machine) + ",\n";
  out += in + "\"other_ranks\": [";
  for (std::size_t i = 0; i < p.other_ranks.size(); ++i) {
    const RankMachine& r = p.other_ranks[i];
    out += (i ? ",\n" : "\n") + in + "  {\"rank\": " + std::to_string(r.rank) + ", \"host\": " + JsonString(r.host) +
           ", \"machine\": " + MachineJson(r.machine) + "}";
  }
  out += (p.other_ranks.empty() ? "" : "\n" + in) + "],\n";
  out += in + "\"model_engines\": {\"native\": " + std::to_string(p.native_models) +
         ", \"torchscript\": " + std::to_string(p.torchscript_models) + "},\n";
  out += in + "\"model_numerics\": {\"exact\": " +
         std::to_string(p.native_models + p.torchscript_models - p.fast_models) +
         ", \"fast\": " + std::to_string(p.fast_models) + "},\n";
  out += in + "\"wall_seconds\": " + JsonNumber(p.wall_seconds) + ",\n";
  out += in + "\"evaluation_seconds\": " + JsonNumber(p.evaluation_seconds) + ",\n";
  out += in + "\"model_sha256\": " + HashesJson(p.models, in) + ",\n";
  out += in + "\"plugin_sha256\": " + HashesJson(p.plugins, in) + "\n";
  return out + indent + "}";
}

}  // namespace symx
