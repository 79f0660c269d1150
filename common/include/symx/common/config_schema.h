// One description of a config struct drives its YAML reader, its writers and
// its documentation (Drake's Serialize(Archive*) / Visit idiom). A schema is a
// function template over an archive:
//
//   template <typename Archive>
//   void VisitFoo(Archive& a, Foo& f) {
//     a.Constant("algorithm", "\"A2C\"", "not configurable");   // written, never read
//     a.Field("n_envs", f.n_envs, Within(1, 4096, "an env count from 1 to 4096"), "envs per model");
//     a.Field("normalize", f.normalize, AnyValue(), "running mean/std of the observations");
//   }
//
// and each archive below walks it: SchemaKeys (the accepted keys, for YamlMap),
// SchemaReader (strict YAML: type, range, file:line and path in every error),
// SchemaJsonWriter (a JSON object in schema order, values as fmt's "{}"),
// SchemaYamlWriter (the same into a YAML map: resolved configs),
// SchemaFingerprint ("|key=value" in schema order: job fingerprints) and
// SchemaTable (the Markdown table of docs: key, default, accepted values, meaning).
#pragma once

#include <fmt/format.h>

#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "symx/common/yaml_reader.h"

namespace symx {

// the values a field accepts: [low, high], and the words for it ("a discount in [0, 1]")
template <typename T>
struct Within {
  Within(T lo, T hi, const char* words) : low(lo), high(hi), expected(words) {}
  T low, high;
  const char* expected;
  bool Accepts(const T& x) const { return x >= low && x <= high; }
};
// (low, high), both excluded: "a confidence level between 0 and 1"
template <typename T>
struct Between {
  Between(T lo, T hi, const char* words) : low(lo), high(hi), expected(words) {}
  T low, high;
  const char* expected;
  bool Accepts(const T& x) const { return x > low && x < high; }
};
// one of a few words (a string field): "exact or fast"
struct OneOf {
  OneOf(std::vector<std::string> words, const char* text) : accepted(std::move(words)), expected(text) {}
  std::vector<std::string> accepted;
  const char* expected;
  bool Accepts(const std::string& x) const {
    for (const auto& w : accepted) {
      if (x == w) return true;
    }
    return false;
  }
};
// any value of the field's type (bool, a seed); `expected` words it for docs
struct AnyValue {
  const char* expected = nullptr;
  template <typename T>
  bool Accepts(const T&) const {
    return true;
  }
};

// How a field appears in JSON when not as "key": value (e.g. a width written
// as a layer list): the JSON key and the value's text.
template <typename T>
struct JsonAs {
  std::string key;
  std::function<std::string(const T&)> text;
};

class SchemaKeys {
 public:
  template <typename T, typename Check>
  void Field(const std::string& key, T&, const Check&, const char*, const JsonAs<T>* = nullptr) {
    keys.push_back(key);
  }
  void Constant(const std::string&, const std::string&, const char*) {}
  std::vector<std::string> keys;
};

// `first`, then the keys of a schema: visit(SchemaKeys&, T&) on a default T
// (e.g. a lambda calling VisitEnvFields), for YamlMap's accepted keys.
template <typename T, typename Visit>
std::vector<std::string> SchemaKeysOf(Visit visit, std::vector<std::string> first = {}) {
  SchemaKeys keys;
  T scratch;
  visit(keys, scratch);
  first.insert(first.end(), keys.keys.begin(), keys.keys.end());
  return first;
}

// Fields absent from the map keep the value they had (their default).
class SchemaReader {
 public:
  explicit SchemaReader(const YamlMap& map) : map_(map) {}
  template <typename T, typename Check>
  void Field(const std::string& key, T& value, const Check& check, const char*, const JsonAs<T>* = nullptr) {
    const auto v = map_.Find(key);
    if (!v) return;
    const T x = v->As<T>();
    if (!check.Accepts(x)) {
      if constexpr (std::is_same_v<T, std::string>) {
        v->Fail(fmt::format("expected {}, got '{}'", check.expected, x));  // '' shows an empty one
      } else {
        v->Fail(fmt::format("expected {}, got {}", check.expected, x));
      }
    }
    value = x;
  }
  void Constant(const std::string&, const std::string&, const char*) {}

 private:
  const YamlMap& map_;
};

class SchemaJsonWriter {
 public:
  template <typename T, typename Check>
  void Field(const std::string& key, T& value, const Check&, const char*, const JsonAs<T>* as = nullptr) {
    Add(as ? as->key : key, as ? as->text(value) : fmt::format("{}", value));
  }
  void Constant(const std::string& key, const std::string& json, const char*) { Add(key, json); }
  std::string Json() const { return "{" + body_ + "}"; }

 private:
  void Add(const std::string& key, const std::string& json) {
    body_ += (body_.empty() ? "\"" : ", \"") + key + "\": " + json;
  }
  std::string body_;
};

// Fields into the open map of a YAML::Emitter: numbers as fmt's "{}" (the
// shortest text that reads back to the same value), so a resolved config
// reads back to the same config.
class SchemaYamlWriter {
 public:
  explicit SchemaYamlWriter(YAML::Emitter& out) : out_(out) {}
  template <typename T, typename Check>
  void Field(const std::string& key, T& value, const Check&, const char*, const JsonAs<T>* = nullptr) {
    if constexpr (std::is_floating_point_v<T>) {
      out_ << YAML::Key << key << YAML::Value << fmt::format("{}", value);
    } else {
      out_ << YAML::Key << key << YAML::Value << value;
    }
  }
  void Constant(const std::string&, const std::string&, const char*) {}

 private:
  YAML::Emitter& out_;
};

// "|key=value" per field, in schema order: what a job fingerprint hashes
class SchemaFingerprint {
 public:
  template <typename T, typename Check>
  void Field(const std::string& key, T& value, const Check&, const char*, const JsonAs<T>* = nullptr) {
    text += "|" + key + "=" + fmt::format("{}", value);
  }
  void Constant(const std::string&, const std::string&, const char*) {}
  std::string text;
};

// | `key` | default | accepted | meaning |, for the fields only (constants are not keys)
class SchemaTable {
 public:
  explicit SchemaTable(std::string prefix = "") : prefix_(std::move(prefix)) {}
  template <typename T, typename Check>
  void Field(const std::string& key, T& value, const Check& check, const char* help,
             const JsonAs<T>* = nullptr) {
    rows_ += fmt::format("| `{}{}` | `{}` | {} | {} |\n", prefix_, key, value,
                         check.expected ? check.expected : "true or false", help);
  }
  void Constant(const std::string&, const std::string&, const char*) {}
  static std::string Header() { return "| key | default | accepted | meaning |\n|---|---|---|---|\n"; }
  const std::string& rows() const { return rows_; }

 private:
  std::string prefix_;
  std::string rows_;
};

}  // namespace symx
