// Batch consistency: `symx run` calls every transform on whole batches, while
// the other checks call it one row at a time. A plugin that ignores the row
// offset, writes only some rows or puts NaN into one row of a batch passes
// those and still changes a run's numbers; this check calls each transform on
// batches of several sizes, rows in shuffled order (and, for calls with two
// inputs, paired with rows of another shuffle), and compares every row with
// the same transform called on that row alone, within the tolerance.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "symx/envs/seeding.h"
#include "symx/runtime/verifier.h"

namespace symx {
namespace {

// what an output row holds before the call: a row the plugin does not write stays this
constexpr float kUnwritten = 1.0e30f;

class BatchAccumulator {
 public:
  BatchAccumulator(double tolerance, int obs_dim, int act_dim) : tolerance_(tolerance) {
    r_.name = "batch consistency";
    r_.per_index.assign(obs_dim + act_dim, 0.0);
  }

  // batch and single: n rows of dim floats; offset: where this output's indices start in per_index
  void Compare(const std::string& call, int n, int dim, int offset, const float* batch, const float* single,
               const std::vector<TaskState>& sources) {
    for (int row = 0; row < n; ++row) {
      double worst = 0;
      int index = 0;
      for (int i = 0; i < dim; ++i) {
        const float b = batch[row * dim + i];
        const double d = std::isfinite(b) ? std::abs(static_cast<double>(b) - single[row * dim + i])
                                          : std::numeric_limits<double>::infinity();
        r_.per_index[offset + i] = std::max(r_.per_index[offset + i], d);
        if (d > worst || std::isnan(d)) {
          worst = d;
          index = i;
        }
      }
      const bool finite = std::isfinite(worst);
      Record(worst, offset + index, sources[row],
             call + " on a batch of " + std::to_string(n) + " shuffled rows: row " + std::to_string(row) +
                 (finite ? " differs from its single-row result" : " is not finite"));
    }
  }

  // a call that threw (the loader refuses NaN/Inf output): all its rows fail
  void Failed(const std::string& call, int n, int offset, const TaskState& source, const std::string& what) {
    for (int row = 0; row < n; ++row) {
      Record(std::numeric_limits<double>::infinity(), offset, source,
             call + " on a batch of " + std::to_string(n) + " shuffled rows failed: " + what);
    }
  }

  CheckResult result() const { return r_; }

 private:
  void Record(double residual, int index, const TaskState& s, const std::string& detail) {
    ++r_.states;
    if (residual <= tolerance_) ++r_.within;
    if (residual > r_.max_residual || r_.worst_index < 0) {
      r_.max_residual = residual;
      r_.worst_index = index;
      r_.worst_state = s.state;
      r_.worst_action = s.action;
      r_.worst_detail = detail;
    }
  }

  double tolerance_;
  CheckResult r_;
};

// rows `rows` of a pool of dim-float rows, gathered into one batch
std::vector<float> Gather(const std::vector<float>& pool, const std::vector<int>& rows, int dim) {
  std::vector<float> out(rows.size() * dim);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::copy(pool.begin() + rows[r] * dim, pool.begin() + (rows[r] + 1) * dim, out.begin() + r * dim);
  }
  return out;
}

std::vector<int> Shuffled(int pool, int n, SplitMix64& rng) {
  std::vector<int> order(pool);
  std::iota(order.begin(), order.end(), 0);
  for (int i = pool - 1; i > 0; --i) std::swap(order[i], order[rng.Next() % (i + 1)]);
  order.resize(n);
  return order;
}

}  // namespace

