#include "symx/runtime/worker_pool.h"

#include <stdexcept>
#include <string>
#include <system_error>

namespace symx {

WorkerPool::WorkerPool(int threads, std::atomic<bool>* stop, const std::function<void(int)>& work) {
  threads_.reserve(threads > 0 ? threads : 0);
  for (int t = 0; t < threads; ++t) {
    try {
      threads_.emplace_back(work, t);
    } catch (const std::exception& e) {  // std::system_error, or bad_alloc for its state
      stop->store(true);
      Join();
      throw std::runtime_error("cannot start " + std::to_string(threads) + " worker threads: only " +
                               std::to_string(t) + " could be created (" + e.what() + ")");
    }
  }
}

WorkerPool::~WorkerPool() { Join(); }

void WorkerPool::Join() {
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

}  // namespace symx
