// Figures of a results folder (the paper's Fig. 2 and Fig. 3), drawn by
// scripts/plot_results.py with matplotlib from the folder's summary.json.
#pragma once

#include <string>

namespace symx {

// The plotting script: <exe>/../share/symx/plot_results.py (build and
// install trees alike). Empty if not found.
std::string PlotScriptPath();

// Runs python3 on the script; true on success. `message` says what was
// written or why nothing was.
bool DrawFigures(const std::string& results_dir, std::string* message);

}  // namespace symx
