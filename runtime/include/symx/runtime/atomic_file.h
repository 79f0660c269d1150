// Atomic file writes: the content goes to a temporary file in the same folder,
// is flushed, then renamed over the target, so a killed process never leaves
// a half-written file behind.
#pragma once

#include <string>

namespace symx {

// Throws std::runtime_error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string ReadFile(const std::string& path);

}  // namespace symx
