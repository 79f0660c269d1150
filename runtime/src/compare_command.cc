// `symx compare A B`: two results folders of `symx run`, paired by model file
// and by episode (seed, episode); per policy, B - A with the statistics of a
// run's comparisons against its baseline (docs/statistics.md). Folders with no
// model file in common but the same env and episodes are compared unpaired:
// the per-model scores of each as two independent samples.
#include <algorithm>
#include <cstdio>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "results_folder.h"
#include "results_statistics.h"
#include "symx/runtime/commands.h"
#include "symx/common/text_util.h"

namespace symx {
namespace {

// env keys that choose which episodes run, not what the task is: the
// episodes themselves are checked by (seed, episode) instead
const std::set<std::string> kEpisodeKeys = {"episodes", "seed", "batch"};

struct Row {
  Comparison c;                            // paired
  UnpairedMetricComparison us, ur;         // unpaired: success % and return
  std::string set_a, set_b;
  int models_a = 0, models_b = 0, episodes = 0;
  double success_a = 0, success_b = 0, return_a = 0, return_b = 0;  // means over the paired models
};

struct Pairing {
  std::vector<std::pair<std::string, std::string>> sets;  // (A's, B's)
  std::vector<std::string> policies;
};

std::string Shown(const std::string& value) { return value.empty() ? "absent" : "'" + value + "'"; }

std::string EnvValue(const ResultsFolder& r, const std::string& key) {
  return Shown(r.env.count(key) ? r.env.at(key) : "");
}

// A row for one (model set pair, policy) that both folders ran: the sets, the
// model counts and the labels; the caller adds the episodes and statistics.
template <typename Jobs>
Row StartRow(const std::string& set_a, const std::string& set_b, const std::string& policy, const Jobs& ja,
             const Jobs& jb) {
  Row row;
  row.set_a = set_a;
  row.set_b = set_b;
  row.models_a = static_cast<int>(ja.size());
  row.models_b = static_cast<int>(jb.size());
  row.c.model_set = set_a == set_b ? set_a : set_a + "|" + set_b;
  row.c.policy = policy;
  row.c.baseline = "A";
  return row;
}

std::string Names(const std::vector<std::string>& names) {
  std::vector<std::string> shown(names.begin(), names.begin() + std::min<std::size_t>(names.size(), 5));
  if (names.size() > 5) shown.push_back("... " + std::to_string(names.size() - 5) + " more");
  return JoinNames(shown);
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0 : sum / v.size();
}

// the means over models of success % and return, A's and B's
void SetMeans(const std::vector<double>& sa, const std::vector<double>& sb, const std::vector<double>& ra,
              const std::vector<double>& rb, Row* row) {
  row->success_a = Mean(sa);
  row->success_b = Mean(sb);
  row->return_a = Mean(ra);
  row->return_b = Mean(rb);
}

void CheckEnv(const ResultsFolder& a, const ResultsFolder& b) {
  std::set<std::string> keys;
  for (const auto& [k, v] : a.env) keys.insert(k);
  for (const auto& [k, v] : b.env) keys.insert(k);
  for (const std::string& k : keys) {
    if (kEpisodeKeys.count(k)) continue;
    const std::string va = a.env.count(k) ? a.env.at(k) : "", vb = b.env.count(k) ? b.env.at(k) : "";
    if (va != vb) {
      throw ResultsError("not comparable: env." + k + " is " + Shown(va) + " in " + a.config_file + " but " +
                         Shown(vb) + " in " + b.config_file);
    }
  }
}

Pairing Pair(const ResultsFolder& a, const ResultsFolder& b, const std::vector<std::string>& only) {
  Pairing p;
  for (const std::string& set : a.model_sets) {
    if (b.jobs.count(set)) p.sets.emplace_back(set, set);
  }
  // one model set each, named differently: two model sets of the same task
  if (p.sets.empty() && a.model_sets.size() == 1 && b.model_sets.size() == 1) {
    p.sets.emplace_back(a.model_sets[0], b.model_sets[0]);
  }
  if (p.sets.empty()) {
    throw ResultsError("not comparable: no common model set (" + a.episodes_file + " has " + Names(a.model_sets) +
                       "; " + b.episodes_file + " has " + Names(b.model_sets) + ")");
  }
  for (const std::string& name : only) {
    for (const ResultsFolder* r : {&a, &b}) {
      if (std::find(r->policies.begin(), r->policies.end(), name) == r->policies.end()) {
        throw ResultsError("--policy " + name + ": not in " + r->episodes_file + " (have: " + JoinNames(r->policies) +
                           ")");
      }
    }
  }
  for (const std::string& name : only.empty() ? a.policies : only) {
    if (std::find(b.policies.begin(), b.policies.end(), name) != b.policies.end()) p.policies.push_back(name);
  }
  if (p.policies.empty()) {
    throw ResultsError("not comparable: no common policy (" + a.episodes_file + " has " + Names(a.policies) + "; " +
                       b.episodes_file + " has " + Names(b.policies) + ")");
  }
  return p;
}

// A row per (model set pair, policy) with common models; the episodes of a
// model are those both folders ran (same seed and index). None when no model
// file is in both: `no_common` then says which each has.
std::vector<Row> Rows(const ResultsFolder& a, const ResultsFolder& b, const Pairing& p, std::string* no_common) {
  std::vector<Row> rows;
  std::vector<std::string> names_a, names_b;
  for (const auto& [set_a, set_b] : p.sets) {
    for (const std::string& policy : p.policies) {
      const auto ja = a.jobs.at(set_a).find(policy);
      const auto jb = b.jobs.at(set_b).find(policy);
      if (ja == a.jobs.at(set_a).end() || jb == b.jobs.at(set_b).end()) continue;
      Row row = StartRow(set_a, set_b, policy, ja->second, jb->second);
      std::vector<double> sa, sb, ra, rb;
      for (const auto& [model, ea] : ja->second) {
        names_a.push_back(model);
        const auto eb = jb->second.find(model);
        if (eb == jb->second.end()) continue;
        double success[2] = {0, 0}, ret[2] = {0, 0};
        int n = 0;
        for (const auto& [key, outcome] : ea) {
          const auto other = eb->second.find(key);
          if (other == eb->second.end()) continue;
          ++n;
          success[0] += outcome.success;
          success[1] += other->second.success;
          ret[0] += outcome.episode_return;
          ret[1] += other->second.episode_return;
        }
        if (n == 0) {
          throw ResultsError("not comparable: different episodes: " + set_a + "/" + model + "/" + policy +
                             " has no (seed, episode) in both " + a.episodes_file + " and " + b.episodes_file +
                             " (env.seed " + EnvValue(a, "seed") + " and " + EnvValue(b, "seed") + ")");
        }
        row.episodes = n;
        sa.push_back(100.0 * success[0] / n);
        sb.push_back(100.0 * success[1] / n);
        ra.push_back(ret[0] / n);
        rb.push_back(ret[1] / n);
      }
      for (const auto& [model, eb] : jb->second) names_b.push_back(model);
      if (sa.empty()) continue;
      row.c.paired_models = static_cast<int>(sa.size());
      const stats::BootstrapOptions& options = a.statistics;
      const std::string stream = "compare/" + row.c.model_set + "/" + policy;
      CompareMetric(sb, sa, options, stream + "/success", &row.c.success);
      CompareMetric(rb, ra, options, stream + "/return", &row.c.reward);
      SetMeans(sa, sb, ra, rb, &row);
      rows.push_back(std::move(row));
    }
  }
  if (rows.empty()) {
    std::sort(names_a.begin(), names_a.end());
    std::sort(names_b.begin(), names_b.end());
    names_a.erase(std::unique(names_a.begin(), names_a.end()), names_a.end());
    names_b.erase(std::unique(names_b.begin(), names_b.end()), names_b.end());
    *no_common = "no common model files (" + a.episodes_file + " has " + Names(names_a) + "; " + b.episodes_file +
                 " has " + Names(names_b) + ")";
    return rows;
  }
  std::vector<Comparison> family;
  for (const Row& r : rows) family.push_back(r.c);
  AdjustHolm(&family);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].c = family[i];
  return rows;
}

// success % and mean return of one model over all its episodes
void Scores(const JobEpisodes& episodes, std::vector<double>* success, std::vector<double>* ret) {
  double s = 0, sum = 0;
  for (const auto& [key, outcome] : episodes) {
    s += outcome.success;
    sum += outcome.episode_return;
  }
  success->push_back(100.0 * s / episodes.size());
  ret->push_back(sum / episodes.size());
}

// No model file in both folders: per (model set pair, policy), A's and B's
// per-model scores as independent samples, if every model of both ran the
// same episodes (the same env.seed and episodes).
std::vector<Row> UnpairedRows(const ResultsFolder& a, const ResultsFolder& b, const Pairing& p,
                              const std::string& no_common) {
  const JobEpisodes* reference = nullptr;
  const auto same_episodes = [&](const JobEpisodes& e) {
    if (!reference) reference = &e;
    if (e.size() != reference->size()) return false;
    for (const auto& [key, outcome] : e) {
      if (!reference->count(key)) return false;
    }
    return true;
  };
  std::vector<Row> rows;
  for (const auto& [set_a, set_b] : p.sets) {
    for (const std::string& policy : p.policies) {
      const auto ja = a.jobs.at(set_a).find(policy);
      const auto jb = b.jobs.at(set_b).find(policy);
      if (ja == a.jobs.at(set_a).end() || jb == b.jobs.at(set_b).end()) continue;
      Row row = StartRow(set_a, set_b, policy, ja->second, jb->second);
      std::vector<double> sa, sb, ra, rb;
      for (const auto* job : {&ja->second, &jb->second}) {
        for (const auto& [model, episodes] : *job) {
          if (!same_episodes(episodes)) {
            throw ResultsError("not comparable: " + no_common + " and different episodes (env.seed " +
                               EnvValue(a, "seed") + " and " + EnvValue(b, "seed") + ", env.episodes " +
                               EnvValue(a, "episodes") + " and " + EnvValue(b, "episodes") +
                               "): an unpaired comparison needs the same seed and episodes");
          }
          if (job == &ja->second) {
            Scores(episodes, &sa, &ra);
          } else {
            Scores(episodes, &sb, &rb);
          }
        }
      }
      row.episodes = static_cast<int>(reference->size());
      const stats::BootstrapOptions& options = a.statistics;
      const std::string stream = "compare-unpaired/" + row.c.model_set + "/" + policy;
      CompareUnpairedMetric(sb, sa, options, stream + "/success", &row.us);
      CompareUnpairedMetric(rb, ra, options, stream + "/return", &row.ur);
      SetMeans(sa, sb, ra, rb, &row);
      rows.push_back(std::move(row));
    }
  }
  if (rows.empty()) throw ResultsError("not comparable: " + no_common);
  // Holm over the policies of a model set, per metric
  for (const auto& [set_a, set_b] : p.sets) {
    for (UnpairedMetricComparison Row::*metric : {&Row::us, &Row::ur}) {
      std::vector<Row*> family;
      std::vector<double> ps;
      for (Row& r : rows) {
        if (r.set_a == set_a && r.set_b == set_b) {
          family.push_back(&r);
          ps.push_back((r.*metric).mann_whitney.p);
        }
      }
      const std::vector<double> adjusted = stats::Holm(ps);
      for (std::size_t i = 0; i < family.size(); ++i) (family[i]->*metric).mann_whitney_p_holm = adjusted[i];
    }
  }
  return rows;
}

std::string EnvText(const ResultsFolder& a) {
  std::string out;
  for (const auto& [k, v] : a.env) {
    if (!kEpisodeKeys.count(k)) out += (out.empty() ? "" : ", ") + k + " " + v;
  }
  return out;
}

// `unpaired` is why the comparison is unpaired, "" when it is paired
std::string Json(const ResultsFolder& a, const ResultsFolder& b, const std::vector<Row>& rows,
                 const std::string& unpaired) {
  const stats::BootstrapOptions& o = a.statistics;
  std::string out = "{\"a\": " + JsonString(a.dir) + ", \"b\": " + JsonString(b.dir) + ", \"pairing\": " +
                    (unpaired.empty() ? JsonString("by model file and episode")
                                      : JsonString("unpaired") + ", \"unpaired_because\": " + JsonString(unpaired)) +
                    ", \"env\": {";
  bool first = true;
  for (const auto& [k, v] : a.env) {
    if (kEpisodeKeys.count(k)) continue;
    out += std::string(first ? "" : ", ") + JsonString(k) + ": " + JsonString(v);
    first = false;
  }
  out += "}, \"statistics\": {\"resamples\": " + std::to_string(o.resamples) + ", \"seed\": " +
         std::to_string(o.seed) + ", \"confidence\": " + JsonNumber(o.confidence) +
         ", \"from\": " + JsonString(a.summary_file) +
         (unpaired.empty()
              ? ", \"difference\": \"B - A per model, paired by model file, over the episodes both ran\""
                ", \"interval\": \"percentile bootstrap over models (rliable), per model set\""
              : ", \"difference\": \"mean over B's models - mean over A's models, unpaired (by model, not by "
                "episode), each model over all its episodes\", \"interval\": \"percentile bootstrap resampling "
                "A's and B's models independently\", \"mann_whitney\": \"two-sided; exact without ties and with "
                "at most 8 models on a side, else normal approximation with tie and continuity correction "
                "(scipy)\"") +
         ", \"holm\": \"over the policies compared in a model set\"},\n \"comparisons\": [";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const bool u = !unpaired.empty();
    const auto metric = [&](double va, double vb, const MetricComparison& m, const UnpairedMetricComparison& um) {
      return "{\"a_mean\": " + JsonNumber(va) + ", \"b_mean\": " + JsonNumber(vb) + ", " +
             (u ? UnpairedMetricComparisonJson(um) : MetricComparisonJson(m)).substr(1);
    };
    out += std::string(i ? "," : "") + "\n  {\"model_set\": " + JsonString(r.c.model_set) + ", \"model_set_a\": " +
           JsonString(r.set_a) + ", \"model_set_b\": " + JsonString(r.set_b) + ", \"policy\": " +
           JsonString(r.c.policy) + ", \"paired_models\": " + std::to_string(r.c.paired_models) +
           ", \"models_a\": " + std::to_string(r.models_a) + ", \"models_b\": " + std::to_string(r.models_b) +
           (u ? ", \"episodes_per_model\": " : ", \"paired_episodes_per_model\": ") + std::to_string(r.episodes) +
           ",\n   \"success_percent\": " + metric(r.success_a, r.success_b, r.c.success, r.us) +
           ",\n   \"return\": " + metric(r.return_a, r.return_b, r.c.reward, r.ur) + "}";
  }
  return out + "\n ]}\n";
}

