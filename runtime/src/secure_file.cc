#include "symx/runtime/secure_file.h"

#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace symx {
namespace fs = std::filesystem;

namespace {

std::string Octal(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

bool TrustedOwner(uid_t uid) { return uid == 0 || uid == ::geteuid(); }

// every folder above `file` (an absolute, normalised path) up to /; "" when all are safe
std::string CheckFolders(const std::string& shown, const fs::path& file) {
  for (fs::path dir = file.parent_path();; dir = dir.parent_path()) {
    struct stat st;
    const std::string d = dir.empty() ? "/" : dir.string();
    if (::stat(d.c_str(), &st) != 0) return shown + ": cannot check folder " + d + ": " + std::strerror(errno);
    if (!TrustedOwner(st.st_uid)) {
      return shown + ": refusing to load a plugin from folder " + d + ", owned by uid " +
             std::to_string(st.st_uid) + ", not by root or you (chown it, or move the plugin)";
    }
    if ((st.st_mode & S_IWOTH) != 0 && (st.st_mode & S_ISVTX) == 0) {
      return shown + ": refusing to load a plugin from folder " + d +
             ", which is writable by others (chmod o-w " + d + ", or chmod +t for a shared folder like /tmp)";
    }
    if (d == "/" || dir == dir.parent_path()) return "";
  }
}

}  // namespace

TrustedFile OpenTrustedFile(const std::string& path, const std::string& what) {
  TrustedFile out;
  std::error_code ec;
  const fs::path given = fs::absolute(path, ec).lexically_normal();
  if (ec) {
    out.error = path + ": cannot resolve: " + ec.message();
    return out;
  }
  // O_NONBLOCK: a FIFO named like a plugin must not hang the open
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    out.error = path + ": cannot open " + what + ": " + std::strerror(errno);
    return out;
  }
  auto refuse = [&](std::string message) {
    ::close(fd);
    out.error = std::move(message);
    return out;
  };
  struct stat st;
  if (::fstat(fd, &st) != 0) return refuse(path + ": cannot stat " + what + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return refuse(path + ": refusing to load a " + what + " that is not a regular file");
  if (!TrustedOwner(st.st_uid)) {
    return refuse(path + ": refusing to load a " + what + " owned by uid " + std::to_string(st.st_uid) +
                  ", not by root or you (chown it)");
  }
  if ((st.st_mode & S_IWOTH) != 0) {
    return refuse(path + ": refusing to load a " + what + " writable by others (mode " + Octal(st.st_mode) +
                  "; chmod go-w " + path + ")");
  }
  if ((st.st_mode & S_IWGRP) != 0) {
    return refuse(path + ": refusing to load a " + what + " writable by its group (mode " +
                  Octal(st.st_mode) + "; chmod g-w " + path + ")");
  }
  char resolved[PATH_MAX];
  if (::realpath(path.c_str(), resolved) == nullptr) {
    return refuse(path + ": cannot resolve: " + std::strerror(errno));
  }
  std::string problem = CheckFolders(path, given);  // the link (or file) as named
  if (problem.empty() && given.string() != resolved) problem = CheckFolders(path, fs::path(resolved));
  if (!problem.empty()) return refuse(problem);
  // what the checked chain names now is what we opened
  struct stat target;
  if (::stat(resolved, &target) != 0 || target.st_dev != st.st_dev || target.st_ino != st.st_ino) {
    return refuse(path + ": " + what + " changed while being checked; try again");
  }
  out.fd = fd;
  out.real_path = resolved;
  return out;
}

}  // namespace symx
