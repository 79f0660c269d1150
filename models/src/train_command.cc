// `symx train CONFIG.yaml`: config parsing, the work split over threads, and
// the files each model leaves behind (.pt, .json sidecar, .csv log).
#include "symx/models/train_command.h"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "symx/models/a2c.h"
#include "symx/models/sidecar_json.h"
#include "symx/models/trainer_version.h"
#include "symx/runtime/atomic_file.h"
#include "symx/runtime/paths.h"
#include "symx/runtime/stop_signals.h"
#include "symx/runtime/text_util.h"
#include "symx/envs/task_registry.h"
#include "symx/envs/widowx_task.h"
#include "symx/runtime/task_config.h"
#include "symx/runtime/yaml_reader.h"

namespace fs = std::filesystem;

namespace symx {
namespace {

struct TrainConfig {
  std::string file;
  std::shared_ptr<const Task> task;  // `task:` and its own keys (runtime/task_config.h)
  std::vector<uint64_t> seeds;
  int64_t steps = 3000000;
  int ensemble = 50;
  int threads = 2;
  std::string output;  // resolved
  bool log = true;
  int eval_episodes = 100;
  bool overwrite = false;
  A2CHyperParams hp;
};

// beside `task:` and the task's own keys
const std::vector<std::string> kRootKeys = {"seeds",  "steps",         "ensemble",  "threads",
                                            "output", "log",           "eval_episodes",
                                            "overwrite", "hyperparameters"};
const std::vector<std::string> kHyperKeys = {
    "n_envs",        "n_steps",   "learning_rate", "gamma",         "gae_lambda",
    "vf_coef",       "ent_coef",  "max_grad_norm", "rms_alpha",     "rms_eps",
    "hidden",        "log_std_init", "normalize_obs", "normalize_reward", "clip_obs",
    "clip_reward",   "norm_epsilon"};

// environments one ensemble may step at once (models x n_envs, models x eval_episodes)
constexpr int64_t kMaxEnsembleSlots = 1000000;

template <typename T>
T GetChecked(const YamlMap& map, const std::string& key, T fallback, T low, T high,
             const char* what) {
  auto v = map.Find(key);
  if (!v) return fallback;
  const T x = v->As<T>();
  if (!(x >= low && x <= high)) v->Fail(fmt::format("expected {}, got {}", what, x));
  return x;
}

TrainConfig ParseConfig(const std::string& path) {
  TrainConfig c;
  c.file = path;
  const YamlDocument doc = YamlDocument::Load(path);
  const YamlValue root = doc.root();
  if (!root.IsMap()) root.Fail("expected a map of training settings");
  const YamlMap map(root, TaskSectionKeys(root, kRootKeys));
  map.Child("task");  // required here: a model is trained for one named task
  c.task = ReadTaskSection(map);

  const YamlValue seeds = map.Child("seeds");
  if (seeds.IsMap()) {
    const YamlMap s(seeds, {"first", "count"});
    const uint64_t first = s.Get<uint64_t>("first", 0);
    const int64_t count = s.Get<int64_t>("count");
    if (count < 1 || count > 100000) s.Child("count").Fail("expected a count from 1 to 100000");
    // seeds are uint64: first + count - 1 must not wrap past 2^64 - 1 to 0
    constexpr uint64_t kMaxSeed = std::numeric_limits<uint64_t>::max();
    if (first > kMaxSeed - static_cast<uint64_t>(count - 1)) {
      s.Child("count").Fail(fmt::format(
          "seeds.first {} with seeds.count {} runs past the largest seed {} (expected "
          "seeds.first + seeds.count - 1 <= {})",
          first, count, kMaxSeed, kMaxSeed));
    }
    for (int64_t i = 0; i < count; ++i) c.seeds.push_back(first + static_cast<uint64_t>(i));
  } else {
    c.seeds = seeds.AsList<uint64_t>();
    if (c.seeds.empty()) seeds.Fail("expected {first, count} or a non-empty list of seeds");
    std::vector<uint64_t> sorted = c.seeds;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      seeds.Fail("expected distinct seeds (a seed is listed twice)");
    }
  }

