#include "symx/common/worker_pool.h"

#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

namespace symx {

WorkerPool::WorkerPool(int threads, std::atomic<bool>* stop, const std::function<void(int)>& work) {
  threads_.reserve(threads > 0 ? threads : 0);
  for (int t = 0; t < threads; ++t) {
    try {
      running_.fetch_add(1);
      threads_.emplace_back([this, work, t] {  // a copy: the caller's may be a temporary
        work(t);
        running_.fetch_sub(1);
      });
    } catch (const std::exception& e) {  // std::system_error, or bad_alloc for its state
      running_.fetch_sub(1);
      stop->store(true);
      Join();
      throw std::runtime_error("cannot start " + std::to_string(threads) + " worker threads: only " +
                               std::to_string(t) + " could be created (" + e.what() + ")");
    }
  }
}

WorkerPool::~WorkerPool() { Join(); }

void WorkerPool::Join(ProgressLine* line) {
  if (line != nullptr && line->shown()) {
    while (running_.load() > 0) {
      line->Draw();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    line->Draw();
    line->Clear();
  }
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

}  // namespace symx
