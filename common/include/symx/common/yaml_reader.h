// Strict YAML into plain structs (in the manner of Drake's yaml_read_archive):
// every error names the file, the line, the YAML path and what was expected,
// and an unknown key is an error that lists the accepted keys.
//
//   YamlDocument doc = YamlDocument::Load("run.yaml");
//   YamlMap env(doc.root().Child("env"), {"task", "start", "episodes"});
//   int episodes = env.Get<int>("episodes", 100);
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "symx/common/text_util.h"

namespace symx {

// "file:line: yaml.path: message"
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A node together with where it came from (file and YAML path).
class YamlValue {
 public:
  YamlValue(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);

  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return *file_; }
  const std::string& path() const { return path_; }  // e.g. "policies.rotation.candidates[1]"
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }
  bool IsNull() const { return node_.IsNull(); }

  // Converts a scalar; fails with "expected <type>, got '<text>'".
  template <typename T>
  T As() const;
  // Elements of a sequence (fails unless this is one).
  std::vector<YamlValue> Items() const;
  // A scalar or a sequence of scalars, as a list.
  template <typename T>
  std::vector<T> AsList() const;
  // Keys and values of a map, in file order (fails unless this is one).
  std::vector<std::pair<std::string, YamlValue>> Entries() const;

  // Throws ConfigError at this node.
  [[noreturn]] void Fail(const std::string& message) const;
  // Fails if a map repeats a key (yaml-cpp keeps either silently).
  void CheckUniqueKeys() const;
  std::string Where() const;  // "file:line: path"

 private:
  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
};

// A map whose keys are checked against an accepted list at construction.
class YamlMap {
 public:
  YamlMap(const YamlValue& value, std::vector<std::string> accepted);

  bool Has(const std::string& key) const;
  // Required key: fails with "missing required key 'k' (accepted: ...)".
  YamlValue Child(const std::string& key) const;
  std::optional<YamlValue> Find(const std::string& key) const;
  template <typename T>
  T Get(const std::string& key) const {
    return Child(key).As<T>();
  }
  template <typename T>
  T Get(const std::string& key, T fallback) const {
    auto v = Find(key);
    return v ? v->As<T>() : fallback;
  }
  const YamlValue& value() const { return value_; }
  [[noreturn]] void Fail(const std::string& message) const { value_.Fail(message); }

 private:
  YamlValue value_;
  std::vector<std::string> accepted_;
};

// Bounds on what a config may ask of the reader (docs/configs.md).
constexpr uint64_t kMaxConfigBytes = 16ull << 20;  // 16 MiB, checked before parsing
constexpr size_t kYamlMaxDepth = 64;               // nesting levels of maps and lists
constexpr uint64_t kYamlMaxNodes = 1000000;        // nodes, aliases expanded

// A config file's text, at most kMaxConfigBytes: a larger regular file is
// refused before reading, anything else (a pipe, /dev/zero) is read only up to
// the bound. Throws ConfigError ("file: cannot open file", "...: larger than 16 MiB").
std::string ReadConfigText(const std::string& path);

// A parsed file. Load() fails with "file: cannot open" or
// "file:line: YAML syntax error: ..." as a ConfigError; so does Parse() for a
// second document, nesting deeper than kYamlMaxDepth or more than kYamlMaxNodes.
class YamlDocument {
 public:
  static YamlDocument Load(const std::string& path);
  static YamlDocument Parse(const std::string& text, const std::string& name);
  YamlValue root() const { return YamlValue(root_, file_, ""); }

 private:
  YAML::Node root_;
  std::shared_ptr<const std::string> file_;
};

}  // namespace symx
