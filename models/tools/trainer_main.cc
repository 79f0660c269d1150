// symx_trainer: the program behind `symx train` (cli/main.cc checks the
// command line and then runs this in its place, with exec). The trainer needs
// LibTorch; the symx executable does not link it, so that every other command
// starts without LibTorch's ~0.75 s of start-up (docs/performance.md).
//   symx_trainer --schema
//   symx_trainer CONFIG [--no-progress]
#include <cstdio>
#include <cstring>
#include <string>

#include "symx/common/paths.h"
#include "symx/models/train_command.h"
#include "symx/runtime/model.h"

int main(int argc, char** argv) {
  // what the trainer finds beside the symx binary (share/symx/learning_curves.py) it finds from
  // <prefix>/libexec/symx, as in the build tree: <prefix>/bin
  const std::string here = symx::ExecutableDir();
  if (!here.empty()) symx::SetExecutableDir(here + "/../../bin");
  if (argc == 2 && std::strcmp(argv[1], "--schema") == 0) return symx::PrintTrainSchema();
  const bool no_progress = argc == 3 && std::strcmp(argv[2], "--no-progress") == 0;
  if (argc != 2 && !no_progress) {
    std::fprintf(stderr, "symx_trainer: expected CONFIG [--no-progress] or --schema; run it as symx train\n");
    return 2;
  }
  symx::UseSingleThreadedTorch();
  return symx::RunTrainCommand(argv[1], !no_progress);
}
