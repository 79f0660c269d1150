// symx_train CONFIG.yaml [--no-progress]: the trainer on its own (the same
// code as `symx train`).
#include <cstring>
#include <iostream>
#include <string>

#include "symx/models/train_command.h"
#include "symx/runtime/model.h"

int main(int argc, char** argv) {
  std::string config;
  bool progress = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-progress") == 0) {
      progress = false;
    } else if (std::strcmp(argv[i], "-h") == 0 || std::strcmp(argv[i], "--help") == 0) {
      std::cout << "usage: symx_train CONFIG.yaml [--no-progress]\n";
      return 0;
    } else if (config.empty()) {
      config = argv[i];
    } else {
      std::cerr << "error: unexpected argument '" << argv[i] << "' (usage: symx_train CONFIG.yaml [--no-progress])\n";
      return 2;
    }
  }
  if (config.empty()) {
    std::cerr << "error: missing CONFIG.yaml (usage: symx_train CONFIG.yaml [--no-progress])\n";
    return 2;
  }
  symx::UseSingleThreadedTorch();
  return symx::RunTrainCommand(config, progress);
}
