// Small text helpers shared by the runtime and the trainer.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace symx {

// "a, b, c"
std::string JoinNames(const std::vector<std::string>& names, const char* separator = ", ");

// An exception's text on one line (LibTorch's messages span several).
std::string OneLine(const std::string& text);

// A stable 64-bit FNV-1a hash as 16 hex digits (fingerprints, run keys).
std::string Fnv1aHex(const std::string& text);

// A whole text as a double, as %.17g wrote it: strtod's number, with a
// subnormal's underflow accepted (std::stod throws on it); nullopt for an
// empty text, trailing characters or an overflow.
std::optional<double> ParseDouble(const std::string& text);

// printf's "%.<digits>g" text of a value, byte for byte, 3-4x faster (std::to_chars;
// NaN and infinities through snprintf, whose spelling they keep).
std::string FormatG(double value, int digits);

// JSON: a quoted, escaped string; a number (null if not finite).
std::string JsonString(const std::string& text);
std::string JsonNumber(double value);

}  // namespace symx
