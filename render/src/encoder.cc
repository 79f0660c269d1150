#include "symx/render/encoder.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "symx/render/offscreen.h"
#include "symx/common/text_util.h"

extern char** environ;

namespace symx {
namespace fs = std::filesystem;

OutputKind OutputKindOf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return OutputKind::kPng;
  if (ext == ".gif") return OutputKind::kGif;
  if (ext == ".mp4") return OutputKind::kMp4;
  throw RenderError(path + ": expected an output ending in .png (film strip), .gif or .mp4, got '" + ext + "'");
}

std::string FfmpegPath() {
  if (::access("/usr/bin/ffmpeg", X_OK) == 0) return "/usr/bin/ffmpeg";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

namespace {

// SIGPIPE ignored while we write to ffmpeg: a dead encoder is an EPIPE, not our death
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ignore, &old_);
  }
  ~IgnoreSigpipe() { sigaction(SIGPIPE, &old_, nullptr); }

 private:
  struct sigaction old_ {};
};

std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return OneLine(last);
}

void RemoveQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace

void EncodeFrames(const std::vector<Image>& frames, OutputKind kind, int fps, const std::string& path) {
  if (frames.empty()) throw RenderError(path + ": no frames to write");
  const int w = frames[0].width, h = frames[0].height;
  const std::string ffmpeg = FfmpegPath();
  if (ffmpeg.empty()) {
    throw RenderError(path + ": writing .png/.gif/.mp4 needs ffmpeg, which is not installed (apt-get install ffmpeg)");
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const std::string log = tmp + ".log";
  std::vector<std::string> args = {ffmpeg, "-nostdin", "-hide_banner", "-loglevel", "error", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24",
                                   "-s", std::to_string(w) + "x" + std::to_string(h),
                                   "-r", std::to_string(fps), "-i", "pipe:0"};
  switch (kind) {
    case OutputKind::kPng:
      args.insert(args.end(), {"-frames:v", "1", "-c:v", "png", "-f", "image2"});
      break;
    case OutputKind::kGif:
      // one palette for the whole clip: far better colours than the default
      args.insert(args.end(), {"-filter_complex", "split[a][b];[a]palettegen[p];[b][p]paletteuse", "-f", "gif"});
      break;
    case OutputKind::kMp4:
      // H.264 in yuv420p (plays everywhere) needs even sizes
      args.insert(args.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p",
                               "-preset", "fast", "-crf", "20", "-f", "mp4"});
      break;
  }
  args.insert(args.end(), {"-fflags", "+bitexact", "-map_metadata", "-1", tmp});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw RenderError(path + ": cannot make a pipe to ffmpeg: " + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid;
  const int spawned = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (spawned != 0) {
    ::close(fds[1]);
    RemoveQuietly(log);
    throw RenderError(path + ": cannot start " + ffmpeg + ": " + std::strerror(spawned));
  }
  bool write_failed = false;
  {
    const IgnoreSigpipe ignore;
    const std::size_t count = kind == OutputKind::kPng ? 1 : frames.size();
    for (std::size_t i = 0; i < count && !write_failed; ++i) {
      const unsigned char* p = frames[i].rgb.data();
      std::size_t left = frames[i].rgb.size();
      while (left > 0) {
        const ssize_t n = ::write(fds[1], p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          write_failed = true;
          break;
        }
        p += n;
        left -= static_cast<std::size_t>(n);
      }
    }
    ::close(fds[1]);
  }
  int status = 0;
  pid_t waited;
  do {
    waited = ::waitpid(pid, &status, 0);
  } while (waited < 0 && errno == EINTR);
  const bool ok = waited == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0 && !write_failed;
  std::string reason = ok ? "" : LastLine(log);
  RemoveQuietly(log);
  if (!ok) {
    RemoveQuietly(tmp);
    if (reason.empty()) reason = waited == pid && WIFSIGNALED(status)
                                     ? "killed by signal " + std::to_string(WTERMSIG(status))
                                     : "failed with no message";
    throw RenderError(path + ": ffmpeg: " + reason);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    RemoveQuietly(tmp);
    throw RenderError(path + ": cannot write: " + ec.message());
  }
}

}  // namespace symx
