// A fixed set of worker threads that is always joined: on destruction, on
// Join(), and when a thread cannot be created (the threads that did start are
// told to stop, joined, and the error says how many could be created).
// Join(&line) redraws a progress line until every worker has returned.
#pragma once

#include <atomic>
#include <functional>
#include <thread>
#include <vector>

#include "symx/common/progress_line.h"

namespace symx {

class WorkerPool {
 public:
  // Starts `threads` threads running work(index). `stop` is set before the
  // pool joins after a failed start, so work must return soon once it is set.
  // Throws std::runtime_error "cannot start N worker threads: only M could be
  // created (reason)" after joining those M.
  WorkerPool(int threads, std::atomic<bool>* stop, const std::function<void(int)>& work);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Waits for every worker; with a line, redraws it every 200 ms meanwhile and
  // clears it at the end.
  void Join(ProgressLine* line = nullptr);
  int size() const { return static_cast<int>(threads_.size()); }

 private:
  std::vector<std::thread> threads_;
  std::atomic<int> running_{0};  // workers that have not returned
};

}  // namespace symx
