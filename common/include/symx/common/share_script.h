// The Python scripts symx runs from <prefix>/share/symx (figures, learning
// curves): where they are, and running one with its failure in one line.
#pragma once

#include <string>
#include <vector>

namespace symx {

// <exe>/../share/symx/<name> (build and install trees alike); empty if not found.
std::string ShareScriptPath(const std::string& name);

// Runs python3 on `script` with `args` and waits; true on exit status 0. On
// failure `error` is one line: the script's own last line on stderr, else how
// it ended. Debian's /usr/bin/python3 (which has python3-matplotlib) is
// preferred over any other python3 on PATH.
bool RunPythonScript(const std::string& script, const std::vector<std::string>& args, std::string* error);

}  // namespace symx
