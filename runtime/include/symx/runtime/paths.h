// Paths as configs name them: relative to the config's folder; globs.
#pragma once

#include <string>
#include <vector>

namespace symx {

// `path` if absolute, else dir/path; normalised.
std::string ResolvePath(const std::string& path, const std::string& dir);

// Expands a glob (or plain path) relative to `dir`; regular files only, sorted.
std::vector<std::string> ExpandGlob(const std::string& pattern, const std::string& dir);

// The folder of the running executable (empty if unknown): plugins and the
// figure script are found relative to it in the build and install trees.
std::string ExecutableDir();

}  // namespace symx
