// SHA-256 (FIPS 180-4) of bytes and files, as 64 lowercase hex digits: the
// job fingerprints hash the contents of model and plugin files.
#pragma once

#include <string>

namespace symx {

std::string Sha256Hex(const std::string& bytes);
// Hashes a file's contents; throws std::runtime_error naming the path if it cannot be read.
std::string Sha256FileHex(const std::string& path);

}  // namespace symx
