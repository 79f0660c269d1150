// The text and JSON forms of a verify report (docs/verify.md describes both).
#include <cmath>
#include <cstdio>

#include "symx/runtime/verifier.h"

namespace symx {
namespace {

bool Passed(const CheckResult& c) { return c.within == c.states; }

std::string Num(double x) {
  if (!std::isfinite(x)) return "null";  // JSON has no Inf/NaN: a residual that is not finite
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", x);
  return buf;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

template <typename T>
std::string List(const T* v, std::size_t n) {
  std::string out = "[";
  for (std::size_t i = 0; i < n; ++i) out += (i ? ", " : "") + Num(v[i]);
  return out + "]";
}

// the worst state by the task's blocks: "q": [...], "goal": [...] (widowx_reach)
std::string StateJson(const CheckResult& c, const TaskSpec& spec) {
  std::string out = "{";
  std::size_t at = 0;
  for (const auto& b : spec.state_blocks) {
    if (at + b.size > c.worst_state.size()) break;
    out += Quote(b.name) + ": " + List(c.worst_state.data() + at, b.size) + ", ";
    at += b.size;
  }
  return out + "\"action\": " + List(c.worst_action.data(), c.worst_action.size()) + "}";
}

// "q = (0.1000, ...), goal = (...), action = (...)"
std::string StateText(const CheckResult& c, const TaskSpec& spec) {
  std::string out;
  char buf[32];
  std::size_t at = 0;
  auto tuple = [&](const auto* v, std::size_t n, const char* format) {
    std::string t = "(";
    for (std::size_t i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof(buf), format, static_cast<double>(v[i]));
      t += (i ? ", " : "") + std::string(buf);
    }
    return t + ")";
  };
  for (const auto& b : spec.state_blocks) {
    if (at + b.size > c.worst_state.size()) break;
    out += b.name + " = " + tuple(c.worst_state.data() + at, b.size, "%.4f") + ", ";
    at += b.size;
  }
  return out + "action = " + tuple(c.worst_action.data(), c.worst_action.size(), "%.3f");
}

// " (step 3)": where over several steps the worst residual came ("" for one step)
std::string StepText(const CheckResult& c) {
  return c.worst_step >= 0 && c.worst_index >= 0 ? " (step " + std::to_string(c.worst_step) + ")" : "";
}

std::string CheckJson(const CheckResult& c, const TaskSpec& spec) {
  std::string out = "{\"name\": " + Quote(c.name) + ", \"judged\": " + (c.judged ? "true" : "false") +
                    ", \"states\": " + std::to_string(c.states) + ", \"within\": " + std::to_string(c.within) +
                    ", \"max_residual\": " + Num(c.max_residual) + ", \"worst_index\": " +
                    std::to_string(c.worst_index) + ", \"worst_at\": " + Quote(IndexName(c, spec)) +
                    ", \"passed\": " + (Passed(c) ? "true" : "false");
  if (c.worst_step >= 0) out += ", \"worst_step\": " + std::to_string(c.worst_step);  // steps > 1 only
  if (!c.worst_detail.empty()) out += ", \"detail\": " + Quote(c.worst_detail);
  if (c.worst_index >= 0) {
    out += ", \"worst_state\": " + StateJson(c, spec);
  }
  out += ", \"per_index\": [";
  for (std::size_t i = 0; i < c.per_index.size(); ++i) out += (i ? ", " : "") + Num(c.per_index[i]);
  return out + "]}";
}

std::string SetJson(const std::string& name, bool judged, bool skipped, int near_clip,
                    const std::vector<CheckResult>& checks, const TaskSpec& spec) {
  std::string out = "{\"name\": " + Quote(name) + ", \"judged\": " + (judged ? "true" : "false") +
                    ", \"skipped\": " + (skipped ? "true" : "false") +
                    ", \"near_clip_left_out\": " + std::to_string(near_clip) + ", \"checks\": [";
  for (std::size_t i = 0; i < checks.size(); ++i) out += (i ? ", " : "") + CheckJson(checks[i], spec);
  return out + "]}";
}

}  // namespace

std::string IndexName(const CheckResult& c, const TaskSpec& spec) {
  if (c.worst_index < 0) return "-";
  if (c.name == "reward") return "reward";
  if (c.worst_index < spec.obs_dim) return spec.ObsName(c.worst_index);
  return "action[" + std::to_string(c.worst_index - spec.obs_dim) + "]";
}

std::string FormatReport(const VerifyReport& r, const VerifyOptions& options) {
  const TaskSpec& spec = options.task->spec();
  std::string out;
  char line[1024];
  int outside = 0;  // views outside the task's distribution, in judged sets
  for (const auto& c : r.interior) outside += c.name == "in distribution" ? c.states - c.within : 0;
  for (const auto& set : r.task_sets) {
    for (const auto& c : set.checks) outside += c.name == "in distribution" ? c.states - c.within : 0;
  }
  std::string notes = r.state_dependent ? ", state-dependent" : "";
  if (options.steps > 1) notes += ", " + std::to_string(options.steps) + " steps from each state";
  if (outside > 0) notes += ", " + std::to_string(outside) + " views outside the task's distribution";
  std::snprintf(line, sizeof(line), "%s: %s (tolerance %.1e%s)\n", r.label.c_str(), r.passed ? "PASS" : "FAIL",
                options.tolerance, notes.c_str());
  out += line;
  auto table = [&](const std::vector<CheckResult>& checks, const std::string& title, bool judged_set) {
    // a long title gets its own line, so that the columns stay aligned
    if (title.size() > 28) out += "  " + title + "\n";
    std::snprintf(line, sizeof(line), "  %-28s %-13s %-12s %s\n", title.size() > 28 ? "" : title.c_str(),
                  "within tol", "max resid", "worst at");
    out += line;
    for (const auto& c : checks) {
      // a check that does not decide PASS/FAIL in a set that does says so
      const char* note = !judged_set || c.judged ? "" : Passed(c) ? "  (not judged)" : "  (WARNING, not judged)";
      std::snprintf(line, sizeof(line), "  %-28s %5d/%-7d %-12.3e %s%s%s\n", c.name.c_str(), c.within, c.states,
                    c.max_residual, IndexName(c, spec).c_str(), StepText(c).c_str(), note);
      out += line;
    }
  };
  table(r.interior, "interior states", true);
  if (options.clip_states > 0) {
    table(r.near_clip, spec.near_bounds, false);
  } else {
    out += "  " + spec.near_bounds + ": skipped (--clip-states 0)\n";
  }
  for (const auto& set : r.task_sets) {
    table(set.checks, set.name, true);
    if (set.near_clip > 0) {
      out += "  (" + std::to_string(set.near_clip) +
             " of its states are " + spec.near_bounds + " (within one step): left out, as those states are not judged)\n";
    }
  }
  for (const auto& c : r.interior) {
    if (c.name == "reward") continue;
    std::string per;
    for (std::size_t i = 0; i < c.per_index.size(); ++i) {
      std::snprintf(line, sizeof(line), "%s%.1e", i ? " " : "", c.per_index[i]);
      per += line;
    }
    out += "  per-index max residual, " + c.name + ": [" + per + "]\n";
  }
  auto worst = [&](const CheckResult& c, const std::string& where) {
    if (c.name == "batch consistency") {
      std::snprintf(line, sizeof(line), "  worst batch consistency row: %s: residual %.3e at %s\n",
                    c.worst_detail.c_str(), c.max_residual, IndexName(c, spec).c_str());
    } else {
      std::snprintf(line, sizeof(line), "  worst %s state%s: %s: residual %.3e at %s%s\n", c.name.c_str(),
                    where.c_str(), StateText(c, spec).c_str(), c.max_residual, IndexName(c, spec).c_str(),
                    StepText(c).c_str());
    }
    out += line;
  };
  for (const auto& c : r.interior) {
    if (c.judged && !Passed(c)) worst(c, "");
  }
  for (const auto& set : r.task_sets) {
    for (const auto& c : set.checks) {
      if (c.judged && !Passed(c)) worst(c, " (" + set.name + ")");
    }
  }
  return out;
}

std::string ReportJson(const VerifyReport& r, const TaskSpec& spec) {
  std::string out = "{\"label\": " + Quote(r.label) + ", \"state_dependent\": " +
                    (r.state_dependent ? "true" : "false") + ", \"passed\": " + (r.passed ? "true" : "false") +
                    ", \"sets\": [";
  out += SetJson("interior states", true, false, 0, r.interior, spec);
  out += ", " + SetJson(spec.near_bounds, false, r.near_clip.empty(), 0, r.near_clip, spec);
  for (const auto& set : r.task_sets) out += ", " + SetJson(set.name, true, false, set.near_clip, set.checks, spec);
  return out + "]}";
}

std::string VerifyJson(const std::string& config, const VerifyOptions& options,
                       const std::vector<VerifyReport>& reports, int exit_status) {
  int failed = 0;
  std::string transforms, sizes;
  for (const auto& r : reports) {
    failed += !r.passed;
    transforms += (transforms.empty() ? "" : ", ") + ReportJson(r, options.task->spec());
  }
  for (int n : VerifyBatchSizes(options)) sizes += (sizes.empty() ? "" : ", ") + std::to_string(n);
  return "{\"config\": " + Quote(config) + ", \"task\": " + Quote(options.task->spec().name) + ", \"tolerance\": " + Num(options.tolerance) +
         ", \"states\": " + std::to_string(options.states) +
         (options.steps > 1 ? ", \"steps\": " + std::to_string(options.steps) : std::string()) + ", \"clip_states\": " +
         std::to_string(options.clip_states) + ", \"seed\": " + std::to_string(options.seed) +
         ", \"batch_sizes\": [" + sizes + "], \"judge_distribution\": " +
         (options.judge_distribution ? "true" : "false") + ", \"model\": " +
         (options.model.empty() ? "null" : Quote(options.model)) + ", \"transforms\": [" + transforms +
         "], \"failed\": " + std::to_string(failed) + ", \"verdict\": \"" + (failed ? "fail" : "pass") +
         "\", \"exit_status\": " + std::to_string(exit_status) + "}";
}

}  // namespace symx
