// A small strict JSON reader for the model sidecars (a2c_seedNNN.json): it
// checks the whole text is one well-formed JSON object and returns its
// top-level string fields, which is all that resume needs (run_key).
#pragma once

#include <map>
#include <string>

namespace symx {

// Top-level members of the JSON object `text` whose values are strings, with
// escapes decoded. Throws std::invalid_argument ("offset N: what was
// expected") on anything else: a truncated file, trailing bytes, a repeated
// top-level key, nesting deeper than 64.
std::map<std::string, std::string> JsonTopLevelStrings(const std::string& text);

}  // namespace symx
