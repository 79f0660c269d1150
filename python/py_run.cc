// symx.run and symx.verify: the CLI's own commands, called in-process with the
// GIL released. They report failures as one line on stderr; that line becomes
// the exception's message (without the "symx run: " prefix).
#include <pybind11/stl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "py_common.h"
#include "symx/common/text_util.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/model.h"
#include "symx/runtime/run_config.h"

namespace symx::python {
namespace fs = std::filesystem;
namespace {

// symx.run and symx.verify redirect the process's fds 1 and 2 and install
// signal handlers for their duration: one at a time, whatever the Python
// threads (taken after the GIL is released, so a waiting call blocks no one).
std::mutex& CommandMutex() {
  static std::mutex mutex;
  return mutex;
}

// A file descriptor redirected into a memory file for the duration of a call.
class Capture {
 public:
  Capture(int fd, bool discard) : fd_(fd), discard_(discard) {
    std::fflush(fd == 1 ? stdout : stderr);
    mem_ = ::memfd_create(fd == 1 ? "symx-stdout" : "symx-stderr", MFD_CLOEXEC);
    saved_ = ::dup(fd);
    if (mem_ >= 0 && saved_ >= 0) ::dup2(mem_, fd);
  }
  // restores the descriptor; returns what was written (passed on unless discarded or kept)
  std::string Finish(bool pass_on) {
    std::fflush(fd_ == 1 ? stdout : stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, fd_);
      ::close(saved_);
      saved_ = -1;
    }
    std::string text;
    if (mem_ >= 0) {
      char buf[65536];
      ::lseek(mem_, 0, SEEK_SET);
      for (ssize_t got; (got = ::read(mem_, buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(got));
      ::close(mem_);
      mem_ = -1;
    }
    if (pass_on && !discard_ && !text.empty()) {
      const ssize_t ignored = ::write(fd_, text.data(), text.size());
      (void)ignored;
    }
    return text;
  }
  ~Capture() {
    if (saved_ >= 0 || mem_ >= 0) Finish(false);
  }

 private:
  int fd_;
  bool discard_;
  int mem_ = -1, saved_ = -1;
};

struct Captured {
  int status = 0;
  std::string out, err;
};

// Runs a command (RunCommand, VerifyCommand) with fds 1 and 2 captured, one
// call at a time (CommandMutex): its stdout is passed on unless `discard_out`,
// its stderr only if `ok(status)` (else the failure line becomes the exception).
Captured RunCaptured(const std::function<int()>& command, bool discard_out, const std::function<bool(int)>& ok) {
  const std::lock_guard<std::mutex> one_at_a_time(CommandMutex());
  Captured c;
  Capture capture_err(2, false);
  Capture capture_out(1, discard_out);
  c.status = command();
  c.out = capture_out.Finish(true);
  c.err = capture_err.Finish(ok(c.status));
  return c;
}

// the command's failure line, without its "symx <cmd>: " prefix
std::string FailureLine(const std::string& err, const std::string& command) {
  std::string line;
  std::size_t end = err.find_last_not_of("\r\n");
  if (end != std::string::npos) {
    const std::size_t begin = err.rfind('\n', end);
    line = err.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
  }
  const std::string prefix = "symx " + command + ": ";
  if (line.rfind(prefix, 0) == 0) line = line.substr(prefix.size());
  return line.empty() ? "symx " + command + " failed" : line;
}

std::string PathText(const py::object& path) {
  if (py::hasattr(path, "__fspath__")) return py::str(path.attr("__fspath__")()).cast<std::string>();
  return path.cast<std::string>();
}

py::object Run(const py::object& config_path, const std::optional<int>& episodes, const std::optional<uint64_t>& seed,
               const py::object& policy, const py::object& out, const std::optional<int>& threads, bool fresh,
               const std::optional<bool>& figures, bool quiet, const std::optional<std::string>& numerics) {
  const std::string config = PathText(config_path);
  RunOptions o;
  o.progress = false;
  o.single_process = true;  // this process's MPI, if any, is the caller's, not symx's
  o.fresh = fresh;
  if (episodes) {
    if (*episodes < 1) Raise("ConfigError", "--episodes: expected at least 1, got " + std::to_string(*episodes));
    o.episodes = *episodes;
  }
  if (seed) o.has_seed = true, o.seed = *seed;
  if (threads) {
    if (*threads < 1 || *threads > kMaxThreads) {
      Raise("ConfigError", "-j: expected 1 to " + std::to_string(kMaxThreads) + " threads, got " + std::to_string(*threads));
    }
    o.threads = *threads;
  }
  if (figures && !*figures) o.figures = false;
  if (numerics) {
    Numerics parsed;
    if (!ParseNumerics(*numerics, &parsed)) {
      Raise("ConfigError", "--numerics: expected exact or fast, got '" + *numerics + "'");
    }
    o.numerics = *numerics;
  }
  if (!policy.is_none()) {
    if (py::isinstance<py::str>(policy)) {
      o.policies.push_back(policy.cast<std::string>());
    } else {
      o.policies = policy.cast<std::vector<std::string>>();
    }
  }
  if (!out.is_none()) o.output = PathText(out);
  Captured done;
  std::string summary_path;
  bool bad_config = false;
  {
    py::gil_scoped_release release;
    // where the summary will be (the command reads the config again and reports any error itself)
    try {
      summary_path = o.output.empty() ? LoadRunConfig(config).output : fs::absolute(o.output).lexically_normal().string();
      summary_path = (fs::path(summary_path) / "summary.json").string();
    } catch (const ConfigError&) {
      bad_config = true;  // the command reports it; raised as symx.ConfigError
    } catch (const std::exception&) {
    }
    done = RunCaptured([&] { return RunCommand(config, o); }, quiet, [](int status) { return status == 0; });
  }
  if (done.status == kExitInterrupted) Raise("Interrupted", FailureLine(done.err, "run"));
  if (done.status != 0) Raise(bad_config ? "ConfigError" : "Error", FailureLine(done.err, "run"));
  py::object json = py::module_::import("json");
  py::object builtins = py::module_::import("builtins");
  py::object file = builtins.attr("open")(summary_path, "r", py::arg("encoding") = "utf-8");
  py::object result = json.attr("load")(file);
  file.attr("close")();
  return result;
}

py::object Verify(const py::object& config_path, const std::optional<std::string>& plugin,
                  const std::optional<int>& states, const std::optional<int>& steps,
                  const std::optional<int>& clip_states, const std::optional<double>& tolerance,
                  const std::optional<uint64_t>& seed, const py::object& model, bool isolate,
                  bool require_in_distribution) {
  const std::string config = PathText(config_path);
  VerifyOptions o;
  o.json = true;
  o.isolate = isolate;
  o.judge_distribution = require_in_distribution;
  // what is given here overrides the config's verify: section, as on the command line
  if (states) o.states = *states, o.from_cli.push_back("states");
  if (steps) o.steps = *steps, o.from_cli.push_back("steps");
  if (clip_states) o.clip_states = *clip_states, o.from_cli.push_back("clip_states");
  if (tolerance) o.tolerance = *tolerance, o.from_cli.push_back("tolerance");
  if (seed) o.seed = *seed, o.from_cli.push_back("seed");
  if (!model.is_none()) o.model = PathText(model);
  Captured done;
  bool bad_config = false;
  {
    py::gil_scoped_release release;
    try {
      LoadRunConfig(config, ConfigUse::kPluginsOnly);
    } catch (const ConfigError&) {
      bad_config = true;  // the command reports it; raised as symx.ConfigError
    } catch (const std::exception&) {
    }
    // the report (stdout) is returned, not printed
    done = RunCaptured([&] { return VerifyCommand(config, plugin.value_or(""), o); }, true,
                       [](int status) { return status == 0 || status == kExitNotASymmetry; });
  }
  if (done.status != 0 && done.status != kExitNotASymmetry) {
    Raise(bad_config ? "ConfigError" : "Error", FailureLine(done.err, "verify"));
  }
  return py::module_::import("json").attr("loads")(done.out);
}

}  // namespace

void RegisterRun(py::module_& m) {
  m.def("run", &Run, py::arg("config"), py::kw_only(), py::arg("episodes") = py::none(), py::arg("seed") = py::none(),
        py::arg("policy") = py::none(), py::arg("out") = py::none(), py::arg("threads") = py::none(),
        py::arg("fresh") = false, py::arg("figures") = py::none(), py::arg("quiet") = false,
        py::arg("numerics") = py::none(),
        "symx run CONFIG in this process; returns summary.json as a dict. episodes, seed, policy (a name or "
        "list), out, threads, fresh, figures=False and numerics ('exact' or 'fast') are the CLI's --episodes, "
        "--seed, --policy, --output, -j, --fresh, --no-figures and --numerics; quiet drops the table. Raises "
        "symx.Error with the CLI's message.");
  m.def("verify", &Verify, py::arg("config"), py::kw_only(), py::arg("plugin") = py::none(),
        py::arg("states") = py::none(), py::arg("steps") = py::none(), py::arg("clip_states") = py::none(),
        py::arg("tolerance") = py::none(), py::arg("seed") = py::none(), py::arg("model") = py::none(),
        py::arg("isolate") = false, py::arg("require_in_distribution") = false,
        "symx verify CONFIG --json in this process; returns the report as a dict (its 'verdict' is 'pass' or "
        "'fail'). Raises symx.Error with the CLI's message on bad input.");
}

}  // namespace symx::python
