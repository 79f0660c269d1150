#include "symx/common/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <functional>
#include <thread>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace symx {

namespace {

// Writes `content` to a new temporary file beside `path` and flushes it;
// returns the temporary's name. Throws naming `path`; leaves no temporary then.
std::string WriteTemporary(const std::string& path, const std::string& content) {
  // unique per process, thread and call: two writers never share a temp file
  static std::atomic<uint64_t> counter{0};
  const std::string temp = path + ".tmp." + std::to_string(::getpid()) + "." +
                           std::to_string(std::hash<std::thread::id>()(std::this_thread::get_id()) % 100000) +
                           "." + std::to_string(counter.fetch_add(1));
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      throw std::runtime_error(path + ": cannot write: " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  const int sync_errno = errno;
  const bool closed = ::close(fd) == 0;  // always closed, even if fsync failed
  if (!synced || !closed) {
    const std::string reason = std::strerror(!synced ? sync_errno : errno);
    ::unlink(temp.c_str());
    throw std::runtime_error(path + ": cannot write: " + reason);
  }
  return temp;
}

void RenameInto(const std::string& temp, const std::string& path) {
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp.c_str());
    throw std::runtime_error(path + ": cannot write: " + reason);
  }
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& content) {
  RenameInto(WriteTemporary(path, content), path);
}

BackgroundWriter::BackgroundWriter(std::function<void(const std::string&)> on_error)
    : on_error_(std::move(on_error)), thread_([this] { Run(); }) {}

BackgroundWriter::~BackgroundWriter() {
  Finish();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void BackgroundWriter::Write(std::string path, std::string content) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failed_) return;
    queue_.emplace_back(std::move(path), std::move(content));
  }
  wake_.notify_one();
}

void BackgroundWriter::Finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  drained_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

void BackgroundWriter::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stop_, nothing left
    auto [path, content] = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    std::string error;
    try {
      WriteFileAtomically(path, content);
    } catch (const std::exception& e) {
      error = e.what();
    }
    lock.lock();
    if (!error.empty() && !failed_) {
      failed_ = true;
      queue_.clear();
      lock.unlock();
      on_error_(error);  // still busy_: Finish returns only after the error is reported
      lock.lock();
    }
    busy_ = false;
    if (queue_.empty()) drained_.notify_all();
  }
}

void FileSet::Add(const std::string& path, const std::string& content) {
  staged_.emplace_back(path, WriteTemporary(path, content));
}

void FileSet::Commit() {
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    try {
      RenameInto(staged_[i].second, staged_[i].first);
    } catch (...) {
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(i + 1));
      throw;
    }
  }
  staged_.clear();
}

FileSet::~FileSet() {
  for (const auto& file : staged_) ::unlink(file.second.c_str());
}

int RemoveStaleTempFiles(const std::string& dir) {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(".tmp.");
    if (at == std::string::npos || !entry.is_regular_file(ec)) continue;
    const std::size_t digits = at + 5;
    std::size_t end = digits;
    while (end < name.size() && name[end] >= '0' && name[end] <= '9') ++end;
    if (end == digits || end - digits > 9 || (end < name.size() && name[end] != '.')) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name.substr(digits, end - digits)));
    if (pid <= 0 || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    if (std::filesystem::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::stringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace symx
