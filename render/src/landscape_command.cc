#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "symx/common/atomic_file.h"
#include "symx/common/share_script.h"
#include "symx/common/text_util.h"
#include "symx/render/landscape.h"
#include "symx/render/render_command.h"  // ResolveModel

namespace symx {
namespace fs = std::filesystem;

namespace {

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

struct Summary {
  int inside = 0, g_wins = 0;
  double min_gap = 0, max_gap = 0, mean_gap = 0;
};

Summary Summarise(const Landscape& l) {
  Summary s;
  double sum = 0;
  for (std::size_t c = 0; c < l.v.size(); ++c) {
    if (!l.inside[c]) continue;
    const double gap = static_cast<double>(l.v_g[c]) - l.v[c];
    s.min_gap = s.inside == 0 ? gap : std::min(s.min_gap, gap);
    s.max_gap = s.inside == 0 ? gap : std::max(s.max_gap, gap);
    sum += gap;
    s.g_wins += l.v_g[c] > l.v[c];  // the policy takes the identity on ties
    ++s.inside;
  }
  s.mean_gap = s.inside > 0 ? sum / s.inside : 0.0;
  return s;
}

std::string Json(const RunConfig& config, const std::string& model, Numerics numerics, const Candidate& g,
                 const GoalSlice& slice, const Landscape& l, const Summary& s, const std::string& csv_name) {
  std::string j = "{\n";
  const auto add = [&j](const std::string& key, const std::string& json, bool last = false) {
    j += "  " + JsonString(key) + ": " + json + (last ? "\n" : ",\n");
  };
  add("task", JsonString(config.env.task->spec().name));
  add("config", JsonString(config.file));
  add("model", JsonString(model));
  add("numerics", JsonString(NumericsName(numerics)));  // what the critic computed (model.h)
  add("symmetry", JsonString(g.label));
  add("fixed", JsonString(slice.fixed));
  add("x_label", JsonString(slice.x_label));
  add("y_label", JsonString(slice.y_label));
  add("x_range", "[" + Number(slice.x_low) + ", " + Number(slice.x_high) + "]");
  add("y_range", "[" + Number(slice.y_low) + ", " + Number(slice.y_high) + "]");
  add("z", slice.z ? Number(*slice.z) : "null");
  add("grid", std::to_string(l.n));
  add("cells_inside", std::to_string(s.inside));
  add("g_wins", std::to_string(s.g_wins));
  add("gap_min", Number(s.min_gap));
  add("gap_max", Number(s.max_gap));
  add("gap_mean", Number(s.mean_gap));
  add("csv", JsonString(csv_name), true);
  return j + "}\n";
}

bool EndsWithPng(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

}  // namespace

int LandscapeCommand(const std::string& config_path, const LandscapeOptions& options) {
  try {
    if (!EndsWithPng(options.output)) {
      throw ConfigError("-o " + options.output + ": expected an output ending in .png (the data go beside it as .csv and .json)");
    }
    const fs::path parent = fs::absolute(options.output).parent_path();
    if (!fs::is_directory(parent)) {
      throw ConfigError("-o " + options.output + ": the folder " + parent.string() + " does not exist");
    }
    const std::string script = ShareScriptPath("plot_landscape.py");
    if (script.empty()) throw ConfigError("plot_landscape.py not found next to the symx binary (share/symx)");
    const RunConfig config = LoadRunConfig(config_path);
    const Task& task = *config.env.task;
    const TaskSpec& spec = task.spec();
    const GoalSlice slice = GoalSliceOf(task, options.z);  // refuses before anything is loaded
    const std::string model_file = ResolveModel(config, options.model);
    UseSingleThreadedTorch();
    Numerics numerics = Numerics::kExact;
    ParseNumerics(config.numerics, &numerics);  // checked when read; the critic symx run would compute
    const auto model =
        ActorCriticModel::Load(model_file, spec.obs_dim, spec.act_dim, spec.name, ModelEngine::kAuto, numerics);
    const SymmetrySet symmetries = SymmetrySet::Load(config, spec.obs_dim, spec.act_dim);
    const Candidate g = ResolveSymmetry(config, symmetries, options.symmetry);
    const Landscape landscape = ComputeLandscape(*model, g, task, slice, options.grid);
    const Summary summary = Summarise(landscape);
    if (summary.inside == 0) {
      throw ConfigError("--grid " + std::to_string(options.grid) + ": no goal of the grid lies in " + spec.name +
                        "'s goal set (" + slice.fixed + "); take a larger --grid");
    }

    const fs::path png(options.output);
    fs::path csv = png, json = png;
    csv.replace_extension(".csv");
    json.replace_extension(".json");
    {
      FileSet files;  // the grid and its description land together, or neither
      files.Add(csv.string(), LandscapeCsv(landscape));
      files.Add(json.string(), Json(config, model_file, model->numerics(), g, slice, landscape, summary, csv.filename().string()));
      files.Commit();
    }
    std::string error;
    if (!RunPythonScript(script, {json.string(), png.string()}, &error)) throw ConfigError(error);
    std::printf("symx landscape: %s, %s, %s over %dx%d goals (%s): %s wins at %d of %d, gap V(g.o) - V(o) in [%.4g, %.4g]; wrote %s\n",
                spec.name.c_str(), fs::path(model_file).stem().c_str(), g.label.c_str(), options.grid, options.grid,
                slice.fixed.c_str(), g.label.c_str(), summary.g_wins, summary.inside, summary.min_gap,
                summary.max_gap, options.output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx landscape: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
