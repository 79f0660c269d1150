// The Python scripts symx runs from <prefix>/share/symx (figures, learning
// curves, the SB3 importer): where they are, and running one with its failure
// in one line.
#pragma once

#include <string>
#include <vector>

namespace symx {

// <exe>/../share/symx/<name> (build and install trees alike); empty if not found.
std::string ShareScriptPath(const std::string& name);

// How a python3 run ended.
struct PythonExit {
  bool started = false;   // false: `error` says why it could not start
  int exit_code = -1;     // its exit status, when it exited
  int signal = 0;         // the signal that ended it, if one did
  std::string last_line;  // the last non-empty line it wrote to stderr, as one line
  std::string error;      // why it could not start
  bool ok() const { return started && exit_code == 0; }
};

// Runs Debian's /usr/bin/python3 (which has python3-matplotlib and
// python3-torch), else python3 on PATH, with `args` after the interpreter, and
// waits. Its stdout passes through (ours is flushed first); its stderr is
// collected for last_line.
PythonExit RunPython(const std::vector<std::string>& args);

// Runs python3 on `script` with `args`; true on exit status 0. On failure
// `error` is one line: the script's own last line on stderr, else how it ended.
bool RunPythonScript(const std::string& script, const std::vector<std::string>& args, std::string* error);

}  // namespace symx
