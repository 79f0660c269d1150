// Atomic file writes: the content goes to a temporary file in the same folder,
// is flushed, then renamed over the target, so a killed process never leaves
// a half-written file behind.
#pragma once

#include <string>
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

// Removes the temporary files (NAME.tmp.PID.*) in `dir` whose writer PID no
// longer runs (left by a killed process); returns how many. Files of live
// processes are kept.
int RemoveStaleTempFiles(const std::string& dir);

// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string ReadFile(const std::string& path);

}  // namespace symx
