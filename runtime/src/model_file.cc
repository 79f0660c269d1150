#include "symx/runtime/model_file.h"

#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <zlib.h>

#include "symx/common/text_util.h"

namespace symx {
namespace {

constexpr const char* kExport = "export it with torch.jit.save (see models/export_example.py)";

uint64_t Le(const std::string& b, uint64_t at, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

// The zip container: every central directory entry, its local header and its
// data inside the file. Returns "" or what is wrong; fills the entry names.
struct Entry {
  uint64_t method, data, compressed, uncompressed, crc;
};

std::string CheckZip(const std::string& b, std::set<std::string>* names, std::vector<std::pair<std::string, Entry>>* out) {
  const uint64_t size = b.size();
  // end of central directory: 22 bytes plus a comment of at most 65535
  if (size < 22) return "no zip directory at its end";
  uint64_t eocd = UINT64_MAX;
  const uint64_t lowest = size - 22 > 65535 ? size - 22 - 65535 : 0;
  for (uint64_t i = size - 22 + 1; i-- > lowest;) {
    if (Le(b, i, 4) == 0x06054b50) {
      eocd = i;
      break;
    }
  }
  if (eocd == UINT64_MAX) return "no zip directory at its end";
  uint64_t entries = Le(b, eocd + 10, 2), cd_size = Le(b, eocd + 12, 4), cd_offset = Le(b, eocd + 16, 4);
  // zip64: a locator just before, pointing at the zip64 record
  if (eocd >= 20 && Le(b, eocd - 20, 4) == 0x07064b50) {
    const uint64_t record = Le(b, eocd - 20 + 8, 8);
    if (record > size || size - record < 56 || Le(b, record, 4) != 0x06064b50) return "bad zip64 directory record";
    entries = Le(b, record + 32, 8);
    cd_size = Le(b, record + 40, 8);
    cd_offset = Le(b, record + 48, 8);
  }
  if (cd_offset > eocd || cd_size > eocd - cd_offset) return "zip directory outside the file";
  if (entries == 0) return "an empty zip archive";
  if (entries > cd_size / 46) return "zip directory shorter than its entry count";
  uint64_t at = cd_offset;
  for (uint64_t e = 0; e < entries; ++e) {
    if (cd_offset + cd_size - at < 46 || Le(b, at, 4) != 0x02014b50) return "bad zip directory entry";
    const uint64_t method = Le(b, at + 10, 2);
    uint64_t compressed = Le(b, at + 20, 4), uncompressed = Le(b, at + 24, 4);
    const uint64_t name_len = Le(b, at + 28, 2), extra_len = Le(b, at + 30, 2), comment_len = Le(b, at + 32, 2);
    uint64_t local = Le(b, at + 42, 4);
    const uint64_t next = at + 46 + name_len + extra_len + comment_len;
    if (next > cd_offset + cd_size) return "zip directory entry runs past the directory";
    const std::string name = b.substr(at + 46, name_len);
    // zip64 sizes and offset, in that order, for the fields that are 0xFFFFFFFF
    for (uint64_t x = at + 46 + name_len; x + 4 <= at + 46 + name_len + extra_len;) {
      const uint64_t id = Le(b, x, 2), len = Le(b, x + 2, 2);
      if (x + 4 + len > at + 46 + name_len + extra_len) return "bad zip extra field in '" + name + "'";
      if (id == 0x0001) {
        uint64_t f = x + 4;
        for (uint64_t* field : {&uncompressed, &compressed, &local}) {
          if (*field != 0xFFFFFFFFu) continue;
          if (f + 8 > x + 4 + len) return "bad zip64 field in '" + name + "'";
          *field = Le(b, f, 8);
          f += 8;
        }
      }
      x += 4 + len;
    }
    // stored (tensors) or deflated (code); a deflated size within deflate's 1032:1
    if (method != 0 && method != 8) return "entry '" + name + "' uses an unknown compression method";
    if (method == 0 ? compressed != uncompressed : uncompressed / 1032 > compressed + 1) {
      return "entry '" + name + "' has inconsistent sizes";
    }
    if (local > cd_offset || cd_offset - local < 30 || Le(b, local, 4) != 0x04034b50) {
      return "entry '" + name + "' has no local header inside the file";
    }
    const uint64_t data = local + 30 + Le(b, local + 26, 2) + Le(b, local + 28, 2);
    if (data > cd_offset || compressed > cd_offset - data) return "entry '" + name + "' runs past the file";
    if (name_len == 0 || !names->insert(name).second) return "empty or repeated entry name";
    out->push_back({name, Entry{method, data, compressed, uncompressed, Le(b, at + 16, 4)}});
    at = next;
  }
  return "";
}

// A pickle that LibTorch's unpickler may read: known opcodes only, every
// argument inside the data, memo indices no larger than the opcodes so far.
// (LibTorch 1.13 resizes its memo table to any index it is given: a damaged
// LONG_BINPUT asked it for 28 GB, found by fuzz/model_load.cc.)
std::string CheckPickle(const std::string& p) {
  const uint64_t n = p.size();
  uint64_t at = 0, ops = 0;
  auto need = [&](uint64_t k) { return n - at >= k; };
  auto line = [&]() -> bool {  // a text argument up to '\n'
    const std::size_t end = p.find('\n', at);
    if (end == std::string::npos) return false;
    at = end + 1;
    return true;
  };
  while (at < n) {
    const unsigned char op = p[at++];
    ++ops;
    uint64_t memo = UINT64_MAX;  // a memo index, checked below
    uint64_t len = 0;
    switch (op) {
      case '(': case '.': case '0': case '1': case '2': case 'N': case 'Q': case 'R': case 'a': case 'b':
      case 'd': case '}': case 'e': case 'l': case ']': case 'o': case 's': case 't': case ')': case 'u':
      case 0x81: case 0x85: case 0x86: case 0x87: case 0x88: case 0x89: case 0x8f: case 0x90: case 0x91:
      case 0x92: case 0x93: case 0x94: case 0x97: case 0x98:
        break;
      case 'F': case 'I': case 'L': case 'P': case 'S': case 'V': case 'g': case 'p':
        if (op == 'g' || op == 'p') memo = std::strtoull(p.c_str() + at, nullptr, 10);
        if (!line()) return "an unterminated text argument";
        break;
      case 'c': case 'i':
        if (!line() || !line()) return "an unterminated global name";
        break;
      case 'K': case 'h': case 'q': case 0x80: case 0x82:
        if (!need(1)) return "cut short";
        if (op == 'h' || op == 'q') memo = static_cast<unsigned char>(p[at]);
        at += 1;
        break;
      case 'M': case 0x83:
        if (!need(2)) return "cut short";
        at += 2;
        break;
      case 'J': case 'j': case 'r': case 0x84:
        if (!need(4)) return "cut short";
        if (op == 'j' || op == 'r') memo = Le(p, at, 4);
        at += 4;
        break;
      case 'G':
        if (!need(8)) return "cut short";
        at += 8;
        break;
      case 'U': case 'C': case 0x8a: case 0x8c:  // one-byte length
        if (!need(1)) return "cut short";
        len = static_cast<unsigned char>(p[at++]);
        if (!need(len)) return "a string longer than the pickle";
        at += len;
        break;
      case 'T': case 'X': case 'B': case 0x8b:  // four-byte length
        if (!need(4)) return "cut short";
        len = Le(p, at, 4);
        at += 4;
        if (!need(len)) return "a string longer than the pickle";
        at += len;
        break;
      case 0x8d: case 0x8e: case 0x96: case 0x95:  // eight-byte length (FRAME: of what follows)
        if (!need(8)) return "cut short";
        len = Le(p, at, 8);
        at += 8;
        if (!need(len)) return "a length past the end of the pickle";
        if (op != 0x95) at += len;
        break;
      default:
        return "unknown opcode " + std::to_string(op);
    }
    if (memo != UINT64_MAX && memo > ops) return "a memo index out of range";
    if (op == '.') return "";
  }
  return "no STOP at its end";
}

// An entry's bytes, inflated if need be; "" and *problem set if that fails.
std::string EntryBytes(const std::string& b, const Entry& e, std::string* problem) {
  if (e.method == 0) return b.substr(e.data, e.compressed);
  std::string out(e.uncompressed, '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) {
    *problem = "cannot inflate";
    return "";
  }
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(b.data() + e.data));
  z.avail_in = static_cast<uInt>(e.compressed);
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&z, Z_FINISH);
  const bool whole = rc == Z_STREAM_END && z.total_out == e.uncompressed;
  inflateEnd(&z);
  if (!whole) *problem = "bad compressed data";
  return whole ? out : "";
}

bool LooksLikeText(const std::string& b) {
  const std::size_t n = std::min<std::size_t>(b.size(), 512);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = b[i];
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') return false;
  }
  return true;
}

}  // namespace

