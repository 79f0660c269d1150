// libFuzzer target for the plugin ELF sanity check (runtime/src/elf_check.cc):
// any bytes must give a verdict, never a read outside the buffer.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>

#include "symx/runtime/elf_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // an exact-size copy, so ASan catches a read one past the end
  std::unique_ptr<unsigned char[]> copy(new unsigned char[size == 0 ? 1 : size]);
  if (size != 0) std::memcpy(copy.get(), data, size);
  const symx::ElfReport r = symx::CheckElf(copy.get(), size, "symx_plugin_entry");
  if (r.ok == !r.problem.empty()) __builtin_trap();  // a verdict is either ok or a reason
  return 0;
}
