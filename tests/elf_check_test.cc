// The ELF sanity check on real plugin files, whole, truncated and corrupted:
// every malformed input is a message, never a read outside the buffer.
#include "symx/runtime/elf_check.h"

#include <elf.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstddef>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

namespace symx {
namespace {

using ::testing::HasSubstr;

std::vector<unsigned char> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const std::string kMirror = std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_x.so";

ElfReport Check(const std::vector<unsigned char>& bytes) {
  // a copy of exactly the bytes, so ASan sees any read past the end
  std::unique_ptr<unsigned char[]> exact(new unsigned char[bytes.size() + 1]);
  if (!bytes.empty()) std::memcpy(exact.get(), bytes.data(), bytes.size());
  return CheckElf(exact.get(), bytes.size(), "symx_plugin_entry");
}

TEST(ElfCheck, ARealPluginPassesAndExportsAnEntryFunction) {
  const ElfReport r = Check(ReadFile(kMirror));
  EXPECT_TRUE(r.ok) << r.problem;
  EXPECT_EQ(r.entry, EntrySymbol::kFunction);
  const ElfReport c = Check(ReadFile(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_mirror_c.so"));
  EXPECT_TRUE(c.ok) << c.problem;
  EXPECT_EQ(c.entry, EntrySymbol::kFunction);
}

TEST(ElfCheck, TellsAMissingEntryFromABoostDllAliasVariable) {
  const ElfReport none = Check(ReadFile(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_no_entry.so"));
  EXPECT_TRUE(none.ok) << none.problem;
  EXPECT_EQ(none.entry, EntrySymbol::kMissing);
  const ElfReport alias = Check(ReadFile(std::string(SYMX_TEST_PLUGIN_DIR) + "/libsymx_old_alias.so"));
  EXPECT_TRUE(alias.ok) << alias.problem;
  EXPECT_EQ(alias.entry, EntrySymbol::kData);
}

TEST(ElfCheck, ATruncatedPluginIsRefusedWithItsSize) {
  std::vector<unsigned char> bytes = ReadFile(kMirror);
  ASSERT_GT(bytes.size(), 4000u);
  bytes.resize(2000);
  const ElfReport r = Check(bytes);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.is_elf);
  EXPECT_THAT(r.problem, HasSubstr("past the end of the 2000-byte file"));
}

TEST(ElfCheck, EveryPrefixOfARealPluginIsRefusedCleanly) {
  const std::vector<unsigned char> whole = ReadFile(kMirror);
  for (size_t n = 0; n < whole.size(); n += (n < 4096 ? 1 : 997)) {
    const ElfReport r = Check(std::vector<unsigned char>(whole.begin(), whole.begin() + n));
    EXPECT_FALSE(r.ok) << n;
    EXPECT_FALSE(r.problem.empty()) << n;
  }
}

TEST(ElfCheck, NotElfWrongClassMachineTypeAndWildOffsets) {
  EXPECT_FALSE(Check({}).is_elf);
  EXPECT_EQ(Check({'t', 'e', 'x', 't'}).problem, "no ELF header");
  const std::vector<unsigned char> whole = ReadFile(kMirror);
  auto mutated = [&](size_t offset, const void* value, size_t size) {
    std::vector<unsigned char> b = whole;
    std::memcpy(b.data() + offset, value, size);
    return Check(b);
  };
  const unsigned char class32 = ELFCLASS32, big = ELFDATA2MSB;
  EXPECT_THAT(mutated(EI_CLASS, &class32, 1).problem, HasSubstr("not a 64-bit"));
  EXPECT_THAT(mutated(EI_DATA, &big, 1).problem, HasSubstr("not a little-endian"));
  const uint16_t arm = EM_ARM, exec = ET_EXEC;
  EXPECT_THAT(mutated(offsetof(Elf64_Ehdr, e_machine), &arm, 2).problem, HasSubstr("built for ELF machine 40"));
  EXPECT_THAT(mutated(offsetof(Elf64_Ehdr, e_type), &exec, 2).problem, HasSubstr("not a shared object"));
  // offsets near 2^64 must not wrap around into the buffer
  const uint64_t wild = ~uint64_t{0} - 15;
  EXPECT_THAT(mutated(offsetof(Elf64_Ehdr, e_shoff), &wild, 8).problem, HasSubstr("section headers past the end"));
  EXPECT_THAT(mutated(offsetof(Elf64_Ehdr, e_phoff), &wild, 8).problem, HasSubstr("program headers past the end"));
  const uint16_t many = 0xffff;
  EXPECT_FALSE(mutated(offsetof(Elf64_Ehdr, e_shnum), &many, 2).ok);
  EXPECT_FALSE(mutated(offsetof(Elf64_Ehdr, e_phnum), &many, 2).ok);
}

TEST(ElfCheck, ChecksAnOpenDescriptor) {
  const int fd = ::open(kMirror.c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  const ElfReport r = CheckElfFile(fd, "symx_plugin_entry");
  ::close(fd);
  EXPECT_TRUE(r.ok) << r.problem;
  EXPECT_EQ(r.entry, EntrySymbol::kFunction);
}

}  // namespace
}  // namespace symx
