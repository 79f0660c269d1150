#include "symx/models/sidecar_json.h"

#include <cstdint>
#include <stdexcept>

namespace symx {
namespace {

constexpr int kMaxDepth = 64;

class Reader {
 public:
  explicit Reader(const std::string& text) : t_(text) {}

  std::map<std::string, std::string> TopLevel() {
    std::map<std::string, std::string> out;
    Space();
    Expect('{');
    Space();
    if (Peek() == '}') {
      ++i_;
    } else {
      for (;;) {
        Space();
        const std::string key = String();
        Space();
        Expect(':');
        Space();
        if (Peek() == '"') {
          std::string value = String();
          if (!out.emplace(key, std::move(value)).second) Fail("a key not seen before ('" + key + "' again)");
        } else {
          if (out.count(key) != 0) Fail("a key not seen before ('" + key + "' again)");
          Value(1);
        }
        Space();
        if (Peek() == ',') {
          ++i_;
          continue;
        }
        Expect('}');
        break;
      }
    }
    Space();
    if (i_ != t_.size()) Fail("the end of the text after the object");
    return out;
  }

 private:
  [[noreturn]] void Fail(const std::string& expected) const {
    throw std::invalid_argument("offset " + std::to_string(i_) + ": expected " + expected);
  }
  char Peek() const { return i_ < t_.size() ? t_[i_] : '\0'; }
  void Expect(char c) {
    if (i_ >= t_.size() || t_[i_] != c) Fail(std::string("'") + c + "'");
    ++i_;
  }
  void Space() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\n' || t_[i_] == '\r' || t_[i_] == '\t')) ++i_;
  }

  void Value(int depth) {
    if (depth > kMaxDepth) Fail("at most 64 levels of nesting");
    const char c = Peek();
    if (c == '"') {
      String();
    } else if (c == '{' || c == '[') {
      const char close = c == '{' ? '}' : ']';
      ++i_;
      Space();
      if (Peek() == close) {
        ++i_;
        return;
      }
      for (;;) {
        Space();
        if (c == '{') {
          String();
          Space();
          Expect(':');
          Space();
        }
        Value(depth + 1);
        Space();
        if (Peek() == ',') {
          ++i_;
          continue;
        }
        Expect(close);
        return;
      }
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      Number();
    } else if (!Literal("true") && !Literal("false") && !Literal("null")) {
      Fail("a JSON value");
    }
  }

  bool Literal(const char* word) {
    const std::string w(word);
    if (t_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }

  void Digits() {
    if (!(Peek() >= '0' && Peek() <= '9')) Fail("a digit");
    while (Peek() >= '0' && Peek() <= '9') ++i_;
  }

  void Number() {
    if (Peek() == '-') ++i_;
    if (Peek() == '0') {
      ++i_;
    } else {
      Digits();
    }
    if (Peek() == '.') {
      ++i_;
      Digits();
    }
    if (Peek() == 'e' || Peek() == 'E') {
      ++i_;
      if (Peek() == '+' || Peek() == '-') ++i_;
      Digits();
    }
  }

  unsigned Hex4() {
    unsigned v = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = Peek();
      unsigned d;
      if (c >= '0' && c <= '9') {
        d = c - '0';
      } else if (c >= 'a' && c <= 'f') {
        d = c - 'a' + 10;
      } else if (c >= 'A' && c <= 'F') {
        d = c - 'A' + 10;
      } else {
        Fail("4 hex digits after \\u");
      }
      v = v * 16 + d;
      ++i_;
    }
    return v;
  }

  static void Utf8(uint32_t cp, std::string& out) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string String() {
    Expect('"');
    std::string out;
    for (;;) {
      if (i_ >= t_.size()) Fail("a closing '\"'");
      const char c = t_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) {
        --i_;
        Fail("no control character inside a string");
      }
      if (c != '\\') {
        out += c;
        continue;
      }
      const char e = Peek();
      ++i_;
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          uint32_t cp = Hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && t_.compare(i_, 2, "\\u") == 0) {
            i_ += 2;
            const unsigned low = Hex4();
            if (low < 0xDC00 || low >= 0xE000) Fail("a low surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          }
          Utf8(cp, out);
          break;
        }
        default:
          --i_;
          Fail("a JSON escape (\\\" \\\\ \\/ \\b \\f \\n \\r \\t \\u)");
      }
    }
  }

  const std::string& t_;
  size_t i_ = 0;
};

}  // namespace

std::map<std::string, std::string> JsonTopLevelStrings(const std::string& text) {
  return Reader(text).TopLevel();
}

}  // namespace symx