std::string Table(const ResultsFolder& a, const ResultsFolder& b, const std::vector<Row>& rows) {
  const stats::BootstrapOptions& o = a.statistics;
  char line[640];
  std::string out = "A: " + a.dir + "\nB: " + b.dir + "\nenv (the same in both): " + EnvText(a) + "\n";
  std::snprintf(line, sizeof(line),
                "B - A per model, paired by model file over the episodes both ran (same seed and index): mean "
                "difference with %g %% percentile bootstrap CI over models (%d resamples, seed %llu, from A);\n"
                "Wilcoxon signed-rank and sign test, two-sided, zeros dropped, p (Holm over the policies of a "
                "model set); P(B > A) with CI (rliable)\n",
                100 * o.confidence, o.resamples, static_cast<unsigned long long>(o.seed));
  out += line;
  std::snprintf(line, sizeof(line), "%-16s %-24s %-8s %7s %8s %9s %9s  %-28s  %-18s  %-18s  %s\n", "models",
                "policy", "metric", "models", "episodes", "A mean", "B mean", "B - A [CI]", "Wilcoxon p (Holm)",
                "sign p (Holm)", "P(B > A) [CI]");
  out += line;
  for (const Row& r : rows) {
    const std::string models = std::to_string(r.c.paired_models) +
                               (r.models_a == r.c.paired_models && r.models_b == r.c.paired_models
                                    ? "" : "/" + std::to_string(std::max(r.models_a, r.models_b)));
    for (const auto& [name, m, va, vb] :
         {std::tuple<const char*, const MetricComparison*, double, double>{"success", &r.c.success, r.success_a,
                                                                           r.success_b},
          {"return", &r.c.reward, r.return_a, r.return_b}}) {
      char diff[96], poi[64];
      std::snprintf(diff, sizeof(diff), "%+.2f [%+.2f, %+.2f]", m->difference.mean, m->difference.mean_ci.lo,
                    m->difference.mean_ci.hi);
      std::snprintf(poi, sizeof(poi), "%.2f [%.2f, %.2f]", m->improvement.p, m->improvement.ci.lo,
                    m->improvement.ci.hi);
      const std::string w = PValue(m->wilcoxon.p) + " (" + PValue(m->wilcoxon_p_holm) + ")";
      const std::string sg = PValue(m->sign.p) + " (" + PValue(m->sign_p_holm) + ")";
      std::snprintf(line, sizeof(line), "%-16s %-24s %-8s %7s %8d %9.2f %9.2f  %-28s  %-18s  %-18s  %s\n",
                    r.c.model_set.c_str(), r.c.policy.c_str(), name, models.c_str(), r.episodes, va, vb, diff,
                    w.c_str(), sg.c_str(), poi);
      out += line;
    }
  }
  return out;
}

