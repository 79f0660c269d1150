#include "symx/runtime/elf_check.h"

#include <elf.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace symx {
namespace {

#if defined(__x86_64__)
constexpr uint16_t kHostMachine = EM_X86_64;
constexpr const char* kHostMachineName = "x86-64";
#elif defined(__aarch64__)
constexpr uint16_t kHostMachine = EM_AARCH64;
constexpr const char* kHostMachineName = "aarch64";
#else
#error "symx plugins: add this machine's ELF e_machine here"
#endif

// [offset, offset + count * entry) lies inside a file of `size` bytes (no overflow)
bool Inside(uint64_t offset, uint64_t count, uint64_t entry, uint64_t size) {
  if (offset > size) return false;
  if (entry != 0 && count > (size - offset) / entry) return false;
  return true;
}

// copies a struct out of the buffer (no alignment assumptions); caller checked bounds
template <typename T>
T Read(const unsigned char* data, uint64_t offset) {
  T out;
  std::memcpy(&out, data + offset, sizeof(T));
  return out;
}

ElfReport Fail(ElfReport r, const std::string& problem) {
  r.ok = false;
  r.problem = problem;
  return r;
}

}  // namespace

ElfReport CheckElf(const unsigned char* data, size_t size, const char* entry_name) {
  ElfReport r;
  const std::string file = "the " + std::to_string(size) + "-byte file";
  if (size < SELFMAG || std::memcmp(data, ELFMAG, SELFMAG) != 0) return Fail(r, "no ELF header");
  r.is_elf = true;
  if (size < sizeof(Elf64_Ehdr)) return Fail(r, "ELF header past the end of " + file);
  if (data[EI_CLASS] != ELFCLASS64) return Fail(r, "not a 64-bit ELF file");
  if (data[EI_DATA] != ELFDATA2LSB) return Fail(r, "not a little-endian ELF file");
  const auto eh = Read<Elf64_Ehdr>(data, 0);
  if (eh.e_machine != kHostMachine) {
    return Fail(r, "built for ELF machine " + std::to_string(eh.e_machine) + ", this host is " +
                       kHostMachineName);
  }
  if (eh.e_type != ET_DYN) return Fail(r, "not a shared object (ELF type " + std::to_string(eh.e_type) + ")");

  // program headers: every loadable segment and the dynamic segment inside the file
  if (eh.e_phnum == 0) return Fail(r, "no program headers");
  if (eh.e_phentsize != sizeof(Elf64_Phdr)) return Fail(r, "unexpected program header size");
  if (!Inside(eh.e_phoff, eh.e_phnum, sizeof(Elf64_Phdr), size)) {
    return Fail(r, "program headers past the end of " + file);
  }
  bool has_dynamic = false;
  for (uint64_t i = 0; i < eh.e_phnum; ++i) {
    const auto ph = Read<Elf64_Phdr>(data, eh.e_phoff + i * sizeof(Elf64_Phdr));
    if (ph.p_type != PT_LOAD && ph.p_type != PT_DYNAMIC) continue;
    if (!Inside(ph.p_offset, ph.p_filesz, 1, size)) {
      return Fail(r, std::string(ph.p_type == PT_LOAD ? "a loadable segment" : "the dynamic segment") +
                         " past the end of " + file);
    }
    has_dynamic = has_dynamic || ph.p_type == PT_DYNAMIC;
  }
  if (!has_dynamic) return Fail(r, "no dynamic segment (a static executable?)");

  // section headers, the dynamic symbol table and its string table
  if (eh.e_shnum == 0) return Fail(r, "no section headers");
  if (eh.e_shentsize != sizeof(Elf64_Shdr)) return Fail(r, "unexpected section header size");
  if (!Inside(eh.e_shoff, eh.e_shnum, sizeof(Elf64_Shdr), size)) {
    return Fail(r, "section headers past the end of " + file);
  }
  bool has_dynsym = false;
  for (uint64_t i = 0; i < eh.e_shnum; ++i) {
    const auto sh = Read<Elf64_Shdr>(data, eh.e_shoff + i * sizeof(Elf64_Shdr));
    if (sh.sh_type == SHT_NOBITS || sh.sh_type == SHT_NULL) continue;
    if (!Inside(sh.sh_offset, sh.sh_size, 1, size)) {
      return Fail(r, "section " + std::to_string(i) + " past the end of " + file);
    }
    if (sh.sh_type != SHT_DYNSYM || has_dynsym) continue;
    has_dynsym = true;
    if (sh.sh_entsize != sizeof(Elf64_Sym)) return Fail(r, "unexpected dynamic symbol size");
    if (sh.sh_link == 0 || sh.sh_link >= eh.e_shnum) return Fail(r, "dynamic symbol table has no string table");
    const auto str = Read<Elf64_Shdr>(data, eh.e_shoff + uint64_t{sh.sh_link} * sizeof(Elf64_Shdr));
    if (str.sh_type != SHT_STRTAB) return Fail(r, "dynamic symbol table has no string table");
    if (!Inside(str.sh_offset, str.sh_size, 1, size)) {
      return Fail(r, "dynamic string table past the end of " + file);
    }
    const uint64_t want = std::strlen(entry_name);
    const uint64_t n_syms = sh.sh_size / sizeof(Elf64_Sym);
    for (uint64_t s = 0; s < n_syms; ++s) {
      const auto sym = Read<Elf64_Sym>(data, sh.sh_offset + s * sizeof(Elf64_Sym));
      if (sym.st_shndx == SHN_UNDEF) continue;  // imported, not defined here
      const unsigned bind = ELF64_ST_BIND(sym.st_info);
      if (bind != STB_GLOBAL && bind != STB_WEAK && bind != STB_GNU_UNIQUE) continue;
      // the name, with its NUL, inside the string table
      if (sym.st_name >= str.sh_size || str.sh_size - sym.st_name < want + 1) continue;
      const unsigned char* name = data + str.sh_offset + sym.st_name;
      if (std::memcmp(name, entry_name, want) != 0 || name[want] != '\0') continue;
      const unsigned type = ELF64_ST_TYPE(sym.st_info);
      r.entry = (type == STT_FUNC || type == STT_GNU_IFUNC) ? EntrySymbol::kFunction : EntrySymbol::kData;
      break;
    }
  }
  if (!has_dynsym) return Fail(r, "no dynamic symbol table");
  r.ok = true;
  return r;
}

ElfReport CheckElfFile(int fd, const char* entry_name, size_t max_bytes) {
  ElfReport r;
  struct stat st;
  if (::fstat(fd, &st) != 0) return Fail(r, std::string("cannot stat: ") + std::strerror(errno));
  if (st.st_size < 0 || static_cast<uint64_t>(st.st_size) > max_bytes) {
    return Fail(r, "larger than " + std::to_string(max_bytes >> 20) + " MiB");
  }
  std::vector<unsigned char> bytes(static_cast<size_t>(st.st_size));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Fail(r, std::string("cannot read: ") + std::strerror(errno));
    if (n == 0) break;  // shrank meanwhile: check what is there
    done += static_cast<size_t>(n);
  }
  bytes.resize(done);
  return CheckElf(bytes.data(), bytes.size(), entry_name);
}

}  // namespace symx
