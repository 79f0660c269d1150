// `symx landscape CONFIG --model NAME --symmetry S -o landscape.png`
// (docs/render.md): the critic's V(o), V(g.o) and V(g.o) - V(o) over a grid
// of goals in a plane of the task's goal set, the rest of the state fixed
// (WidowX: a horizontal slice at height z, the arm at its start pose; the
// reacher: its target disk, the arm at q = 0 at rest; point_mass: its goal
// box, the point at the centre). g is a symmetry of the config, applied
// through the same plugin host as symx run. C++ computes the grid and writes
// OUT.csv and OUT.json beside the PNG; scripts/plot_landscape.py draws it.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "symx/envs/task.h"
#include "symx/runtime/model.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"

namespace symx {

struct LandscapeOptions {
  std::string model;     // as symx render's --model
  std::string symmetry;  // a plugin of the config, a chain "a+b", or a policy with one candidate
  std::string output;    // OUT.png; OUT.csv and OUT.json beside it
  int grid = 41;         // N x N goals
  std::optional<double> z;  // WidowX: the slice's height (default: the goal box's middle)
};

// The plane of goals a landscape sweeps, and the state it puts the task in
// for each goal.
struct GoalSlice {
  std::string x_label, y_label;  // "goal x (m)"
  double x_low = 0, x_high = 0, y_low = 0, y_high = 0;
  std::string fixed;             // what stays fixed, for the figure: "z = 0.325 m, arm at its start pose"
  std::optional<double> z;       // the slice's height, where the task has one
  // The state vector for goal (x, y); false if the goal is outside the
  // task's goal set (the reacher's disk).
  std::function<bool(double x, double y, double* state)> state;
};

// The task's goal slice; throws ConfigError naming --z or the task (the
// pendulum has no goal).
GoalSlice GoalSliceOf(const Task& task, const std::optional<double>& z);

// --symmetry S as a candidate (identity excluded): a plugin of the config, a
// chain "a+b" of them, or a policy of the config with exactly one candidate.
// Throws ConfigError naming S and what the config has.
Candidate ResolveSymmetry(const RunConfig& config, const SymmetrySet& symmetries, const std::string& name);

struct Landscape {
  int n = 0;                           // n x n cells, row-major: y index outer, x inner
  std::vector<double> x, y;            // n each: the grid's coordinates
  std::vector<unsigned char> inside;   // per cell: the goal is in the task's goal set
  std::vector<float> v, v_g;           // per cell: V(o), V(g.o) (NaN outside)
};

// Builds each cell's observation through the task's TaskBatch (SetState,
// observations()), its view through the candidate's chain, and evaluates the
// critic on all of them in one batched call.
Landscape ComputeLandscape(const ActorCriticModel& model, const Candidate& g, const Task& task,
                           const GoalSlice& slice, int n);

// x,y,inside,v,v_g,gap (gap = v_g - v), one row per cell in Landscape's order
std::string LandscapeCsv(const Landscape& landscape);

int LandscapeCommand(const std::string& config_path, const LandscapeOptions& options);

}  // namespace symx
