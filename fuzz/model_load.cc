// libFuzzer: bytes as a model file. ActorCriticModel::Load may only ever throw
// ModelError: any other exception or a crash inside LibTorch is a finding.
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "symx/runtime/model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = [] {
    symx::UseSingleThreadedTorch();
    char dir[] = "/tmp/symx_fuzz_model_XXXXXX";
    if (!::mkdtemp(dir)) std::abort();
    return std::string(dir) + "/m.pt";
  }();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0 || ::write(fd, data, size) != static_cast<ssize_t>(size) || ::close(fd) != 0) std::abort();
  try {
    auto model = symx::ActorCriticModel::Load(path, 15, 6);
  } catch (const symx::ModelError&) {
  }
  return 0;
}
