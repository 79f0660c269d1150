// Paths as configs name them: relative to the config's folder; globs.
#pragma once

#include <string>
#include <vector>

namespace symx {

// `path` if absolute, else dir/path; normalised.
std::string ResolvePath(const std::string& path, const std::string& dir);

// Expands a glob (or plain path) relative to `dir`; regular files only, sorted.
// A pattern that names an existing file exactly is that file (`model[1].pt`).
std::vector<std::string> ExpandGlob(const std::string& pattern, const std::string& dir);

// `path` with the glob characters * ? [ ] and \ escaped: a pattern that
// ExpandGlob reads back as exactly this file.
std::string GlobEscape(const std::string& path);

// The folder of the running executable (empty if unknown): plugins and the
// figure script are found relative to it in the build and install trees.
std::string ExecutableDir();
// Makes ExecutableDir() return `dir` (a library loaded into another program,
// e.g. the Python module, names the bin folder of its own tree). Call once,
// before any other thread uses ExecutableDir().
void SetExecutableDir(const std::string& dir);

}  // namespace symx
