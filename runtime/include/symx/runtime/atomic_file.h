// Atomic file writes: the content goes to a temporary file in the same folder,
// is flushed, then renamed over the target, so a killed process never leaves
// a half-written file behind.
#pragma once

#include <string>

namespace symx {

// Throws std::runtime_error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Removes the temporary files (NAME.tmp.PID.*) in `dir` whose writer PID no
// longer runs (left by a killed process); returns how many. Files of live
// processes are kept.
int RemoveStaleTempFiles(const std::string& dir);

// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string ReadFile(const std::string& path);

}  // namespace symx
