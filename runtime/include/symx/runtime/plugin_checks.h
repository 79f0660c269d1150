// The checks on a plugin's descriptor and on the text it hands the host,
// shared by the host (plugin_loader.cc) and the probe (tools/plugin_probe.cc)
// so both say the same thing. No LibTorch, no Boost.
#pragma once

#include <cstddef>
#include <string>

#include "symx/plugin_abi.h"

namespace symx {

// Plugin-supplied text as one printable line: reads at most max_len bytes
// (stops at a NUL), turns newlines and tabs into spaces, drops every other
// control character, trims. NULL gives "".
std::string PluginText(const char* text, size_t max_len = 4096);

// The descriptor checks in the host's order: present, ABI version, struct
// size, name == expected_name, no null function pointer. "" when it passes,
// else the one-line message (starting with path).
std::string CheckDescriptor(const symx_plugin* d, const std::string& expected_name, const std::string& path);

}  // namespace symx
