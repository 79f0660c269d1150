// `symx import sb3`: runs the importer script (models/tools/sb3/import_sb3.py,
// installed at <prefix>/share/symx/sb3) with Debian's python3 through
// common/share_script.h, as the figures and learning curves are run. The
// script's stdout passes through; its stderr is collected and its last line
// becomes the one-line error.
#include <cstdio>
#include <string>
#include <vector>

#include "symx/runtime/commands.h"
#include "symx/common/share_script.h"
#include "symx/common/text_util.h"

namespace symx {

std::string Sb3ImportScriptPath() { return ShareScriptPath("sb3/import_sb3.py"); }

namespace {

constexpr const char* kPrefix = "symx import sb3: ";

int Fail(const std::string& message) {
  const std::string line = OneLine(message);
  std::fprintf(stderr, "%s%s\n", line.rfind(kPrefix, 0) == 0 ? "" : kPrefix, line.c_str());
  return 1;
}

}  // namespace

int ImportSb3Command(const ImportSb3Options& options) {
  const std::string script = Sb3ImportScriptPath();
  if (script.empty()) return Fail("import_sb3.py not found next to the symx binary (share/symx/sb3)");
  // -I: no PYTHONPATH or user site can replace the modules it imports; -B: no .pyc files
  std::vector<std::string> args = {"-I", "-B", script, options.model, "-o", options.output};
  if (!options.vecnormalize.empty()) {
    args.push_back("--vecnormalize");
    args.push_back(options.vecnormalize);
  }
  const PythonExit run = RunPython(args);
  if (run.ok()) return 0;
  if (!run.started) return Fail(run.error);
  if (run.signal != 0) return Fail(script + " was killed by signal " + std::to_string(run.signal));
  if (run.last_line.empty()) return Fail(script + " failed with no message");
  Fail(run.last_line);
  return run.exit_code == 2 ? 2 : 1;
}

}  // namespace symx
