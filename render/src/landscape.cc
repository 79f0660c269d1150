#include "symx/render/landscape.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "symx/common/text_util.h"

namespace symx {
namespace {

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, separator)) out.push_back(part);
  if (!text.empty() && text.back() == separator) out.push_back("");
  return out;
}

// n points from low to high, the ends included, symmetric about the middle
// (so an odd n has an exact 0 in a symmetric range)
std::vector<double> Axis(double low, double high, int n) {
  std::vector<double> out(n);
  const double mid = 0.5 * (low + high), half = 0.5 * (high - low);
  for (int i = 0; i < n; ++i) {
    const int k = 2 * i - (n - 1);  // -(n-1) .. n-1
    out[i] = mid + half * k / (n - 1);
  }
  return out;
}

}  // namespace

Candidate ResolveSymmetry(const RunConfig& config, const SymmetrySet& symmetries, const std::string& name) {
  std::vector<std::string> plugins, policies;
  for (const auto& p : config.plugins) plugins.push_back(p.name);
  for (const auto& p : config.policies) {
    if (p.candidates.size() == 1) policies.push_back(p.name);
  }
  const auto fail = [&](const std::string& why) {
    return ConfigError(config.file + ": --symmetry " + name + ": " + why + " (plugins: " + JoinNames(plugins) +
                       "; policies with one candidate: " + JoinNames(policies) + ")");
  };
  std::vector<std::string> chain = Split(name, '+');
  bool all_plugins = !name.empty();
  for (const auto& link : chain) all_plugins = all_plugins && symmetries.Has(link);
  if (!all_plugins) {
    chain.clear();
    for (const auto& p : config.policies) {
      if (p.name != name) continue;
      if (p.candidates.size() != 1) {
        throw fail("policy '" + name + "' has " + std::to_string(p.candidates.size()) +
                   " candidates; name one of its plugins or chains");
      }
      chain = p.candidates[0];
    }
    if (chain.empty()) throw fail("no such plugin, chain of plugins or policy");
  }
  PolicyConfig one;
  one.candidates = {chain};
  return symmetries.CandidatesOf(one)[0];
}

Landscape ComputeLandscape(const ActorCriticModel& model, const Candidate& g, const Task& task,
                           const GoalSlice& slice, int n) {
  const TaskSpec& spec = task.spec();
  const int obs_dim = spec.obs_dim;
  Landscape out;
  out.n = n;
  out.x = Axis(slice.x_low, slice.x_high, n);
  out.y = Axis(slice.y_low, slice.y_high, n);
  const std::size_t cells = static_cast<std::size_t>(n) * n;
  out.inside.assign(cells, 0);
  const auto batch = task.MakeBatch(1);
  std::vector<double> state(spec.state_dim());
  std::vector<float> obs, view;  // the cells inside, in order
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      if (!slice.state(out.x[ix], out.y[iy], state.data())) continue;
      out.inside[static_cast<std::size_t>(iy) * n + ix] = 1;
      batch->SetState(0, state.data());
      obs.insert(obs.end(), batch->observations(), batch->observations() + obs_dim);
    }
  }
  const int64_t rows = static_cast<int64_t>(obs.size() / obs_dim);
  // g's view: its chain left to right, as SymmetryPolicy applies it
  view = obs;
  std::vector<float> next(view.size());
  for (const SymmetryTransform* t : g.chain) {
    if (rows == 0) break;
    t->TransformObs(view.data(), next.data(), rows);
    view.swap(next);
  }
  std::vector<float> v(rows), v_g(rows);
  if (rows > 0) {
    model.Value(obs.data(), rows, v.data());
    model.Value(view.data(), rows, v_g.data());
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.v.assign(cells, nan);
  out.v_g.assign(cells, nan);
  std::size_t row = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    if (!out.inside[c]) continue;
    out.v[c] = v[row];
    out.v_g[c] = v_g[row];
    ++row;
  }
  return out;
}

std::string LandscapeCsv(const Landscape& l) {
  std::string out = "x,y,inside,v,v_g,gap\n";
  char buf[160];
  for (int iy = 0; iy < l.n; ++iy) {
    for (int ix = 0; ix < l.n; ++ix) {
      const std::size_t c = static_cast<std::size_t>(iy) * l.n + ix;
      if (l.inside[c]) {
        // %.9g: a float32 reads back exactly
        std::snprintf(buf, sizeof(buf), "%.10g,%.10g,1,%.9g,%.9g,%.9g\n", l.x[ix], l.y[iy],
                      static_cast<double>(l.v[c]), static_cast<double>(l.v_g[c]),
                      static_cast<double>(l.v_g[c] - l.v[c]));
      } else {
        std::snprintf(buf, sizeof(buf), "%.10g,%.10g,0,nan,nan,nan\n", l.x[ix], l.y[iy]);
      }
      out += buf;
    }
  }
  return out;
}

}  // namespace symx