  c.steps = GetChecked<int64_t>(map, "steps", 3000000, 1, int64_t{1} << 40,
                                "a positive number of environment steps per model");
  c.ensemble = GetChecked<int>(map, "ensemble", 50, 1, 10000, "a positive ensemble size");
  c.threads = GetChecked<int>(map, "threads", 2, 1, 256, "a thread count from 1 to 256");
  c.log = map.Get<bool>("log", true);
  c.overwrite = map.Get<bool>("overwrite", false);
  c.eval_episodes = GetChecked<int>(map, "eval_episodes", 100, 0, 100000,
                                    "a number of evaluation episodes >= 0");

  const YamlValue output = map.Child("output");
  fs::path out = output.As<std::string>();
  if (out.empty()) output.Fail("expected a folder path");
  c.output = ResolvePath(out.string(), fs::path(path).parent_path().string());
  std::error_code ec;
  if (fs::exists(c.output, ec) && !fs::is_directory(c.output, ec)) {
    output.Fail("expected a folder, but '" + c.output + "' is a file");
  }

  if (auto hv = map.Find("hyperparameters")) {
    const YamlMap h(*hv, kHyperKeys);
    A2CHyperParams& p = c.hp;
    p.n_envs = GetChecked<int>(h, "n_envs", p.n_envs, 1, 4096, "an env count from 1 to 4096");
    p.n_steps = GetChecked<int>(h, "n_steps", p.n_steps, 1, 4096, "a rollout length from 1 to 4096");
    p.learning_rate = GetChecked<double>(h, "learning_rate", p.learning_rate, 1e-12, 1.0,
                                         "a learning rate in (0, 1]");
    p.gamma = GetChecked<double>(h, "gamma", p.gamma, 0.0, 1.0, "a discount in [0, 1]");
    p.gae_lambda = GetChecked<double>(h, "gae_lambda", p.gae_lambda, 0.0, 1.0, "a value in [0, 1]");
    p.vf_coef = GetChecked<double>(h, "vf_coef", p.vf_coef, 0.0, 1e6, "a coefficient >= 0");
    p.ent_coef = GetChecked<double>(h, "ent_coef", p.ent_coef, -1e6, 1e6, "a finite coefficient");
    p.max_grad_norm = GetChecked<double>(h, "max_grad_norm", p.max_grad_norm, 0.0, 1e12,
                                         "a norm in (0, 1e12]");
    // 0 used to mean "no clipping" silently; SB3 has no such convention
    if (p.max_grad_norm == 0.0) {
      h.Child("max_grad_norm")
          .Fail("expected a norm > 0, got 0 (omit the key for the default 0.5, or use a large "
                "value such as 1e12 to effectively disable clipping)");
    }
    p.rms_alpha = GetChecked<double>(h, "rms_alpha", p.rms_alpha, 0.0, 1.0, "a value in [0, 1]");
    p.rms_eps = GetChecked<double>(h, "rms_eps", p.rms_eps, 1e-20, 1.0, "a value in (0, 1]");
    p.hidden = GetChecked<int>(h, "hidden", p.hidden, 1, 4096, "a layer width from 1 to 4096");
    p.log_std_init = GetChecked<double>(h, "log_std_init", p.log_std_init, -20.0, 20.0,
                                        "a value in [-20, 20]");
    p.normalize_obs = h.Get<bool>("normalize_obs", p.normalize_obs);
    p.normalize_reward = h.Get<bool>("normalize_reward", p.normalize_reward);
    p.clip_obs = GetChecked<double>(h, "clip_obs", p.clip_obs, 1e-6, 1e12, "a positive clip");
    p.clip_reward = GetChecked<double>(h, "clip_reward", p.clip_reward, 1e-6, 1e12, "a positive clip");
    p.norm_epsilon = GetChecked<double>(h, "norm_epsilon", p.norm_epsilon, 0.0, 1.0,
                                        "a value in [0, 1]");
  }
  // an ensemble steps all its models' environments at once, in training and in
  // its final evaluation: bound what that asks for, as env.batch is for symx run
  const int64_t models = std::min<int64_t>(c.ensemble, static_cast<int64_t>(c.seeds.size()));
  const auto bound = [&](const char* key, int64_t per_model, const char* what) {
    const int64_t slots = models * per_model;
    if (slots <= kMaxEnsembleSlots) return;
    const std::string message = fmt::format(
        "an ensemble of {} models would step {} environments at once {} (limit {}): lower ensemble or {}",
        models, slots, what, kMaxEnsembleSlots, key);
    if (auto v = map.Find("ensemble")) v->Fail(message);
    map.value().Fail(message);
  };
  bound("hyperparameters.n_envs", c.hp.n_envs, "while training");
  bound("eval_episodes", c.eval_episodes, "in its evaluation");
  return c;
}

// The task's options as sidecar lines: `  "start": "fixed",` and list options
// as number arrays (`  "base_range": [-3.14, 3.14],`).
std::string TaskOptionsJson(const Task& task) {
  std::string out;
  const TaskEntry* entry = FindTask(task.spec().name);
  for (const auto& [key, value] : task.Options()) {
    bool list = false;
    for (const auto& o : entry->options) list = list || (o.key == key && o.list);
    std::string json = JsonString(value);
    if (list) {
      std::istringstream in(value);
      json = "[";
      for (std::string item; in >> item;) json += (json.size() > 1 ? ", " : "") + item;
      json += "]";
    }
    out += "  " + JsonString(key) + ": " + json + ",\n";
  }
  return out;
}

std::string ModelStem(uint64_t seed) { return fmt::format("a2c_seed{:03d}", seed); }

// low, high: the task's action bounds (one pair for every component)
std::string HyperJson(const A2CHyperParams& p, float low, float high) {
  return fmt::format(
      "{{\"algorithm\": \"A2C\", \"n_envs\": {}, \"n_steps\": {}, \"learning_rate\": {}, "
      "\"lr_schedule\": \"constant\", \"gamma\": {}, \"gae_lambda\": {}, \"vf_coef\": {}, "
      "\"ent_coef\": {}, \"max_grad_norm\": {}, \"optimizer\": \"RMSprop\", \"rms_alpha\": {}, "
      "\"rms_eps\": {}, \"normalize_advantage\": false, \"net_arch\": {{\"pi\": [{}, {}], "
      "\"vf\": [{}, {}]}}, \"activation\": \"tanh\", \"ortho_init\": true, \"log_std_init\": {}, "
      "\"normalize_obs\": {}, \"normalize_reward\": {}, \"clip_obs\": {}, \"clip_reward\": {}, "
      "\"norm_epsilon\": {}, \"action_clip\": [{}, {}]}}",
      p.n_envs, p.n_steps, p.learning_rate, p.gamma, p.gae_lambda, p.vf_coef, p.ent_coef,
      p.max_grad_norm, p.rms_alpha, p.rms_eps, p.hidden, p.hidden, p.hidden, p.hidden,
      p.log_std_init, p.normalize_obs, p.normalize_reward, p.clip_obs, p.clip_reward,
      p.norm_epsilon, low, high);
}

// What must match for an existing model to count as done (resume): a hash of
// the settings that change what a seed trains into.
std::string RunKey(const TrainConfig& c, int64_t steps) {
  const Task& task = *c.task;
  std::string task_key;
  if (const auto* widowx = dynamic_cast<const WidowXReachTask*>(&task)) {
    // the key of trainer 2.0.0 before tasks were a registry, so that its models still count as done
    const WidowXReachOptions& o = widowx->options();
    task_key = fmt::format("{}|{}", StartModeName(o.start),
                           o.start == StartMode::kRandomBase ? fmt::format("{},{}", o.base_low, o.base_high)
                                                             : std::string("-"));
  } else {
    task_key = "task=" + task.spec().name;
    for (const auto& [k, v] : task.Options()) task_key += "," + k + "=" + v;
  }
  const TaskSpec& spec = task.spec();
  const std::string key = fmt::format("{}|{}|{}|{}|{}", kTrainerVersion, task_key, steps, c.eval_episodes,
                                      HyperJson(c.hp, spec.action_low[0], spec.action_high[0]));
  return Fnv1aHex(key);
}

double WindowSuccess(const std::vector<EpisodeRecord>& eps, size_t end, size_t window) {
  const size_t begin = end > window ? end - window : 0;
  if (end == begin) return 0.0;
  size_t hits = 0;
  for (size_t i = begin; i < end; ++i) hits += eps[i].success ? 1 : 0;
  return static_cast<double>(hits) / static_cast<double>(end - begin);
}

double WindowReturn(const std::vector<EpisodeRecord>& eps, size_t end, size_t window) {
  const size_t begin = end > window ? end - window : 0;
  if (end == begin) return 0.0;
  double total = 0.0;
  for (size_t i = begin; i < end; ++i) total += eps[i].raw_return;
  return total / static_cast<double>(end - begin);
}

constexpr size_t kLogWindow = 100;   // episodes averaged per log row
constexpr size_t kLogEvery = 1000;   // episodes between log rows

std::string TrainingLogCsv(const std::vector<EpisodeRecord>& eps, int steps_per_episode) {
  std::string csv = "episodes,steps,mean_return_last100,success_50mm_last100\n";
  for (size_t end = kLogEvery; end <= eps.size(); end += kLogEvery) {
    csv += fmt::format("{},{},{:.4f},{:.3f}\n", end, end * steps_per_episode,
                       WindowReturn(eps, end, kLogWindow), WindowSuccess(eps, end, kLogWindow));
  }
  if (eps.size() % kLogEvery != 0) {
    const size_t end = eps.size();
    csv += fmt::format("{},{},{:.4f},{:.3f}\n", end, end * steps_per_episode,
                       WindowReturn(eps, end, kLogWindow), WindowSuccess(eps, end, kLogWindow));
  }
  return csv;
}

constexpr int kExitInterrupted = 130;  // as symx run

struct Chunk {
  std::vector<uint64_t> seeds;
};

class Stop : public std::exception {};

// Whether the sidecar `json` records a model trained with `run_key`: its
// top-level "run_key" field, read by a strict JSON reader (a truncated or
// hand-edited file does not count, and neither does the key elsewhere).
bool SidecarHasRunKey(const fs::path& json, const std::string& run_key) {
  try {
    const auto fields = JsonTopLevelStrings(ReadFile(json.string()));
    const auto it = fields.find("run_key");
    return it != fields.end() && it->second == run_key;
  } catch (const std::exception&) {
    return false;
  }
}

// The config as the sidecar records it: relative to the model folder, so that
// shipped files hold no path of the machine that trained them.
std::string ConfigForSidecar(const TrainConfig& c) {
  std::error_code ec;
  const fs::path config = fs::weakly_canonical(fs::absolute(c.file), ec);
  const fs::path folder = fs::weakly_canonical(fs::absolute(c.output), ec);
  fs::path rel = ec ? fs::path() : config.lexically_relative(folder);
  if (rel.empty()) rel = fs::path(c.file).filename();  // other root: the name alone
  return rel.generic_string();
}


}  // namespace

