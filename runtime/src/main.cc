// symx: the command-line front end. Subcommands live in commands.h.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "symx/models/train_command.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/model.h"

#ifndef SYMX_VERSION
#define SYMX_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"symx: symmetry exploitation for trained actor-critic policies"};
  app.set_version_flag("--version", std::string("symx ") + SYMX_VERSION);
  app.require_subcommand(1);

  std::string config;
  symx::RunOptions run_options;
  bool no_progress = false, no_figures = false;
  auto* run = app.add_subcommand("run", "evaluate models under the policies of a run config");
  run->add_option("config", config, "run config (YAML)")->required();
  run->add_option("-o,--output", run_options.output, "results folder (overrides the config)");
  run->add_option("-j,--threads", run_options.threads, "worker threads (overrides the config)")
      ->check(CLI::Range(1, 256));
  run->add_flag("--fresh", run_options.fresh, "recompute jobs an earlier run finished");
  run->add_option("--policy", run_options.policies, "run only this policy (repeatable)");
  run->add_flag("--no-progress", no_progress, "no progress line");
  run->add_flag("--no-figures", no_figures, "do not draw figures");

  std::string plugins_config;
  auto* plugins = app.add_subcommand("plugins", "list plugin libraries found (and those a config declares)");
  plugins->add_option("config", plugins_config, "run config (YAML)");

  std::string verify_config, verify_only;
  symx::VerifyOptions verify_options;
  auto* verify = app.add_subcommand("verify", "check that declared plugins are symmetries of the environment");
  verify->add_option("config", verify_config, "config declaring the plugins (YAML)")->required();
  verify->add_option("--plugin", verify_only, "only this plugin or composition (e.g. rotate_base+reflect_y)");
  verify->add_option("--states", verify_options.states, "interior states sampled")->check(CLI::Range(1, 100000000));
  verify->add_option("--clip-states", verify_options.clip_states, "states sampled near the joint clip")
      ->check(CLI::Range(0, 100000000));
  verify->add_option("--tolerance", verify_options.tolerance, "max abs residual per index")
      ->check(CLI::Range(1e-12, 1e6));
  verify->add_option("--seed", verify_options.seed, "seed of the sampled states");
  verify->add_flag("--json", verify_options.json, "report as one JSON object on stdout (docs/verify.md)");
  verify->add_flag("--require-in-distribution", verify_options.judge_distribution,
                   "views outside the task's distribution fail (default: reported as a warning)");
  verify->add_option("--model", verify_options.model, "also check the states this model's base policy visits (.pt)");
  verify->add_option("--model-episodes", verify_options.model_episodes, "episodes rolled out with --model")
      ->check(CLI::Range(1, 1000));
  verify->add_flag("--isolate", verify_options.isolate, "run plugins in a child process (not yet available)");

  std::string train_config;
  bool train_no_progress = false;
  auto* train = app.add_subcommand("train", "train A2C models and export them as TorchScript");
  train->add_option("config", train_config, "training config (YAML)")->required();
  train->add_flag("--no-progress", train_no_progress, "no progress display");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // usage errors: one line, exit status 2
    std::fprintf(stderr, "symx: %s (see symx --help)\n", e.what());
    return 2;
  }
  run_options.progress = !no_progress;
  run_options.figures = !no_figures;
  if (*run) return symx::RunCommand(config, run_options);
  if (*plugins) return symx::PluginsCommand(plugins_config);
  if (*train) {
    symx::UseSingleThreadedTorch();
    return symx::RunTrainCommand(train_config, !train_no_progress);
  }
  if (*verify) return symx::VerifyCommand(verify_config, verify_only, verify_options);
  return 1;
}
