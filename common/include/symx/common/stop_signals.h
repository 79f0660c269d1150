// SIGINT/SIGTERM as a stop request: while a StopOnSignals lives, either signal
// sets StopRequested() instead of killing the process, so that `symx run` and
// `symx train` can keep what they finished and say how to resume. The old
// handlers come back when it goes, on every path.
#pragma once

#include <signal.h>

#include <atomic>

namespace symx {

// the flag the handlers set (lock-free, so safe to set from a signal handler)
std::atomic<bool>& StopRequested();

class StopOnSignals {
 public:
  StopOnSignals();   // clears the flag and installs the handlers
  ~StopOnSignals();  // restores the previous handlers
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace symx
