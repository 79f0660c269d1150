// symx: the command-line front end. Subcommands live in commands.h.
// Usage errors are one line and exit status 2; they point to the
// subcommand's --help.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "symx/render/landscape.h"
#include "symx/render/render_command.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/model.h"
#include "symx/runtime/run_config.h"
#include "symx/common/cpu_isa.h"
#include "symx/common/paths.h"
#include "symx/common/text_util.h"

#ifndef SYMX_VERSION
#define SYMX_VERSION "unknown"
#endif

namespace {

constexpr int kUsage = 2;

// "symx: message (see symx run --help)" on one line
int UsageError(const std::string& message, const std::string& subcommand) {
  std::fprintf(stderr, "symx: %s (see symx%s --help)\n", symx::OneLine(message).c_str(),
               subcommand.empty() ? "" : (" " + subcommand).c_str());
  return kUsage;
}

// An integer option in [low, high]: CLI11's Range says "Value abc not in range"
// for a non-number; this says what is expected.
CLI::Validator IntegerIn(long long low, long long high) {
  const std::string expected = "expects an integer " + std::to_string(low) + ".." + std::to_string(high);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        long long value = 0;
        std::size_t used = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || value < low || value > high) {
          return expected + ", got '" + text + "'";
        }
        return "";
      },
      "INT in [" + std::to_string(low) + " - " + std::to_string(high) + "]");
}

// A number option in [low, high]: CLI11's Range lets NaN through (every
// comparison with it is false) and says "Value abc not in range".
CLI::Validator NumberIn(double low, double high, const std::string& shown) {
  const std::string expected = "expects a number " + shown + ", got '";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0;
        std::size_t used = 0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !(value >= low && value <= high)) return expected + text + "'";
        return "";
      },
      "NUMBER in " + shown);
}

// A seed: decimal digits only. CLI11 reads "-1" as 2^64 - 1 and a number past
// 2^64 - 1 as 2^64 - 1, silently another seed.
CLI::Validator Seed() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        bool ok = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
        if (ok) {
          try {
            (void)std::stoull(text);
          } catch (const std::exception&) {
            ok = false;
          }
        }
        return ok ? "" : "expects an integer 0..18446744073709551615, got '" + text + "'";
      },
      "UINT64");
}

