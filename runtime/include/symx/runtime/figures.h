// Figures of a results folder (the paper's Fig. 2 and Fig. 3), drawn by
// scripts/plot_results.py with matplotlib from the folder's summary.json.
// The script writes each PNG atomically and reports a failure in one line.
#pragma once

#include <string>
#include <vector>

namespace symx {

// The plotting script: <exe>/../share/symx/plot_results.py (build and
// install trees alike). Empty if not found.
std::string PlotScriptPath();

// The files the script writes in a results folder.
std::vector<std::string> FigureFiles();

// Runs python3 on the script; true on success. `message` says what was
// written or, in one line, why nothing was (the script's own last line).
bool DrawFigures(const std::string& results_dir, std::string* message);

}  // namespace symx
