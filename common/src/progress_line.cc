#include "symx/common/progress_line.h"

#include <unistd.h>

#include <algorithm>

namespace symx {
namespace {

// 1234567 -> "1.23M", 12345 -> "12.3k", 12 -> "12"
std::string Count(double n) {
  char buf[32];
  if (n >= 1e6) {
    std::snprintf(buf, sizeof(buf), "%.2fM", n / 1e6);
  } else if (n >= 1e4) {
    std::snprintf(buf, sizeof(buf), "%.1fk", n / 1e3);
  } else {
    std::snprintf(buf, sizeof(buf), "%.0f", n);
  }
  return buf;
}

}  // namespace

ProgressLine::ProgressLine(std::string command, std::string unit, int64_t total, bool enabled, FILE* out,
                           bool force_show)
    : command_(std::move(command)),
      unit_(std::move(unit)),
      total_(total),
      shown_(enabled && (force_show || ::isatty(::fileno(out)))),
      out_(out) {}

std::string ProgressLine::Text(int64_t done, double seconds) const {
  const double frac = total_ > 0 ? std::min(1.0, static_cast<double>(done) / total_) : 1.0;
  char head[64];
  std::snprintf(head, sizeof(head), "%.1f%%", 100.0 * frac);
  std::string out = command_ + ": " + head + " (" + Count(static_cast<double>(done)) + " / " +
                    Count(static_cast<double>(total_)) + " " + unit_ + ")";
  char tail[96];
  std::snprintf(tail, sizeof(tail), seconds < 10 ? ", %.1f s" : ", %.0f s", seconds);
  out += tail;
  if (frac > 0 && frac < 1) {
    const double eta = seconds * (1.0 - frac) / frac;
    std::snprintf(tail, sizeof(tail), eta < 10 ? ", eta %.1f s" : ", eta %.0f s", eta);
    out += tail;
  }
  if (seconds > 0) out += ", " + Count(done / seconds) + " " + unit_ + "/s";
  if (note_) out += ", " + note_();
  return out;
}

void ProgressLine::Draw() {
  if (!shown_) return;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string text = Text(done_.load(std::memory_order_relaxed), seconds);
  const size_t width = text.size();
  if (width < last_width_) text.append(last_width_ - width, ' ');  // cover a longer previous line
  last_width_ = width;
  std::fprintf(out_, "\r%s", text.c_str());
  std::fflush(out_);
}

void ProgressLine::Clear() {
  if (!shown_ || last_width_ == 0) return;
  std::fprintf(out_, "\r%s\r", std::string(last_width_, ' ').c_str());
  std::fflush(out_);
  last_width_ = 0;
}

}  // namespace symx
