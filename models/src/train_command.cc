// `symx train CONFIG.yaml`: the work split over threads and the files each
// model leaves behind (.pt, .json sidecar, .csv log). The config is read by
// train_config.cc, the sidecar written by train_sidecar.cc, the log by train_log.cc.
#include "symx/models/train_command.h"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "symx/models/a2c.h"
#include "symx/common/atomic_file.h"
#include "symx/common/mpi_jobs.h"
#include "symx/common/progress_line.h"
#include "symx/common/share_script.h"
#include "symx/common/stop_signals.h"
#include "symx/common/text_util.h"
#include "symx/common/worker_pool.h"
#include "hyperparameters.h"
#include "train_schema.h"
#include "train_config.h"
#include "train_log.h"
#include "train_ranks.h"
#include "train_sidecar.h"

namespace fs = std::filesystem;

namespace symx {
namespace {

constexpr int kExitInterrupted = 130;  // as symx run

struct Chunk {
  std::vector<uint64_t> seeds;
};

class Stop : public std::exception {};

// What the training threads share.
struct TrainRun {
  explicit TrainRun(const TrainConfig& config) : c(config) {}
  const TrainConfig& c;
  int64_t updates = 0;  // per model
  std::string run_key;
  std::vector<Chunk> chunks;
  std::atomic<int64_t>* env_steps_done = nullptr;  // the progress line's count
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards the rest
  std::string first_error;
  size_t next_chunk = 0;
  std::vector<std::string> summary;  // a line per finished model
  std::string engine;                 // "native engine", or "libtorch engine: " and why
  std::atomic<size_t> models_done{0};  // written, for the progress line
};

// The output folder exists and is writable (before hours of training, not
// after them); else one line on stderr and false.
bool PrepareOutput(const TrainConfig& c) {
  std::error_code ec;
  fs::create_directories(c.output, ec);
  if (ec || !fs::is_directory(c.output)) {
    std::cerr << "symx train: " << c.file << ": output: cannot create folder '" << c.output
              << "': " << ec.message() << "\n";
    return false;
  }
  if (::access(c.output.c_str(), W_OK) != 0) {
    std::cerr << "symx train: " << c.file << ": output: cannot write to folder '" << c.output
              << "': " << std::strerror(errno) << "\n";
    return false;
  }
  RemoveStaleTempFiles(c.output);  // left by a killed run
  return true;
}

// The seeds to train: those already trained with these settings are kept (resume).
// What another rank must share with rank 0 to write the same files: the run
// key (every setting that changes a model) and whether logs are written.
std::string PlanKey(const TrainConfig& c, const std::string& run_key) {
  return run_key + (c.log ? "|log" : "|no log");
}

std::vector<uint64_t> SeedsToTrain(const TrainConfig& c, const std::string& run_key) {
  std::error_code ec;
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
  return todo;
}

// balance: as many chunks as needed, spread evenly over the threads
std::vector<Chunk> MakeChunks(const std::vector<uint64_t>& todo, int ensemble, int threads) {
  std::vector<Chunk> chunks;
  const size_t n_chunks =
      todo.empty() ? 0 : std::max<size_t>((todo.size() + ensemble - 1) / ensemble, threads);
  for (size_t i = 0; i < n_chunks; ++i) {
    Chunk ch;
    for (size_t k = i; k < todo.size(); k += n_chunks) ch.seeds.push_back(todo[k]);
    if (!ch.seeds.empty()) chunks.push_back(std::move(ch));
  }
  return chunks;
}

// The .csv, .pt and .json of every model of a trained ensemble, written into
// `folder` (the output folder; on a rank other than 0, a folder of its own
// whose files go to rank 0: then `out` gets their names and the summary lines).
void WriteModels(TrainRun& run, const A2CEnsemble& ens, double wall, const std::string& folder,
                 EnsembleFiles* out = nullptr) {
  const TrainConfig& c = run.c;
  std::vector<double> eval_return;
  const std::vector<double> eval = ens.Evaluate(c.eval_episodes, &eval_return);
  const MachineInfo machine = ThisMachine();
  for (int i = 0; i < ens.num_models(); ++i) {
    SidecarResults r;
    r.seed = ens.seed(i);
    const fs::path base = fs::path(c.output) / ModelStem(r.seed);
    const fs::path written = fs::path(folder) / ModelStem(r.seed);
    const auto& eps = ens.episodes(i);
    r.train_success = WindowSuccess(eps, eps.size(), kLogWindow);
    r.train_return = WindowReturn(eps, eps.size(), kLogWindow);
    if (c.log) {
      WriteFileAtomically(written.string() + ".csv", TrainingLogCsv(eps, c.task->spec().episode_steps));
      if (out != nullptr) out->files.emplace_back(ModelStem(r.seed) + ".csv", "");
    }
    ens.Export(i, written.string() + ".pt");
    if (out != nullptr) out->files.emplace_back(ModelStem(r.seed) + ".pt", "");
    r.steps = ens.steps_per_model();
    r.episodes = eps.size();
    r.eval_success = eval[i];
    r.eval_return = eval_return[i];
    r.ensemble_size = ens.num_models();
    r.ensemble_wall_time_s = wall;
    r.engine = ens.engine();
    if (!ens.engine_reason().empty()) r.engine += " (" + ens.engine_reason() + ")";
    r.machine = machine;
    WriteFileAtomically(written.string() + ".json", SidecarJson(c, run.run_key, r));
    if (out != nullptr) out->files.emplace_back(ModelStem(r.seed) + ".json", "");
    std::string line = fmt::format("seed {:3d}: eval success {:5.1f}% (train last100 {:5.1f}%) -> {}.pt", r.seed,
                                   100.0 * eval[i], 100.0 * r.train_success, base.string());
    if (out != nullptr) {
      out->lines.push_back(std::move(line));
      continue;
    }
    std::lock_guard<std::mutex> lock(run.mutex);
    run.models_done.fetch_add(1);
    run.summary.push_back(std::move(line));
  }
}

// Trains one chunk as an ensemble and writes its models; throws Stop when
// asked to stop or when another thread failed.
void TrainChunk(TrainRun& run, const Chunk& chunk, const std::string& folder,
                EnsembleFiles* out = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  A2CEnsemble ens(chunk.seeds, run.c.hp, run.c.task, run.c.FastTanh());
  {
    std::lock_guard<std::mutex> lock(run.mutex);
    if (run.engine.empty()) {
      const std::string& why = ens.engine_reason();
      run.engine = std::string(ens.engine()) + " engine" + (why.empty() ? "" : ": " + why);
    }
  }
  const int64_t m = ens.num_models();
  int64_t reported = 0;
  ens.Train(run.updates, [&](int64_t done) {
    if (StopRequested().load()) throw Stop();
    if (done - reported >= 50 || done == run.updates) {
      *run.env_steps_done += (done - reported) * m * run.c.hp.n_envs * run.c.hp.n_steps;
      reported = done;
      if (run.failed) throw Stop();
    }
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteModels(run, ens, wall, folder, out);
}

// A training thread: chunks until none is left, a stop or a failure.
void Worker(TrainRun& run) {
  try {
    for (;;) {
      Chunk chunk;
      {
        std::lock_guard<std::mutex> lock(run.mutex);
        if (run.next_chunk >= run.chunks.size() || run.failed || StopRequested().load()) return;
        chunk = run.chunks[run.next_chunk++];
      }
      TrainChunk(run, chunk, run.c.output);
    }
  } catch (const Stop&) {
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(run.mutex);
    if (!run.failed) {
      run.first_error = OneLine(e.what());
      run.failed = true;
    }
  }
}

// Runs the workers on the pool symx run uses (runtime/worker_pool.h: always
// joined), with its progress line. A thread that cannot be
// created stops the run: the ones already started see `failed`, finish their
// current update batch and are joined. Returns that error, or "". Under
// mpirun, worker 0 hands chunks to the other ranks and writes what they send.
std::string RunWorkers(TrainRun& run, int threads, ProgressLine& line, MpiWorld& world) {
  if (run.chunks.empty() && !world.distributed()) return "";
  run.env_steps_done = &line.done();
  RankZeroJobs remote;
  remote.take = [&](int* index, std::string* seeds) {
    std::lock_guard<std::mutex> lock(run.mutex);
    if (run.next_chunk >= run.chunks.size() || run.failed || StopRequested().load()) return false;
    *index = static_cast<int>(run.next_chunk);
    *seeds = SeedsText(run.chunks[run.next_chunk++].seeds);
    return true;
  };
  remote.result = [&](int, int index, const std::string& message) {
    const EnsembleFiles files = UnpackEnsembleFiles(message);
    for (const auto& [name, data] : files.files) WriteFileAtomically((fs::path(run.c.output) / name).string(), data);
    const int64_t models = static_cast<int64_t>(run.chunks.at(static_cast<std::size_t>(index)).seeds.size());
    *run.env_steps_done += models * run.updates * run.c.hp.n_envs * run.c.hp.n_steps;
    std::lock_guard<std::mutex> lock(run.mutex);
    for (const auto& l : files.lines) run.summary.push_back(l);
    run.models_done.fetch_add(files.lines.size());
  };
  remote.error = [&](int rank, const std::string& error) {
    std::lock_guard<std::mutex> lock(run.mutex);
    if (!run.failed) {
      run.first_error = "rank " + std::to_string(rank) + ": " + OneLine(error);
      run.failed = true;
    }
  };
  remote.hello = [&](int, const std::string& run_key) {
    if (run_key != PlanKey(run.c, run.run_key)) {
      throw std::runtime_error(
          "its training settings differ from rank 0's (another config or another symx on that node)");
    }
  };
  const int serving = world.distributed() ? 1 : 0;
  std::atomic<bool> served{false};  // else the other ranks wait to be ended
  try {
    WorkerPool pool(serving + (run.chunks.empty() ? 0 : threads), &run.failed, [&](int index) {
      if (index < serving) {
        served = true;
        ServeJobs(world, remote);
      } else {
        Worker(run);
      }
    });
    pool.Join(&line);
  } catch (const std::exception& e) {
    run.failed = true;
    if (world.distributed() && !served) EndBeforeStart(world);
    return std::string("threads: ") + e.what() + "; lower threads";
  }
  return "";
}

// A rank other than 0 under mpirun: the same config; chunks (whole ensembles,
// grouped as a one-process run groups them) from rank 0, trained here into a
// folder of this process and sent to rank 0 as files. Prints nothing.
int TrainOtherRank(MpiWorld& world, const std::string& config_path) {
  TrainConfig c;
  std::string setup_error;
  std::string folder;
  try {
    c = ParseConfig(config_path);
    char pattern[] = "/tmp/symx-train-rank-XXXXXX";
    if (mkdtemp(pattern) == nullptr) {
      throw std::runtime_error(std::string("cannot make a folder in /tmp: ") + std::strerror(errno));
    }
    folder = pattern;
  } catch (const std::exception& e) {
    setup_error = OneLine(e.what());
  }
  TrainRun run(c);
  const int64_t per_update = static_cast<int64_t>(c.hp.n_envs) * c.hp.n_steps;
  run.updates = per_update > 0 ? (c.steps + per_update - 1) / per_update : 0;
  run.run_key = setup_error.empty() ? RunKey(c, run.updates * per_update) : "";
  std::atomic<int64_t> steps{0};
  run.env_steps_done = &steps;
  auto work = [&](int, const std::string& seeds, std::string* message) {
    Chunk chunk;
    chunk.seeds = ParseSeeds(seeds);
    EnsembleFiles files;
    try {
      TrainChunk(run, chunk, folder, &files);
    } catch (const Stop&) {
      return false;
    }
    for (auto& [name, data] : files.files) {
      const std::string path = (fs::path(folder) / name).string();
      data = ReadFile(path);
      fs::remove(path);
    }
    *message = PackEnsembleFiles(files);
    return true;
  };
  const int status = WorkForRankZero(world, std::max(1, c.threads), work, setup_error, PlanKey(c, run.run_key));
  std::error_code ec;
  if (!folder.empty()) fs::remove_all(folder, ec);
  return status;
}

// learning_curves.png from the folder's training logs (scripts/learning_curves.py);
// like symx run's figures, a failure (no python3 or matplotlib) is one warning line
void DrawLearningCurves(const std::string& folder) {
  const std::string script = ShareScriptPath("learning_curves.py");
  std::string error = "learning_curves.py not found next to the symx binary (share/symx)";
  if (!script.empty() && RunPythonScript(script, {folder, "--quiet"}, &error)) {
    std::cout << "train: learning curves: " << (fs::path(folder) / "learning_curves.png").string() << "\n";
  } else {
    std::cerr << "symx train: warning: no learning curves drawn: " << error << "\n";
  }
}

}  // namespace

int RunTrainCommand(const std::string& config_path, bool show_progress) {
  const StopOnSignals signals;
  bool quiet = false;
  const std::string missing = MpiWorld::MissingMpi(&quiet);
  if (!missing.empty()) {
    if (!quiet) std::cerr << "symx train: " << missing << "\n";
    return 1;
  }
  std::unique_ptr<MpiWorld> world;
  try {
    world = std::make_unique<MpiWorld>();
  } catch (const std::exception& e) {
    std::cerr << "symx train: " << OneLine(e.what()) << "\n";
    return 1;
  }
  if (world->rank() > 0) return TrainOtherRank(*world, config_path);
  TrainConfig c;
  try {
    c = ParseConfig(config_path);
  } catch (const std::exception& e) {
    std::string what = e.what();
    std::cerr << "symx train: " << OneLine(what) << "\n";
    if (world->distributed()) EndBeforeStart(*world);
    return 1;
  }
  if (!PrepareOutput(c)) {
    if (world->distributed()) EndBeforeStart(*world);
    return 1;
  }

  const int64_t per_update = static_cast<int64_t>(c.hp.n_envs) * c.hp.n_steps;
  TrainRun run(c);
  run.updates = (c.steps + per_update - 1) / per_update;
  const int64_t steps = run.updates * per_update;
  run.run_key = RunKey(c, steps);
  const std::vector<uint64_t> todo = SeedsToTrain(c, run.run_key);
  const int threads = std::max(1, std::min<int>(c.threads, static_cast<int>(todo.size())));
  run.chunks = MakeChunks(todo, c.ensemble, threads);

  const std::string binding = world->BindingWarning(threads);
  if (!binding.empty()) std::cerr << "symx train: " << binding << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  ProgressLine line("train", "env steps", steps * static_cast<int64_t>(todo.size()), show_progress);
  line.set_note([&run, n = todo.size()] {
    return "models " + std::to_string(run.models_done.load()) + "/" + std::to_string(n) + " written";
  });
  const std::string thread_error = RunWorkers(run, threads, line, *world);
  if (!thread_error.empty()) {
    std::cerr << "symx train: " << c.file << ": " << OneLine(thread_error) << "\n";
    return 1;
  }
  if (run.failed) {
    std::cerr << "symx train: " << c.file << ": training failed: " << run.first_error << "\n";
    return 1;
  }
  if (StopRequested().load()) {
    std::cerr << "symx train: interrupted; " << run.summary.size() << " of " << todo.size()
              << " models finished and kept in " << c.output << "; resume with: symx train " << c.file << "\n";
    return kExitInterrupted;
  }
  std::sort(run.summary.begin(), run.summary.end());
  for (const auto& line : run.summary) std::cout << line << "\n";
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string ranks = world->distributed() ? fmt::format(" on {} ranks", world->size()) : "";
  const std::string engine = run.engine.empty() ? "" : ", " + run.engine;
  std::cout << fmt::format("train: {} models x {} steps in {:.1f} s ({} threads{}{}) -> {}\n",
                           todo.size(), steps, total, threads, ranks, engine, c.output);
  if (c.log && c.figures) DrawLearningCurves(c.output);
  return 0;
}

int PrintTrainSchema() {
  TrainConfig defaults;
  SchemaTable top, hyperparameters("hyperparameters.");
  VisitTrainFields(top, defaults);
  VisitHyperParams(hyperparameters, defaults.hp);
  std::cout << SchemaTable::Header() << top.rows() << hyperparameters.rows();
  return 0;
}

}  // namespace symx
