// CSV per RFC 4180: a field holding a comma, quote, CR or LF is quoted, with
// quotes doubled; the reader undoes exactly that (quoted fields may span lines).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace symx {

std::string CsvField(const std::string& text);
// fields joined by commas, each quoted where needed, no line end
std::string CsvRow(const std::vector<std::string>& fields);
// Rows of `text` (CRLF or LF line ends); nullopt for a malformed field
// (text after a closing quote, an unterminated quote).
std::optional<std::vector<std::vector<std::string>>> ParseCsv(const std::string& text);

}  // namespace symx
