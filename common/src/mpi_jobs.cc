#include "symx/common/mpi_jobs.h"

#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>

#include "symx/common/stop_signals.h"
#include "symx/common/worker_pool.h"

namespace symx {
namespace {

// Messages: rank 0 -> others: kStart, kEnd (before start), kJob ("INDEX\nPAYLOAD",
// index -1: none left); others -> rank 0: kAsk, kResult ("INDEX\nRESULT"),
// kError (a line), kHello (its plan, before its first kAsk), kDone (this rank
// asks no more and sends nothing after).
enum Tag { kStart = 1, kEnd, kAsk, kJob, kResult, kError, kDone, kHello };

std::string Indexed(int index, const std::string& bytes) { return std::to_string(index) + "\n" + bytes; }

int SplitIndexed(const std::string& message, std::string* rest) {
  const std::size_t newline = message.find('\n');
  if (newline == std::string::npos) throw std::runtime_error("MPI: a job message without its index");
  *rest = message.substr(newline + 1);
  return std::stoi(message.substr(0, newline));
}

}  // namespace

void ServeJobs(MpiWorld& world, const RankZeroJobs& jobs) {
  for (int r = 1; r < world.size(); ++r) world.Send(r, kStart, "");
  int done = 0;
  while (done < world.size() - 1) {
    int from = 0, tag = 0;
    const std::string message = world.Receive(-1, -1, &from, &tag);
    if (tag == kAsk) {
      int index = -1;
      std::string payload;
      if (!jobs.take(&index, &payload)) index = -1;
      world.Send(from, kJob, Indexed(index, index < 0 ? "" : payload));
    } else if (tag == kResult) {
      try {
        std::string result;
        const int index = SplitIndexed(message, &result);
        jobs.result(from, index, result);
      } catch (const std::exception& e) {
        jobs.error(from, e.what());
      }
    } else if (tag == kHello) {
      try {
        if (jobs.hello) jobs.hello(from, message);
      } catch (const std::exception& e) {
        jobs.error(from, e.what());
      }
    } else if (tag == kError) {
      jobs.error(from, message);
    } else if (tag == kDone) {
      ++done;
    }
  }
}

void EndBeforeStart(MpiWorld& world) {
  for (int r = 1; r < world.size(); ++r) world.Send(r, kEnd, "");
}

int WorkForRankZero(MpiWorld& world, int threads,
                    const std::function<bool(int, const std::string&, std::string*)>& work,
                    const std::string& setup_error, const std::string& hello) {
  int tag = 0;
  world.Receive(0, -1, nullptr, &tag);  // kStart or kEnd
  if (tag == kEnd) return 0;  // rank 0 says why, and its exit status is the run's
  std::atomic<bool> failed{false}, reported{false};  // reported: the one error rank 0 hears of
  auto report = [&](const std::string& error) {
    failed = true;
    if (!reported.exchange(true)) world.Send(0, kError, error);
  };
  if (!setup_error.empty()) {
    report(setup_error);
  } else {
    world.Send(0, kHello, hello);
  }
  std::mutex ask;  // one thread at a time asks, so that each reply answers the asker
  auto worker = [&](int) {
    while (!failed.load() && !StopRequested().load()) {
      int index = -1;
      std::string payload;
      {
        std::lock_guard<std::mutex> lock(ask);
        world.Send(0, kAsk, "");
        index = SplitIndexed(world.Receive(0, kJob), &payload);
      }
      if (index < 0) return;
      try {
        std::string result;
        if (!work(index, payload, &result)) return;
        world.Send(0, kResult, Indexed(index, result));
      } catch (const std::exception& e) {
        report(e.what());
        return;
      }
    }
  };
  if (!failed.load()) {
    try {
      WorkerPool pool(threads, &failed, worker);
      pool.Join();
    } catch (const std::exception& e) {  // threads that could not start
      report(e.what());
    }
  }
  world.Send(0, kDone, "");
  // rank 0 reports the error and ends with 1; a rank ending with 1 first
  // would have mpirun kill rank 0 before it says why
  return 0;
}

}  // namespace symx
