#include "symx/common/stop_signals.h"

namespace symx {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

void OnSignal(int) { g_stop.store(true); }

}  // namespace

std::atomic<bool>& StopRequested() { return g_stop; }

StopOnSignals::StopOnSignals() {
  g_stop.store(false);
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

}  // namespace symx