CheckResult CheckBatchConsistency(const std::vector<const SymmetryTransform*>& chain,
                                  const VerifyOptions& options) {
  const Task& task = *options.task;
  const int obs_dim = task.spec().obs_dim, act_dim = task.spec().act_dim;
  BatchAccumulator acc(options.tolerance, obs_dim, act_dim);
  const std::vector<int> sizes = VerifyBatchSizes(options);
  const int pool = sizes.back();
  const int links = static_cast<int>(chain.size());

  // a pool of interior states; stages[j]: the input of link j for every pool row (single-row calls)
  SplitMix64 rng(options.seed ^ 0xBA7C4ULL);
  const std::unique_ptr<TaskBatch> env = task.MakeBatch(1);
  std::vector<TaskState> states(pool);
  std::vector<std::vector<float>> stages(links + 1, std::vector<float>(pool * obs_dim));
  std::vector<float> actions(pool * act_dim);
  for (int p = 0; p < pool; ++p) {
    TaskState& s = states[p];
    s.state.resize(task.spec().state_dim());
    s.action.resize(act_dim);
    task.SampleState(rng, false, s.state.data(), s.action.data());
    std::copy(s.action.begin(), s.action.end(), actions.begin() + p * act_dim);
    env->SetState(0, s.state.data());
    std::copy(env->observations(), env->observations() + obs_dim, stages[0].begin() + p * obs_dim);
    for (int j = 0; j < links; ++j) {
      chain[j]->TransformObs(&stages[j][p * obs_dim], &stages[j + 1][p * obs_dim], 1);
    }
  }

  for (const int n : sizes) {
    const std::vector<int> rows = Shuffled(pool, n, rng), other = Shuffled(pool, n, rng);
    std::vector<TaskState> sources(n);
    for (int r = 0; r < n; ++r) sources[r] = states[rows[r]];
    std::vector<float> obs_out(n * obs_dim), act_out(n * act_dim), single_obs(n * obs_dim),
        single_act(n * act_dim);
    // runs one batched call and its n single-row calls, and compares them
    auto check = [&](const std::string& call, bool action, auto&& batched, auto&& one_row) {
      std::vector<float>& out = action ? act_out : obs_out;
      std::vector<float>& single = action ? single_act : single_obs;
      const int dim = action ? act_dim : obs_dim;
      std::fill(out.begin(), out.end(), kUnwritten);
      std::fill(single.begin(), single.end(), kUnwritten);
      for (int r = 0; r < n; ++r) one_row(r, &single[r * dim]);
      try {
        batched(out.data());
      } catch (const PluginError& e) {
        acc.Failed(call, n, action ? obs_dim : 0, sources[0], e.what());
        return;
      }
      acc.Compare(call, n, dim, action ? obs_dim : 0, out.data(), single.data(), sources);
    };

    for (int j = 0; j < links; ++j) {
      const SymmetryTransform& t = *chain[j];
      const std::string who = " of '" + t.name() + "'";
      const std::vector<float> in = Gather(stages[j], rows, obs_dim), in2 = Gather(stages[j], other, obs_dim),
                               act = Gather(actions, other, act_dim);
      check("transform_obs" + who, false, [&](float* out) { t.TransformObs(in.data(), out, n); },
            [&](int r, float* out) { t.TransformObs(&in[r * obs_dim], out, 1); });
      if (t.state_dependent()) {
        check("transform_obs_with" + who, false,
              [&](float* out) { t.TransformObsWith(in.data(), in2.data(), out, n); },
              [&](int r, float* out) { t.TransformObsWith(&in[r * obs_dim], &in2[r * obs_dim], out, 1); });
      }
      check("transform_action" + who, true,
            [&](float* out) { t.TransformAction(in.data(), act.data(), out, n); },
            [&](int r, float* out) { t.TransformAction(&in[r * obs_dim], &act[r * act_dim], out, 1); });
    }
    if (links < 2) continue;
    // the chain as `symx run` applies it: each link on the whole batch in turn
    const std::vector<float> in = Gather(stages[0], rows, obs_dim), act = Gather(actions, other, act_dim);
    check("the chain's forward map", false,
          [&](float* out) {
            std::vector<float> x = in, y(x.size());
            for (const auto* t : chain) {
              t->TransformObs(x.data(), y.data(), n);
              x.swap(y);
            }
            std::copy(x.begin(), x.end(), out);
          },
          [&](int r, float* out) {
            std::copy(&stages[links][rows[r] * obs_dim], &stages[links][(rows[r] + 1) * obs_dim], out);
          });
    check("the chain's action map", true,
          [&](float* out) {
            std::vector<float> x = act, y(x.size());
            for (int j = links - 1; j >= 0; --j) {
              const std::vector<float> stage = Gather(stages[j], rows, obs_dim);
              chain[j]->TransformAction(stage.data(), x.data(), y.data(), n);
              x.swap(y);
            }
            std::copy(x.begin(), x.end(), out);
          },
          [&](int r, float* out) {
            std::vector<float> x(act.begin() + r * act_dim, act.begin() + (r + 1) * act_dim), y(act_dim);
            for (int j = links - 1; j >= 0; --j) {
              chain[j]->TransformAction(&stages[j][rows[r] * obs_dim], x.data(), y.data(), 1);
              x.swap(y);
            }
            std::copy(x.begin(), x.end(), out);
          });
  }
  return acc.result();
}

}  // namespace symx
