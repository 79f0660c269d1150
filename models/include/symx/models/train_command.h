// `symx train CONFIG.yaml`: trains A2C models as batched ensembles and writes
// each as its own TorchScript file with a JSON sidecar (and a training log
// CSV). The config schema is in docs/models.md.
#pragma once

#include <string>

namespace symx {

// Returns the exit status. Every bad input gives one line on stderr naming
// the file and key and what was expected, a non-zero status, and no partial
// output file. The progress display appears only when show_progress is set
// and stderr is a terminal.
int RunTrainCommand(const std::string& config_path, bool show_progress);

// `symx train --schema`: the `hyperparameters:` keys as the Markdown table of
// docs/models.md, from their one schema (models/src/hyperparameters.h).
int PrintTrainSchema();

}  // namespace symx