std::string UnpairedTable(const ResultsFolder& a, const ResultsFolder& b, const std::vector<Row>& rows,
                          const std::string& why) {
  const stats::BootstrapOptions& o = a.statistics;
  char line[640];
  std::string out = "A: " + a.dir + "\nB: " + b.dir + "\nenv (the same in both): " + EnvText(a) + "\n";
  out += "UNPAIRED (by model, not by episode): " + why + "\n";
  std::snprintf(line, sizeof(line),
                "B - A = mean over B's models - mean over A's (each model over all its episodes, the same seed "
                "and episodes in both), with %g %% percentile bootstrap CI resampling A's and B's models "
                "independently (%d resamples, seed %llu, from A);\nMann-Whitney U of B against A, two-sided, p "
                "(Holm over the policies of a model set); P(B > A) with CI (rliable)\n",
                100 * o.confidence, o.resamples, static_cast<unsigned long long>(o.seed));
  out += line;
  std::snprintf(line, sizeof(line), "%-16s %-24s %-8s %8s %8s %8s %9s %9s  %-28s  %7s  %-21s  %s\n", "models",
                "policy", "metric", "A models", "B models", "episodes", "A mean", "B mean", "B - A [CI]", "U",
                "Mann-Whitney p (Holm)", "P(B > A) [CI]");
  out += line;
  for (const Row& r : rows) {
    for (const auto& [name, m, va, vb] :
         {std::tuple<const char*, const UnpairedMetricComparison*, double, double>{"success", &r.us, r.success_a,
                                                                                   r.success_b},
          {"return", &r.ur, r.return_a, r.return_b}}) {
      char diff[96], poi[64];
      std::snprintf(diff, sizeof(diff), "%+.2f [%+.2f, %+.2f]", m->difference.mean, m->difference.ci.lo,
                    m->difference.ci.hi);
      std::snprintf(poi, sizeof(poi), "%.2f [%.2f, %.2f]", m->improvement.p, m->improvement.ci.lo,
                    m->improvement.ci.hi);
      const std::string mw = PValue(m->mann_whitney.p) + " (" + PValue(m->mann_whitney_p_holm) + ")";
      std::snprintf(line, sizeof(line), "%-16s %-24s %-8s %8d %8d %8d %9.2f %9.2f  %-28s  %7g  %-21s  %s\n",
                    r.c.model_set.c_str(), r.c.policy.c_str(), name, r.models_a, r.models_b, r.episodes, va, vb,
                    diff, m->mann_whitney.u, mw.c_str(), poi);
      out += line;
    }
  }
  return out;
}

}  // namespace

int CompareCommand(const std::string& a_dir, const std::string& b_dir, const CompareOptions& options) {
  try {
    const ResultsFolder a = ReadResultsFolder(a_dir);
    const ResultsFolder b = ReadResultsFolder(b_dir);
    CheckEnv(a, b);
    const Pairing pairing = Pair(a, b, options.policies);
    std::string no_common;
    std::vector<Row> rows = Rows(a, b, pairing, &no_common);
    std::string unpaired;
    if (rows.empty()) {
      rows = UnpairedRows(a, b, pairing, no_common);
      unpaired = no_common + ": the same env, seed and episodes, so each folder's models are compared as an "
                 "independent sample";
    }
    const std::string text = options.json       ? Json(a, b, rows, unpaired)
                             : unpaired.empty() ? Table(a, b, rows)
                                                : UnpairedTable(a, b, rows, unpaired);
    std::fwrite(text.data(), 1, text.size(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx compare: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
