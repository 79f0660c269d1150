// The one progress line of run and train (runtime/progress_line.h) and the
// worker pool that redraws it until its workers return.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "symx/common/progress_line.h"
#include "symx/common/worker_pool.h"

namespace symx {
namespace {

using ::testing::HasSubstr;

TEST(ProgressLine, SaysHowFarHowFastAndHowLongIsLeft) {
  ProgressLine line("run", "steps", 2700000, true, stderr, true);
  line.set_note([] { return std::string("jobs 3/10"); });
  EXPECT_EQ(line.Text(1220000, 12.0), "run: 45.2% (1.22M / 2.70M steps), 12 s, eta 15 s, 101.7k steps/s, jobs 3/10");
  EXPECT_EQ(line.Text(0, 0.0), "run: 0.0% (0 / 2.70M steps), 0.0 s, jobs 3/10");
  EXPECT_EQ(line.Text(2700000, 20.0), "run: 100.0% (2.70M / 2.70M steps), 20 s, 135.0k steps/s, jobs 3/10");
}

TEST(ProgressLine, IsNotShownUnlessEnabledOnATerminal) {
  std::FILE* file = std::tmpfile();
  ProgressLine off("train", "env steps", 10, false, file, true);
  ProgressLine not_a_tty("train", "env steps", 10, true, file);
  EXPECT_FALSE(off.shown());
  EXPECT_FALSE(not_a_tty.shown());
  off.Draw();
  not_a_tty.Draw();
  EXPECT_EQ(std::ftell(file), 0L);
  std::fclose(file);
}

TEST(WorkerPool, JoinRedrawsTheLineUntilTheWorkersReturnThenClearsIt) {
  std::FILE* file = std::tmpfile();
  std::atomic<bool> stop{false};
  ProgressLine line("train", "env steps", 4, true, file, true);
  {
    WorkerPool pool(2, &stop, [&](int) {
      for (int i = 0; i < 2; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
        line.done().fetch_add(1);
      }
    });
    pool.Join(&line);
  }
  EXPECT_EQ(line.done().load(), 4);
  std::rewind(file);
  char buf[4096] = {0};
  const size_t n = std::fread(buf, 1, sizeof(buf) - 1, file);
  const std::string text(buf, n);
  EXPECT_THAT(text, HasSubstr("\rtrain: 100.0% (4 / 4 env steps)"));  // the last draw, after the workers
  EXPECT_EQ(text.back(), '\r');                                        // and then blanked
  std::fclose(file);
}

}  // namespace
}  // namespace symx