// `symx train ...` continues as the trainer (models/tools/trainer_main.cc), a
// program of its own because it needs LibTorch, which symx does not link. Only
// returns if it cannot be run.
int RunTrainer(const std::vector<std::string>& args) {
  const std::string bin = symx::ExecutableDir();
  const std::string trainer =
      (std::filesystem::path(bin.empty() ? "." : bin) / ".." / "libexec" / "symx" / "symx_trainer").lexically_normal();
  std::vector<char*> argv{const_cast<char*>(trainer.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  ::execv(trainer.c_str(), argv.data());
  std::fprintf(stderr, "symx train: cannot run the trainer %s: %s (reinstall symx)\n", trainer.c_str(),
               std::strerror(errno));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"symx: symmetry exploitation for trained actor-critic policies", "symx"};
  app.set_version_flag("--version", std::string("symx ") + SYMX_VERSION);
  app.require_subcommand(0, 1);

  std::string config;
  symx::RunOptions run_options;
  bool no_progress = false, no_figures = false;
  auto* run = app.add_subcommand("run", "evaluate models under the policies of a run config");
  run->add_option("config", config, "run config (YAML)")->required();
  run->add_option("-o,--output", run_options.output, "results folder (overrides the config)");
  run->add_option("-j,--threads", run_options.threads, "worker threads (overrides the config)")
      ->check(IntegerIn(1, symx::kMaxThreads));
  run->add_flag("--fresh", run_options.fresh, "recompute jobs an earlier run finished");
  run->add_option("--policy", run_options.policies, "run only this policy (repeatable)");
  run->add_option("-n,--episodes", run_options.episodes, "episodes per model and policy (overrides env.episodes)")
      ->check(IntegerIn(1, symx::kMaxEpisodes));
  run->add_option("--seed", run_options.seed, "run seed (overrides env.seed): episode k uses stream (seed, k)")
      ->check([](const std::string& text) {  // CLI11 would wrap -1 to 2^64 - 1
        return !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos
                   ? std::string()
                   : "expected a non-negative integer, got '" + text + "'";
      });
  run->add_option("--numerics", run_options.numerics,
                  "the native engine's tanh (overrides numerics): exact (LibTorch's bits) or fast (Eigen's)")
      ->check(CLI::IsMember({"exact", "fast"}));
  run->add_flag("--no-progress", no_progress, "no progress line");
  run->add_flag("--no-figures", no_figures, "do not draw figures");

  std::string plugins_config;
  auto* plugins = app.add_subcommand("plugins", "list plugin libraries found (and those a config declares)");
  plugins->add_option("config", plugins_config, "run config (YAML)");

  auto* tasks = app.add_subcommand("tasks", "list the tasks, their config keys and plugin presets");

  std::string verify_config, verify_only;
  symx::VerifyOptions verify_options;
  auto* verify = app.add_subcommand("verify", "check that declared plugins are symmetries of the environment");
  verify->add_option("config", verify_config, "config declaring the plugins (YAML)")->required();
  verify->add_option("--plugin", verify_only, "only this plugin or composition (e.g. rotate_base+reflect_y)");
  verify->add_option("--states", verify_options.states, "interior states sampled")->check(IntegerIn(1, 100000000));
  verify->add_option("--steps", verify_options.steps, "consecutive steps from each state (dynamics; default 1)")
      ->check(IntegerIn(1, symx::kMaxVerifySteps));
  verify->add_option("--clip-states", verify_options.clip_states, "states sampled near the joint clip")
      ->check(IntegerIn(0, 100000000));
  verify->add_option("--tolerance", verify_options.tolerance, "max abs residual per index")
      ->check(NumberIn(1e-12, 1e6, "1e-12..1e6"));
  verify->add_option("--seed", verify_options.seed, "seed of the sampled states")->check(Seed());
  verify->add_flag("--json", verify_options.json, "report as one JSON object on stdout (docs/verify.md)");
  verify->add_flag("--require-in-distribution", verify_options.judge_distribution,
                   "views outside the task's distribution fail (default: reported as a warning)");
  verify->add_option("--model", verify_options.model, "also check the states this model's base policy visits (.pt)");
  verify->add_option("--model-episodes", verify_options.model_episodes, "episodes rolled out with --model")
      ->check(IntegerIn(1, 1000));
  verify->add_flag("--isolate", verify_options.isolate, "run every plugin in a child process: a crash there is an error naming it (docs/isolation.md)");
  verify->add_option("-j,--threads", verify_options.threads, "transforms checked at once (overrides the config's threads)")
      ->check(IntegerIn(1, symx::kMaxThreads));
  bool verify_no_progress = false;
  verify->add_flag("--no-progress", verify_no_progress, "no progress line");

  std::string discover_config;
  auto* discover = app.add_subcommand("discover", "search signed permutations and rotations that verify accepts as symmetries");
  discover->add_option("config", discover_config, "config naming the task (env:), its verify: and discover: sections (YAML)")
      ->required();

  std::string train_config;
  bool train_no_progress = false, train_schema = false;
  auto* train = app.add_subcommand("train", "train A2C models and export them as TorchScript");
  train->add_option("config", train_config, "training config (YAML)");
  train->add_flag("--no-progress", train_no_progress, "no progress display");
  train->add_flag("--schema", train_schema, "print the hyperparameters' table (docs/models.md) and exit");

  // symx render (render/, docs/render.md)
  std::string render_config, render_camera, render_size, render_gl;
  symx::RenderOptions render_options;
  bool render_no_progress = false;
  auto* render = app.add_subcommand("render", "render an episode under each policy side by side (MuJoCo, headless)");
  render->add_option("config", render_config, "run config (YAML)")->required();
  render->add_option("--model", render_options.model, "SET/NAME of a model in the config (or a .pt file)")->required();
  render->add_option("--policy", render_options.policies, "a policy of the config, one panel each (repeatable)")->required();
  render->add_option("--episode", render_options.episode, "episode index, as in symx run")->check(IntegerIn(0, symx::kMaxEpisodes - 1));
  render->add_option("-o,--output", render_options.output, "OUT.png (film strip), OUT.gif or OUT.mp4")->required();
  render->add_option("--camera", render_camera, "AZIMUTH,ELEVATION,DISTANCE (degrees, degrees, m; default: the task's camera)");
  render->add_option("--size", render_size, "WxH of one panel (default 320x240)");
  render->add_option("--fps", render_options.fps, "frames per second of .gif/.mp4")->check(IntegerIn(1, 120));
  render->add_option("--every", render_options.every, "film strip: every n-th frame")->check(IntegerIn(1, 1000));
  render->add_flag("--ghost", render_options.ghost, "also draw the winning view's arm and goal, translucent");
  render->add_flag("--no-progress", render_no_progress, "no progress line");
  auto* render_gl_option = render->add_option("--gl", render_gl, "osmesa, egl or auto (EGL, else OSMesa); default: MUJOCO_GL, else osmesa");

  // symx landscape (render/src/landscape*.cc, docs/render.md)
  std::string landscape_config;
  symx::LandscapeOptions landscape_options;
  double landscape_z = 0;
  auto* landscape = app.add_subcommand("landscape", "the critic's V(o), V(g.o) and their gap over a grid of goals (heat maps)");
  landscape->add_option("config", landscape_config, "run config (YAML)")->required();
  landscape->add_option("--model", landscape_options.model, "SET/NAME of a model in the config (or a .pt file)")->required();
  landscape->add_option("--symmetry", landscape_options.symmetry, "g: a plugin of the config, a chain a+b, or a one-candidate policy")->required();
  landscape->add_option("-o,--output", landscape_options.output, "OUT.png (OUT.csv and OUT.json beside it)")->required();
  landscape->add_option("--grid", landscape_options.grid, "N x N goals (default 41)")->check(IntegerIn(2, 401));
  auto* landscape_z_option = landscape->add_option("--z", landscape_z, "widowx_reach: the slice's height, m (default: the goal box's middle)");

  // symx import sb3 (models/tools/sb3, docs/models.md)
  symx::ImportSb3Options import_options;
  auto* import = app.add_subcommand("import", "convert a model file of another library into symx's model contract");
  import->require_subcommand(1, 1);
  auto* import_sb3 = import->add_subcommand("sb3", "a Stable-Baselines3 .zip (A2C, PPO, SAC, TD3, DDPG) as TorchScript + JSON sidecar");
  import_sb3->add_option("model", import_options.model, "SB3 model .zip")->required();
  import_sb3->add_option("--vecnormalize", import_options.vecnormalize, "VecNormalize pickle (vecnormalize.pkl)");
  import_sb3->add_option("-o,--output", import_options.output, "OUT.pt (sidecar OUT.json beside it)")->required();
  // symx compare (compare_command.cc, docs/statistics.md)
  std::string compare_a, compare_b;
  symx::CompareOptions compare_options;
  auto* compare = app.add_subcommand("compare", "compare two results folders of symx run (B - A, paired by model and episode; unpaired by model when no model file is common)");
  compare->add_option("results_a", compare_a, "results folder A")->required();
  compare->add_option("results_b", compare_b, "results folder B")->required();
  compare->add_option("--policy", compare_options.policies, "compare only this policy (repeatable)");
  compare->add_flag("--json", compare_options.json, "one JSON object on stdout");

  // the subcommand is the first argument: unknown ones and `help [subcommand]`
  // are answered here, before CLI11 (which says only "A subcommand is required")
  std::vector<std::string> names = {"run", "verify", "discover", "plugins", "tasks", "train", "render", "landscape"};  // workflow order
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (std::find(names.begin(), names.end(), sub->get_name()) == names.end()) names.push_back(sub->get_name());
  }
  const std::string have = "(have: " + symx::JoinNames(names) + ")";
  const std::string first = argc > 1 ? argv[1] : "";
  auto known = [&](const std::string& name) {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == name) return true;
    }
    return false;
  };
  if (argc < 2) return UsageError("a subcommand is required " + have, "");
  if (first == "help") {
    if (argc == 2) {
      std::printf("%s", app.help().c_str());
      return 0;
    }
    if (argc == 3 && known(argv[2])) {
      std::printf("%s", app.get_subcommand(argv[2])->help("symx").c_str());
      return 0;
    }
    return UsageError(argc == 3 ? "unknown subcommand '" + std::string(argv[2]) + "' " + have
                                : "help takes at most one subcommand",
                      "");
  }
  if (!first.empty() && first[0] != '-' && !known(first)) {
    return UsageError("unknown subcommand '" + first + "' " + have, "");
  }
  std::string subcommand = known(first) ? first : "";
  if (first == "import") {  // a nested subcommand: symx import FORMAT
    const std::string format = argc > 2 ? argv[2] : "";
    if (format == "sb3") {
      subcommand = "import sb3";
    } else if (format.empty() || format[0] != '-') {
      return UsageError(format.empty() ? "import: expected a model format (have: sb3)"
                                       : "import: unknown model format '" + format + "' (have: sb3)",
                        "import");
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return UsageError(e.what(), subcommand);
  }
  if (subcommand.empty()) return UsageError("a subcommand is required " + have, "");
  // an instruction-set cap for symx's kernels (symx/common/cpu_isa.h): a typo would otherwise cap nothing
  if (std::string isa_error; !symx::cpu_isa::CapEnvironmentIsKnown(&isa_error)) {
    std::fprintf(stderr, "symx: %s\n", symx::OneLine(isa_error).c_str());
    return kUsage;
  }
  if (*run) {
    // checked here, before the run starts: the policy list must name each policy once
    std::set<std::string> seen;
    for (const std::string& name : run_options.policies) {
      if (name.empty()) return UsageError("--policy: expected a policy name, got ''", "run");
      if (!seen.insert(name).second) return UsageError("--policy " + name + ": given twice", "run");
    }
    if (run->count("--output") > 0 && run_options.output.empty()) {
      return UsageError("--output: expected a results folder, got ''", "run");
    }
  }
  if (*compare) {
    std::set<std::string> seen;
    for (const std::string& name : compare_options.policies) {
      if (name.empty()) return UsageError("--policy: expected a policy name, got ''", "compare");
      if (!seen.insert(name).second) return UsageError("--policy " + name + ": given twice", "compare");
    }
  }
  if (*verify) {
    // an empty value would silently mean "not given"
    if (verify->count("--plugin") > 0 && verify_only.empty()) {
      return UsageError("--plugin: expected a plugin or composition name, got ''", "verify");
    }
    if (verify->count("--model") > 0 && verify_options.model.empty()) {
      return UsageError("--model: expected a model file, got ''", "verify");
    }
    // what the command line sets overrides the config's verify: section
    for (const char* key : {"steps", "states", "clip_states", "tolerance", "seed"}) {
      std::string flag = std::string("--") + key;
      std::replace(flag.begin(), flag.end(), '_', '-');
      if (verify->count(flag) > 0) verify_options.from_cli.push_back(key);
    }
  }
  run_options.has_seed = run->count("--seed") > 0;
  run_options.progress = !no_progress;
  run_options.figures = !no_figures;
  if (*run) return symx::RunCommand(config, run_options);
  if (*compare) return symx::CompareCommand(compare_a, compare_b, compare_options);
  if (*plugins) return symx::PluginsCommand(plugins_config);
  if (*tasks) return symx::TasksCommand();
  if (*train) {
    if (train_schema) return RunTrainer({"--schema"});
    if (train_config.empty()) return UsageError("config is required: a training config (YAML), or --schema", "train");
    return train_no_progress ? RunTrainer({train_config, "--no-progress"}) : RunTrainer({train_config});
  }
  if (*import) {
    const std::string& out = import_options.output;
    if (import_options.model.empty()) return UsageError("MODEL: expected an SB3 .zip, got ''", "import sb3");
    if (import_sb3->count("--vecnormalize") > 0 && import_options.vecnormalize.empty()) {
      return UsageError("--vecnormalize: expected a VecNormalize pickle, got ''", "import sb3");
    }
    if (out.size() < 4 || out.compare(out.size() - 3, 3, ".pt") != 0) {
      return UsageError("--output: expected a .pt file name, got '" + out + "'", "import sb3");
    }
    return symx::ImportSb3Command(import_options);
  }
  if (*verify) {
    verify_options.progress = !verify_no_progress;
    return symx::VerifyCommand(verify_config, verify_only, verify_options);
  }
  if (*discover) return symx::DiscoverCommand(discover_config);
  if (*render) {
    if (!render_camera.empty() && !symx::ParseCamera(render_camera, &render_options.camera)) {
      return UsageError("--camera: expected AZIMUTH,ELEVATION,DISTANCE like 150,-25,0.95, got '" + render_camera + "'", "render");
    }
    if (!render_size.empty() && !symx::ParseSize(render_size, &render_options.width, &render_options.height)) {
      return UsageError("--size: expected WxH, each 16..4096, like 320x240, got '" + render_size + "'", "render");
    }
    if (*render_gl_option) {
      symx::GlBackend backend;
      if (!symx::ParseGlBackend(render_gl, &backend)) {
        return UsageError("--gl: expected osmesa, egl or auto, got '" + render_gl + "'", "render");
      }
      render_options.gl = backend;
    }
    render_options.progress = !render_no_progress;
    return symx::RenderCommand(render_config, render_options);
  }
  if (*landscape) {
    if (landscape_z_option->count() > 0) landscape_options.z = landscape_z;
    return symx::LandscapeCommand(landscape_config, landscape_options);
  }
  return 1;
}
