#include "symx/runtime/yaml_reader.h"

#include <cmath>
#include <cstdint>
#include <set>

#include "symx/runtime/atomic_file.h"

namespace symx {
namespace {

template <typename T>
const char* TypeName();
template <>
const char* TypeName<int>() { return "an integer"; }
template <>
const char* TypeName<int64_t>() { return "an integer"; }
template <>
const char* TypeName<uint64_t>() { return "a non-negative integer"; }
template <>
const char* TypeName<double>() { return "a number"; }
template <>
const char* TypeName<float>() { return "a number"; }
template <>
const char* TypeName<bool>() { return "true or false"; }
template <>
const char* TypeName<std::string>() { return "a string"; }

}  // namespace

YamlValue::YamlValue(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string YamlValue::Where() const {
  std::string out = *file_;
  const YAML::Mark mark = node_.Mark();
  if (mark.line >= 0) out += ":" + std::to_string(mark.line + 1);
  out += ": ";
  out += path_.empty() ? "(top level)" : path_;
  return out;
}

void YamlValue::Fail(const std::string& message) const { throw ConfigError(Where() + ": " + message); }

template <typename T>
T YamlValue::As() const {
  if (!node_.IsScalar()) {
    Fail(std::string("expected ") + TypeName<T>() + ", got " +
         (node_.IsMap() ? "a map" : node_.IsSequence() ? "a list" : "nothing"));
  }
  if constexpr (std::is_same_v<T, std::string>) {
    return node_.Scalar();
  } else {
    T out{};
    if (!YAML::convert<T>::decode(node_, out)) {
      Fail(std::string("expected ") + TypeName<T>() + ", got '" + node_.Scalar() + "'");
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(out)) Fail("expected a finite number, got '" + node_.Scalar() + "'");
    }
    return out;
  }
}

template int YamlValue::As<int>() const;
template int64_t YamlValue::As<int64_t>() const;
template uint64_t YamlValue::As<uint64_t>() const;
template double YamlValue::As<double>() const;
template float YamlValue::As<float>() const;
template bool YamlValue::As<bool>() const;
template std::string YamlValue::As<std::string>() const;

std::vector<YamlValue> YamlValue::Items() const {
  if (!node_.IsSequence()) Fail("expected a list");
  std::vector<YamlValue> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  }
  return out;
}

template <typename T>
std::vector<T> YamlValue::AsList() const {
  std::vector<T> out;
  if (node_.IsScalar()) {
    out.push_back(As<T>());
  } else {
    for (const YamlValue& item : Items()) out.push_back(item.As<T>());
  }
  return out;
}

template std::vector<int> YamlValue::AsList<int>() const;
template std::vector<double> YamlValue::AsList<double>() const;
template std::vector<std::string> YamlValue::AsList<std::string>() const;
template std::vector<uint64_t> YamlValue::AsList<uint64_t>() const;

std::vector<std::pair<std::string, YamlValue>> YamlValue::Entries() const {
  if (!node_.IsMap()) Fail("expected a map");
  CheckUniqueKeys();
  std::vector<std::pair<std::string, YamlValue>> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    out.emplace_back(key, YamlValue(it->second, file_, path_.empty() ? key : path_ + "." + key));
  }
  return out;
}

void YamlValue::CheckUniqueKeys() const {
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!seen.insert(it->first.Scalar()).second) {
      YamlValue(it->first, file_, path_).Fail("key '" + it->first.Scalar() + "' appears twice");
    }
  }
}

YamlMap::YamlMap(const YamlValue& value, std::vector<std::string> accepted)
    : value_(value), accepted_(std::move(accepted)) {
  if (!value_.IsMap()) {
    value_.Fail("expected a map with keys " + JoinNames(accepted_));
  }
  value_.CheckUniqueKeys();
  for (auto it = value_.node().begin(); it != value_.node().end(); ++it) {
    const std::string key = it->first.Scalar();
    bool known = false;
    for (const auto& a : accepted_) known = known || a == key;
    if (!known) {
      YamlValue(it->first, std::make_shared<std::string>(value_.file()), value_.path())
          .Fail("unknown key '" + key + "' (accepted: " + JoinNames(accepted_) + ")");
    }
  }
}

bool YamlMap::Has(const std::string& key) const { return Find(key).has_value(); }

std::optional<YamlValue> YamlMap::Find(const std::string& key) const {
  const YAML::Node child = value_.node()[key];
  if (!child.IsDefined()) return std::nullopt;
  const std::string path = value_.path().empty() ? key : value_.path() + "." + key;
  return YamlValue(child, std::make_shared<std::string>(value_.file()), path);
}

YamlValue YamlMap::Child(const std::string& key) const {
  auto v = Find(key);
  if (!v) Fail("missing required key '" + key + "' (accepted: " + JoinNames(accepted_) + ")");
  return *v;
}

YamlDocument YamlDocument::Parse(const std::string& text, const std::string& name) {
  YamlDocument doc;
  doc.file_ = std::make_shared<std::string>(name);
  try {
    doc.root_ = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  return doc;
}

YamlDocument YamlDocument::Load(const std::string& path) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const std::runtime_error&) {
    throw ConfigError(path + ": cannot open file");
  }
  return Parse(text, path);
}

}  // namespace symx
