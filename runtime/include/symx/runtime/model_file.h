// A model file judged from its bytes, before LibTorch sees them: LibTorch's
// zip reader trusts the archive's offsets, and its messages on a wrong file
// carry kilobytes of backtrace. No LibTorch in here.
#pragma once

#include <map>
#include <string>

namespace symx {

// Why `bytes` (the contents of `path`) cannot be a TorchScript archive, as
// "what it is: the fix", or "" if it is a well-formed zip archive with the
// entries TorchScript needs. Checks that every entry's headers and data lie
// inside the file, so that torch::jit::load never reads past it.
std::string TorchScriptFileProblem(const std::string& path, const std::string& bytes);
// The same, and where it is "" the archive's entries, inflated and checked
// against their CRCs, by their names below the archive's folder
// ("code/__torch__.py", "data.pkl", "data/0", ...).
std::string TorchScriptFileProblem(const std::string& path, const std::string& bytes,
                                   std::map<std::string, std::string>* contents);

// LibTorch's exception text cut to its first line of substance: no
// "Exception raised from ..." backtrace, no frame lines, and for a TorchScript
// interpreter error its final "...Error: message" line.
std::string TorchMessage(const std::string& what);

}  // namespace symx
