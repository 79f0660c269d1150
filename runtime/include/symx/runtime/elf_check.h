// A defensive look at a plugin file's bytes before anything of it enters a
// process: a truncated or corrupt .so must be a message, not a SIGBUS inside
// the dynamic loader. Plain C++ (no LibTorch, no exceptions): the fuzz target
// fuzz/plugin_elf.cc feeds it arbitrary bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace symx {

enum class EntrySymbol {
  kMissing,   // no defined dynamic symbol of that name
  kFunction,  // STT_FUNC (or STT_GNU_IFUNC): the ABI's entry point
  kData,      // STT_OBJECT etc.: e.g. an old Boost.DLL alias variable
};

struct ElfReport {
  bool ok = false;
  // set when !ok: "no ELF header" for a file that is not ELF at all, else a
  // phrase such as "section headers past the end of the 2000-byte file"
  std::string problem;
  bool is_elf = false;  // the 4 magic bytes are there
  EntrySymbol entry = EntrySymbol::kMissing;
};

// Checks that data[0, size) is a 64-bit little-endian ET_DYN ELF file for the
// host's machine whose program headers, loadable segments, section headers,
// dynamic segment and dynamic symbol/string tables all lie inside the file,
// and looks up the dynamic symbol `entry_name`. Never reads outside data.
ElfReport CheckElf(const unsigned char* data, size_t size, const char* entry_name);

// Reads the whole file behind fd (at most max_bytes) with pread and checks it.
// On a read error or an over-long file, problem says so.
ElfReport CheckElfFile(int fd, const char* entry_name, size_t max_bytes = size_t{1} << 30);

}  // namespace symx
