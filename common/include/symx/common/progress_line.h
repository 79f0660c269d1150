// The one progress line of symx run and symx train, on stderr when it is a
// terminal (WorkerPool::Join(&line) redraws it while the workers run):
//   run: 45.2% (1.22M / 2.70M steps), 12 s, eta 15 s, 101k steps/s, jobs 3/10
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

namespace symx {

class ProgressLine {
 public:
  // `command` ("run", "train") and `unit` ("steps", "env steps") label the
  // line; `total` units are expected. Shown only if `enabled` and `out` is a
  // terminal (tests pass force_show).
  ProgressLine(std::string command, std::string unit, int64_t total, bool enabled, FILE* out = stderr,
               bool force_show = false);

  std::atomic<int64_t>& done() { return done_; }  // units done so far: the workers add to it
  bool shown() const { return shown_; }
  // an extra field at the end ("jobs 3/10"), asked for at each redraw
  void set_note(std::function<std::string()> note) { note_ = std::move(note); }

  void Draw();   // "\r<line>"
  void Clear();  // blanks the line (nothing if not shown)
  // The text for `done` units after `seconds` (no "\r"), for Draw and tests.
  std::string Text(int64_t done, double seconds) const;

 private:
  std::string command_, unit_;
  int64_t total_;
  bool shown_;
  FILE* out_;
  std::atomic<int64_t> done_{0};
  std::function<std::string()> note_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  size_t last_width_ = 0;
};

}  // namespace symx
