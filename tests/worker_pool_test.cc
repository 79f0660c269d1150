// The worker pool of `symx run`: always joined, and a thread that cannot be
// created is an error naming how many could be (it used to end the process
// with "terminate called without an active exception").
#include "symx/common/worker_pool.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>

namespace symx {
namespace {

TEST(WorkerPool, RunsEveryThreadAndJoins) {
  std::atomic<bool> stop{false};
  std::atomic<int> ran{0};
  {
    WorkerPool pool(8, &stop, [&](int) { ran.fetch_add(1); });
    EXPECT_EQ(pool.size(), 8);
  }
  EXPECT_EQ(ran.load(), 8);
}

// address space for a few thread stacks only: thread creation fails part way
void StartMoreThreadsThanMemoryAllows() {
  long pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  const rlim_t now = static_cast<rlim_t>(pages) * ::sysconf(_SC_PAGESIZE);
  const rlimit limit{now + (64u << 20), now + (64u << 20)};
  if (::setrlimit(RLIMIT_AS, &limit) != 0) std::_Exit(3);
  std::atomic<bool> stop{false};
  std::atomic<int> running{0};
  try {
    WorkerPool pool(100000, &stop, [&](int) {
      running.fetch_add(1);
      while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      running.fetch_sub(1);
    });
  } catch (const std::runtime_error& e) {
    // every started thread was told to stop and joined before the error came out
    std::fprintf(stderr, "%s; still running: %d\n", e.what(), running.load());
    std::_Exit(0);
  }
  std::_Exit(4);
}

TEST(WorkerPoolDeathTest, AThreadThatCannotBeCreatedIsAnErrorAfterJoiningTheOthers) {
#if defined(__SANITIZE_ADDRESS__)
  // ASan reserves terabytes of shadow address space, so RLIMIT_AS cannot leave room for a
  // few threads only; the Release suite runs this test.
  GTEST_SKIP() << "not under AddressSanitizer (RLIMIT_AS)";
#endif
  ::testing::GTEST_FLAG(death_test_style) = "threadsafe";
  EXPECT_EXIT(StartMoreThreadsThanMemoryAllows(), ::testing::ExitedWithCode(0),
              "cannot start 100000 worker threads: only [0-9]+ could be created \\(.*\\); still running: 0");
}

}  // namespace
}  // namespace symx
