#include "train_ranks.h"

#include <sstream>
#include <stdexcept>

namespace symx {
namespace {

// "KIND NAME_SIZE DATA_SIZE\n" NAME DATA, KIND f (a file) or l (a line)
void Put(std::string& out, char kind, const std::string& name, const std::string& data) {
  out += kind;
  out += " " + std::to_string(name.size()) + " " + std::to_string(data.size()) + "\n";
  out += name;
  out += data;
}

}  // namespace

std::string PackEnsembleFiles(const EnsembleFiles& files) {
  std::string out;
  for (const auto& [name, data] : files.files) Put(out, 'f', name, data);
  for (const auto& line : files.lines) Put(out, 'l', "", line);
  return out;
}

EnsembleFiles UnpackEnsembleFiles(const std::string& bytes) {
  EnsembleFiles files;
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t newline = bytes.find('\n', at);
    if (newline == std::string::npos) throw std::runtime_error("a malformed ensemble message");
    std::istringstream head(bytes.substr(at, newline - at));
    char kind = 0;
    std::size_t name_size = 0, data_size = 0;
    if (!(head >> kind >> name_size >> data_size) || (kind != 'f' && kind != 'l') ||
        name_size > bytes.size() - newline - 1 || data_size > bytes.size() - newline - 1 - name_size) {
      throw std::runtime_error("a malformed ensemble message");
    }
    std::string name = bytes.substr(newline + 1, name_size);
    std::string data = bytes.substr(newline + 1 + name_size, data_size);
    at = newline + 1 + name_size + data_size;
    if (kind == 'l') {
      files.lines.push_back(std::move(data));
      continue;
    }
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
        name.find('\0') != std::string::npos) {
      throw std::runtime_error("an ensemble message names the file '" + name + "' (expected a plain file name)");
    }
    files.files.emplace_back(std::move(name), std::move(data));
  }
  return files;
}

std::string SeedsText(const std::vector<uint64_t>& seeds) {
  std::string out;
  for (uint64_t seed : seeds) out += (out.empty() ? "" : " ") + std::to_string(seed);
  return out;
}

std::vector<uint64_t> ParseSeeds(const std::string& text) {
  // digits and spaces only: a stream reads "-1" as 2^64 - 1
  if (text.find_first_not_of("0123456789 ") != std::string::npos) {
    throw std::runtime_error("a malformed list of seeds: '" + text + "'");
  }
  std::istringstream in(text);
  std::vector<uint64_t> seeds;
  uint64_t seed = 0;
  while (in >> seed) seeds.push_back(seed);
  if (!in.eof() || seeds.empty()) throw std::runtime_error("a malformed list of seeds: '" + text + "'");
  return seeds;
}

}  // namespace symx
