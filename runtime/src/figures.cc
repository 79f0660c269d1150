#include "symx/runtime/figures.h"

#include "symx/common/share_script.h"

namespace symx {

std::string PlotScriptPath() { return ShareScriptPath("plot_results.py"); }

std::vector<std::string> FigureFiles() {
  return {"fig2_success.png", "fig3_reward.png", "fig4_profile.png", "fig5_intervals.png"};
}

bool DrawFigures(const std::string& results_dir, std::string* message) {
  const std::string script = PlotScriptPath();
  if (script.empty()) {
    *message = "plot_results.py not found next to the symx binary (share/symx)";
    return false;
  }
  if (!RunPythonScript(script, {results_dir, "--quiet"}, message)) return false;
  *message = "fig2_success.png, fig3_reward.png, fig4_profile.png, fig5_intervals.png in " + results_dir;
  return true;
}

}  // namespace symx
