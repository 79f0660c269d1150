#include "symx/runtime/plugin_checks.h"

#include <cstring>

namespace symx {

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
    } else if (c >= 0x20 && c != 0x7f) {
      out += static_cast<char>(c);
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
