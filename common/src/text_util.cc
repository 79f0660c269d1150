#include "symx/common/text_util.h"

#include <cctype>
#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace symx {

std::string JoinNames(const std::vector<std::string>& names, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) out += separator;
    out += names[i];
  }
  return out;
}

std::string OneLine(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '\n' || ch == '\r' || ch == '\t' || ch == '\v' || ch == '\f') ch = ' ';
    const unsigned char c = static_cast<unsigned char>(ch);
    if (ch == ' ' && (out.empty() || out.back() == ' ')) continue;
    if (c < 0x20 || c == 0x7f) {
      // other control characters (NUL, terminal escapes) are shown, not sent to the terminal
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
      continue;
    }
    out += ch;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string Fnv1aHex(const std::string& text) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned char>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::optional<double> ParseDouble(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  if (errno == ERANGE && std::abs(value) > DBL_MIN) return std::nullopt;  // overflow; underflow is a number
  return value;
}

std::string FormatG(double value, int digits) {
  char buf[64];
  if (std::isfinite(value)) {
    const auto r = std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::general, digits);
    if (r.ec == std::errc()) return std::string(buf, r.ptr);
  }
  std::snprintf(buf, sizeof(buf), "%.*g", digits, value);
  return buf;
}

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  return FormatG(value, 10);
}

}  // namespace symx