std::string TorchScriptFileProblem(const std::string& path, const std::string& b) {
  return TorchScriptFileProblem(path, b, nullptr);
}

std::string TorchScriptFileProblem(const std::string& path, const std::string& b,
                                   std::map<std::string, std::string>* contents) {
  if (contents != nullptr) contents->clear();
  const std::string pickle = "a torch.save pickle, not TorchScript: save it with torch.jit.save (see models/export_example.py)";
  if (b.empty()) return std::string("not a TorchScript file (empty, 0 bytes): ") + kExport;
  if (b.size() < 4 || b.compare(0, 4, "PK\x03\x04", 4) != 0) {
    if (static_cast<unsigned char>(b[0]) == 0x80) return pickle;  // pickle protocol 2+: legacy torch.save
    if (LooksLikeText(b)) {
      const std::string ext = std::filesystem::path(path).extension().string();
      if (ext == ".json" || ext == ".yaml" || ext == ".yml" || ext == ".txt" || ext == ".csv") {
        return "not a TorchScript file (a " + ext.substr(1) +
               " text file): make the models pattern match only model files (e.g. *.pt)";
      }
      return std::string("not a TorchScript file (text, not a zip archive): ") + kExport;
    }
    return std::string("not a TorchScript file (not a zip archive): ") + kExport;
  }
  std::set<std::string> names;
  std::vector<std::pair<std::string, Entry>> entries;
  std::string zip = CheckZip(b, &names, &entries);
  // every entry's CRC (LibTorch checks none: a damaged code entry crashed its
  // TorchScript parser, found by fuzz/model_load.cc), and the pickles it will
  // unpickle (data, constants, debug info)
  for (const auto& [name, entry] : entries) {
    if (!zip.empty()) break;
    if (entry.uncompressed > (1ull << 32) || entry.compressed > (1ull << 32)) {
      zip = "entry '" + name + "' is over 4 GiB";
      break;
    }
    std::string inflate;
    const std::string bytes = EntryBytes(b, entry, &inflate);
    if (!inflate.empty()) {
      zip = "entry '" + name + "': " + inflate;
      break;
    }
    if (contents != nullptr) (*contents)[name] = bytes;
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()),
                            static_cast<uInt>(bytes.size()));
    if (crc != entry.crc) {
      zip = "entry '" + name + "' fails its CRC check";
      break;
    }
    if (name.size() < 3 || name.compare(name.size() - 3, 3, "pkl") != 0) continue;
    const std::string pickle = CheckPickle(bytes);
    if (!pickle.empty()) zip = "entry '" + name + "' is not a valid pickle: " + pickle;
  }
  if (!zip.empty()) {
    return "not a TorchScript file (truncated or damaged: " + zip +
           "): copy it again, or export it again with torch.jit.save";
  }
  // every entry lies in one folder, <name>/...; TorchScript has code/ and constants.pkl
  const std::string first = *names.begin();
  const std::string prefix = first.substr(0, first.find('/') + 1);
  bool code = false, constants = false, data = false;
  for (const auto& n : names) {
    if (n.compare(0, prefix.size(), prefix) != 0 || prefix.empty()) {
      return std::string("not a TorchScript file (a zip archive of other files): ") + kExport;
    }
    const std::string rest = n.substr(prefix.size());
    code = code || rest.compare(0, 5, "code/") == 0;
    constants = constants || rest == "constants.pkl";
    data = data || rest == "data.pkl";
  }
  if (data && !code && !constants) return pickle;
  if (!code || !constants || !data || !names.count(prefix + "version")) {
    return std::string("not a TorchScript file (a zip archive without TorchScript's code/, constants.pkl, "
                       "data.pkl and version): ") + kExport;
  }
  if (contents != nullptr) {  // named below the archive's folder
    std::map<std::string, std::string> below;
    for (auto& [name, bytes] : *contents) below.emplace(name.substr(prefix.size()), std::move(bytes));
    contents->swap(below);
  }
  return "";
}

std::string TorchMessage(const std::string& what) {
  std::string text = what;
  const std::size_t raised = text.find("Exception raised from");
  if (raised != std::string::npos) text.erase(raised);
  std::istringstream in(text);
  std::string line, kept, error;
  while (std::getline(in, line)) {
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos) continue;
    if (line.compare(start, 6, "frame ") == 0) continue;  // frame #3: ...
    // "RuntimeError: ..." closes a TorchScript interpreter traceback
    const std::size_t colon = line.find("Error: ");
    if (start == 0 && colon != std::string::npos && colon > 0 &&
        line.find_first_of(" (", 0) > colon) {
      error = line.substr(colon + 7);
    }
    if (kept.empty()) kept = line;
  }
  std::string out = OneLine(error.empty() ? kept : error);
  if (out.size() > 300) out = out.substr(0, 297) + "...";
  return out;
}

}  // namespace symx
