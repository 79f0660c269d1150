// Atomic file writes: the content goes to a temporary file in the same folder,
// is flushed, then renamed over the target, so a killed process never leaves
// a half-written file behind.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace symx {

// Throws std::runtime_error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Files that belong together (a results folder's config, episodes and
// summary): Add writes each to a temporary file and throws if it cannot;
// Commit renames them into place in the order added. Until Commit, the targets
// are untouched, and temporaries not committed are removed on destruction.
class FileSet {
 public:
  FileSet() = default;
  FileSet(const FileSet&) = delete;
  FileSet& operator=(const FileSet&) = delete;
  ~FileSet();
  void Add(const std::string& path, const std::string& content);
  void Commit();

 private:
  std::vector<std::pair<std::string, std::string>> staged_;  // target, temporary
};

// WriteFileAtomically off the caller's thread: Write queues the content and
// returns; one background thread writes, flushes (fsync) and renames each file
// into place in the order given, so a target still only ever holds a whole,
// flushed file. symx run writes its job files this way: their fsync, on the
// workers' threads, was ~12% of an evaluation (docs/performance.md).
// `on_error` (called on the background thread) gets the first failure,
// "path: cannot write: reason"; the writes after it are dropped.
class BackgroundWriter {
 public:
  explicit BackgroundWriter(std::function<void(const std::string&)> on_error);
  ~BackgroundWriter();  // Finish
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;
  void Write(std::string path, std::string content);
  // Waits until every queued file is in place (or dropped after a failure).
  void Finish();

 private:
  void Run();
  std::function<void(const std::string&)> on_error_;
  std::mutex mutex_;
  std::condition_variable wake_, drained_;
  std::deque<std::pair<std::string, std::string>> queue_;  // target, content
  bool busy_ = false, stop_ = false, failed_ = false;
  std::thread thread_;
};

// Removes the temporary files (NAME.tmp.PID.*) in `dir` whose writer PID no
// longer runs (left by a killed process); returns how many. Files of live
// processes are kept.
int RemoveStaleTempFiles(const std::string& dir);

// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string ReadFile(const std::string& path);

}  // namespace symx