int RunTrainCommand(const std::string& config_path, bool show_progress) {
  const StopOnSignals signals;
  TrainConfig c;
  try {
    c = ParseConfig(config_path);
  } catch (const std::exception& e) {
    std::string what = e.what();
    std::cerr << "symx train: " << OneLine(what) << "\n";
    return 1;
  }
  std::error_code ec;
  fs::create_directories(c.output, ec);
  if (ec || !fs::is_directory(c.output)) {
    std::cerr << "symx train: " << c.file << ": output: cannot create folder '" << c.output
              << "': " << ec.message() << "\n";
    return 1;
  }
  // before hours of training, not after them
  if (::access(c.output.c_str(), W_OK) != 0) {
    std::cerr << "symx train: " << c.file << ": output: cannot write to folder '" << c.output
              << "': " << std::strerror(errno) << "\n";
    return 1;
  }
  RemoveStaleTempFiles(c.output);  // left by a killed run

  const int64_t per_update = static_cast<int64_t>(c.hp.n_envs) * c.hp.n_steps;
  const int64_t updates = (c.steps + per_update - 1) / per_update;
  const int64_t steps = updates * per_update;
  const std::string run_key = RunKey(c, steps);

  // seeds already trained with these settings are kept (resume)
  std::vector<uint64_t> todo;
  int skipped = 0;
  for (uint64_t seed : c.seeds) {
    const fs::path json = fs::path(c.output) / (ModelStem(seed) + ".json");
    const fs::path pt = fs::path(c.output) / (ModelStem(seed) + ".pt");
    bool done = false;
    if (!c.overwrite && fs::is_regular_file(json, ec) && fs::is_regular_file(pt, ec)) {
      done = SidecarHasRunKey(json, run_key);
    }
    if (done) {
      ++skipped;
    } else {
      todo.push_back(seed);
    }
  }
  if (skipped > 0) {
    std::cout << "train: " << skipped << " of " << c.seeds.size()
              << " models already trained with these settings in " << c.output << ", kept\n";
  }

  std::vector<Chunk> chunks;
  const int threads = std::max(1, std::min<int>(c.threads, static_cast<int>(todo.size())));
  // balance: as many chunks as needed, spread evenly over the threads
  const size_t n_chunks =
      todo.empty() ? 0 : std::max<size_t>((todo.size() + c.ensemble - 1) / c.ensemble, threads);
  for (size_t i = 0; i < n_chunks; ++i) {
    Chunk ch;
    for (size_t k = i; k < todo.size(); k += n_chunks) ch.seeds.push_back(todo[k]);
    if (!ch.seeds.empty()) chunks.push_back(std::move(ch));
  }

  const TaskSpec& spec = c.task->spec();

  std::atomic<int64_t> model_updates_done{0};
  const int64_t model_updates_total = updates * static_cast<int64_t>(todo.size());
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::string first_error;
  size_t next_chunk = 0;
  std::vector<std::string> summary;
  const auto t0 = std::chrono::steady_clock::now();

  auto worker = [&]() {
    try {
      for (;;) {
        Chunk chunk;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (next_chunk >= chunks.size() || failed || StopRequested().load()) return;
          chunk = chunks[next_chunk++];
        }
        const auto start = std::chrono::steady_clock::now();
        A2CEnsemble ens(chunk.seeds, c.hp, c.task);
        const int64_t m = ens.num_models();
        int64_t reported = 0;
        ens.Train(updates, [&](int64_t done) {
          if (StopRequested().load()) throw Stop();
          if (done - reported >= 50 || done == updates) {
            model_updates_done += (done - reported) * m;
            reported = done;
            if (failed) throw Stop();
          }
        });
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::vector<double> eval_return;
        const std::vector<double> eval = ens.Evaluate(c.eval_episodes, &eval_return);
        for (int i = 0; i < ens.num_models(); ++i) {
          const uint64_t seed = ens.seed(i);
          const fs::path base = fs::path(c.output) / ModelStem(seed);
          const auto& eps = ens.episodes(i);
          const double train_success = WindowSuccess(eps, eps.size(), kLogWindow);
          const double train_return = WindowReturn(eps, eps.size(), kLogWindow);
          if (c.log) {
            WriteFileAtomically(base.string() + ".csv", TrainingLogCsv(eps, spec.episode_steps));
          }
          ens.Export(i, base.string() + ".pt");
          const std::string json = fmt::format(
              "{{\n  \"format\": \"symx-actor-critic\",\n  \"file\": \"{}.pt\",\n  \"obs_dim\": {},\n"
              "  \"act_dim\": {},\n  \"seed\": {},\n  \"task\": \"{}\",\n{}"
              "  \"steps\": {},\n  \"episodes\": {},\n"
              "  \"train_success_50mm_last100\": {:.4f},\n  \"train_mean_return_last100\": {:.4f},\n"
              "  \"eval_episodes\": {},\n  \"eval_success_50mm\": {:.4f},\n  \"eval_mean_return\": {:.4f},\n"
              "  \"eval_policy\": \"deterministic (policy mean, clipped to the action bounds); episodes from index {} of the seed's training stream, never trained on\",\n"
              "  \"hyperparameters\": {},\n  \"trainer\": \"{}\",\n  \"trainer_version\": \"{}\",\n"
              "  \"ensemble_size\": {},\n  \"ensemble_wall_time_s\": {:.2f},\n  \"config\": {},\n"
              "  \"run_key\": {}\n}}\n",
              ModelStem(seed), spec.obs_dim, spec.act_dim, seed, spec.name, TaskOptionsJson(*c.task),
              ens.steps_per_model(), eps.size(), train_success, train_return,
              c.eval_episodes, eval[i], eval_return[i], A2CEnsemble::kEvalEpisodeBase,
              HyperJson(c.hp, spec.action_low[0], spec.action_high[0]), "symx_train (LibTorch A2C, batched ensemble)", kTrainerVersion,
              ens.num_models(), wall, JsonString(ConfigForSidecar(c)),
              JsonString(run_key));
          WriteFileAtomically(base.string() + ".json", json);
          std::lock_guard<std::mutex> lock(mutex);
          summary.push_back(fmt::format("seed {:3d}: eval success {:5.1f}% (train last100 {:5.1f}%) -> {}.pt",
                                        seed, 100.0 * eval[i], 100.0 * train_success, base.string()));
        }
      }
    } catch (const Stop&) {
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failed) {
        first_error = OneLine(e.what());
        failed = true;
      }
    }
  };

  // Start the workers. A thread that cannot be created stops the run: the
  // ones already started see `failed`, finish their current update batch and
  // are joined (a std::thread destroyed while joinable would terminate).
  std::mutex done_mutex;
  std::condition_variable done_cv;
  int running = 0;
  std::string thread_error;
  std::vector<std::thread> pool;
  for (int i = 0; i < threads && !chunks.empty(); ++i) {
    try {
      {
        std::lock_guard<std::mutex> lock(done_mutex);
        ++running;
      }
      pool.emplace_back([&] {
        worker();
        std::lock_guard<std::mutex> lock(done_mutex);
        --running;
        done_cv.notify_all();
      });
    } catch (const std::exception& e) {
      {
        std::lock_guard<std::mutex> lock(done_mutex);
        --running;
      }
      thread_error = fmt::format("threads: cannot start training thread {} of {} ({}); lower threads",
                                 i + 1, threads, e.what());
      failed = true;
      break;
    }
  }
  const bool display = show_progress && ::isatty(STDERR_FILENO);
  if (display && !pool.empty()) {
    std::unique_lock<std::mutex> lock(done_mutex);
    while (running > 0) {
      done_cv.wait_for(lock, std::chrono::seconds(1));
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double frac = model_updates_total > 0
                              ? static_cast<double>(model_updates_done) / model_updates_total
                              : 1.0;
      const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
      std::fprintf(stderr, "\rtrain: %zu models, %.1fM / %.1fM env steps (%.0f%%), %.0f s, eta %.0f s   ",
                   todo.size(), model_updates_done * per_update / 1e6,
                   model_updates_total * per_update / 1e6, 100.0 * frac, elapsed, eta);
      std::fflush(stderr);
    }
    std::fprintf(stderr, "\n");
  }
  for (auto& t : pool) t.join();

  if (!thread_error.empty()) {
    std::cerr << "symx train: " << c.file << ": " << OneLine(thread_error) << "\n";
    return 1;
  }
  if (failed) {
    std::cerr << "symx train: " << c.file << ": training failed: " << first_error << "\n";
    return 1;
  }
  if (StopRequested().load()) {
    std::cerr << "symx train: interrupted; " << summary.size() << " of " << todo.size()
              << " models finished and kept in " << c.output << "; resume with: symx train " << c.file << "\n";
    return kExitInterrupted;
  }
  std::sort(summary.begin(), summary.end());
  for (const auto& line : summary) std::cout << line << "\n";
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << fmt::format("train: {} models x {} steps in {:.1f} s ({} threads) -> {}\n",
                           todo.size(), steps, total, threads, c.output);
  return 0;
}

}  // namespace symx
