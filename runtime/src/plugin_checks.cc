#include "symx/runtime/plugin_checks.h"

#include <cstdio>
#include <cstring>

namespace symx {

namespace {

// length of the well-formed UTF-8 sequence (of 2 to 4 bytes) at s, or 0
size_t Utf8SequenceLength(const unsigned char* s, size_t available) {
  size_t len = 0;
  unsigned min = 0;
  if ((s[0] & 0xE0) == 0xC0) {
    len = 2;
    min = 0x80;
  } else if ((s[0] & 0xF0) == 0xE0) {
    len = 3;
    min = 0x800;
  } else if ((s[0] & 0xF8) == 0xF0) {
    len = 4;
    min = 0x10000;
  } else {
    return 0;
  }
  if (len > available) return 0;
  unsigned code = s[0] & (0x7F >> len);
  for (size_t k = 1; k < len; ++k) {
    if ((s[k] & 0xC0) != 0x80) return 0;
    code = (code << 6) | (s[k] & 0x3F);
  }
  if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return 0;
  return len;
}

}  // namespace

std::string PluginText(const char* text, size_t max_len) {
  std::string out;
  if (text == nullptr) return out;
  const void* nul = std::memchr(text, '\0', max_len);
  const size_t n = nul ? static_cast<size_t>(static_cast<const char*>(nul) - text) : max_len;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n' || c == '\r' || c == '\t' || c == '\v' || c == '\f') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else if (c >= 0x80) {
      // a well-formed UTF-8 sequence stays; any other byte is shown as \xNN
      const size_t len = Utf8SequenceLength(reinterpret_cast<const unsigned char*>(text) + i, n - i);
      if (len > 0) {
        out.append(text + i, len);
        i += len - 1;
      } else {
        char hex[8];
        std::snprintf(hex, sizeof(hex), "\\x%02X", c);
        out += hex;
      }
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  size_t start = 0;
  while (start < out.size() && out[start] == ' ') ++start;
  return out.substr(start);
}

std::string CheckDescriptor(const symx_plugin* d, const std::string& expected_name, const std::string& path) {
  if (d == nullptr) return path + ": entry symbol '" SYMX_PLUGIN_ENTRY "' returned no descriptor";
  if (d->abi_version != SYMX_PLUGIN_ABI_VERSION) {
    return path + ": plugin ABI version " + std::to_string(d->abi_version) + ", this runtime speaks version " +
           std::to_string(SYMX_PLUGIN_ABI_VERSION) + " (rebuild the plugin against this SDK)";
  }
  if (d->struct_size != sizeof(symx_plugin)) {
    return path + ": plugin descriptor is " + std::to_string(d->struct_size) + " bytes, expected " +
           std::to_string(sizeof(symx_plugin)) + " (built against a mismatched plugin_abi.h)";
  }
  if (d->name == nullptr || expected_name != d->name) {
    return path + ": plugin calls itself '" + (d->name ? PluginText(d->name, 256) : std::string("(null)")) +
           "', expected '" + expected_name + "'";
  }
  if (d->create == nullptr || d->destroy == nullptr || d->transform_obs == nullptr ||
      d->transform_action == nullptr) {
    return path + ": plugin descriptor has a null function pointer";
  }
  return "";
}

}  // namespace symx
