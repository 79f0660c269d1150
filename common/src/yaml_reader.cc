#include "symx/common/yaml_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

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
    // a NUL ("\0") would cut every file name and message made from the string
    if (node_.Scalar().find('\0') != std::string::npos) Fail("expected a string without NUL characters");
    return node_.Scalar();
  } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // decimal only: yaml-cpp reads "010" as octal 8 and "0x10" as 16 (YAML 1.2
    // and most readers give 10 for "010"), silently another number
    const std::string& text = node_.Scalar();
    const std::size_t digits = !text.empty() && (text[0] == '+' || text[0] == '-') ? 1 : 0;
    T out{};
    const char* begin = text.data() + (digits == 1 && text[0] == '+' ? 1 : 0);
    const char* end = text.data() + text.size();
    const auto [ptr, error] = std::from_chars(begin, end, out);
    if (error != std::errc() || ptr != end || text.size() == digits ||
        text.find_first_not_of("0123456789", digits) != std::string::npos) {
      Fail(std::string("expected ") + TypeName<T>() + ", got '" + text + "'");
    }
    if (text.size() > digits + 1 && text[digits] == '0') {
      Fail(std::string("expected ") + TypeName<T>() + " without a leading 0, got '" + text +
           "' (some YAML readers take it as octal)");
    }
    return out;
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
  CheckUniqueKeys();  // also checks that every key is a scalar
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
    if (!it->first.IsScalar()) {
      // `[a]: 1` or `{a: 1}: 2`: yaml-cpp allows it, Scalar() would give ''
      YamlValue(it->first, file_, path_)
          .Fail(std::string("a key must be a scalar (a name), got ") +
                (it->first.IsMap() ? "a map" : it->first.IsSequence() ? "a list" : "nothing"));
    }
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

namespace {

std::string At(const std::string& name, const YAML::Mark& mark) {
  return name + ":" + std::to_string(mark.line + 1) + ": ";
}

// A first, streaming pass over the parser's events, before any tree is built:
// one document only, nesting and size bounded. Aliases count as the nodes they
// stand for, so `[*a, *a, ...]` chains cannot blow up the reader's walks.
class BoundsCheck : public YAML::EventHandler {
 public:
  explicit BoundsCheck(const std::string& name) : name_(name) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      throw ConfigError(At(name_, mark) + "a second YAML document (after '---'): a config is one document");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { Leaf(mark, anchor); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    Leaf(mark, anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    const Size size = it == anchors_.end() ? Size{1, 0} : it->second;
    CheckDepth(mark, stack_.size() + size.height);
    Count(mark, size.nodes);
    Attach(size);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Open(mark, anchor);
  }
  void OnSequenceEnd() override { Close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    Open(mark, anchor);
  }
  void OnMapEnd() override { Close(); }

 private:
  struct Size {
    uint64_t nodes;   // with aliases expanded
    size_t height;    // levels of collections below and including this node
  };
  struct OpenNode {
    YAML::anchor_t anchor;
    Size size;
  };

  void CheckDepth(const YAML::Mark& mark, size_t depth) const {
    if (depth > kYamlMaxDepth) {
      throw ConfigError(At(name_, mark) + "nesting too deep (limit " + std::to_string(kYamlMaxDepth) + " levels)");
    }
  }
  // counts nodes as they arrive (an alias as all it stands for)
  void Count(const YAML::Mark& mark, uint64_t nodes) {
    total_ += nodes;
    if (total_ > kYamlMaxNodes) {
      throw ConfigError(At(name_, mark) + "too many YAML nodes (limit " + std::to_string(kYamlMaxNodes) +
                        ", an alias counted as the nodes it stands for)");
    }
  }
  // adds a finished node's size to the collection it is in
  void Attach(Size size) {
    if (stack_.empty()) return;
    stack_.back().size.nodes += size.nodes;
    stack_.back().size.height = std::max(stack_.back().size.height, size.height + 1);
  }
  void Leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor) anchors_[anchor] = Size{1, 0};
    Count(mark, 1);
    Attach(Size{1, 0});
  }
  void Open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    CheckDepth(mark, stack_.size() + 1);
    Count(mark, 1);
    stack_.push_back(OpenNode{anchor, Size{1, 1}});
  }
  void Close() {
    const OpenNode done = stack_.back();
    stack_.pop_back();
    if (done.anchor) anchors_[done.anchor] = done.size;
    Attach(done.size);
  }

  const std::string& name_;
  int documents_ = 0;
  uint64_t total_ = 0;
  std::vector<OpenNode> stack_;
  std::map<YAML::anchor_t, Size> anchors_;
};

}  // namespace

YamlDocument YamlDocument::Parse(const std::string& text, const std::string& name) {
  YamlDocument doc;
  doc.file_ = std::make_shared<std::string>(name);
  try {
    {
      std::istringstream in(text);
      YAML::Parser parser(in);
      BoundsCheck check(name);
      while (parser.HandleNextDocument(check)) {
      }
    }
    doc.root_ = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": YAML error: " + e.msg);
  }
  return doc;
}

std::string ReadConfigText(const std::string& path) {
  // O_NONBLOCK: opening a FIFO with no writer must not hang; cleared below
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    throw ConfigError(path + ": cannot open file" + (errno == ENOENT ? "" : std::string(": ") + std::strerror(errno)));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw ConfigError(path + ": cannot open file: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw ConfigError(path + ": is a folder, not a config file");
  const std::string limit = std::to_string(kMaxConfigBytes >> 20) + " MiB";
  if (S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) > kMaxConfigBytes) {
    throw ConfigError(path + ": config file is " + std::to_string(st.st_size) + " bytes, larger than " + limit);
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  // not a regular file (a pipe, /dev/zero): read at most the bound, plus one byte to notice more
  std::string text;
  char buf[65536];
  while (text.size() <= kMaxConfigBytes) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ConfigError(path + ": cannot read: " + std::strerror(errno));
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  if (text.size() > kMaxConfigBytes) throw ConfigError(path + ": config is larger than " + limit);
  return text;
}

YamlDocument YamlDocument::Load(const std::string& path) { return Parse(ReadConfigText(path), path); }

}  // namespace symx
