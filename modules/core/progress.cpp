#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "core/log.h"

namespace nytr {

ProgressFn scaled_progress(ProgressFn parent, double begin, double end) {
  return [parent = std::move(parent), begin, end](double f, const std::string& label) {
    return parent ? parent(begin + (end - begin) * std::clamp(f, 0.0, 1.0), label) : true;
  };
}

std::string format_duration(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e8) return "--:--";
  const long long s = (long long)(seconds + 0.5);
  char buf[48];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  return buf;
}

std::string progress_bar_text(const std::string& label, double fraction, double elapsed) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int width = 30, filled = int(fraction * width);
  const bool known = fraction >= 0.002 && elapsed >= 1.0;
  const double remaining = fraction >= 1.0 ? 0.0 : known ? elapsed * (1.0 - fraction) / fraction : -1.0;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: [%s%s] %3d%%  elapsed %s  ETA %s", label.c_str(),
                std::string(size_t(filled), '#').c_str(), std::string(size_t(width - filled), '.').c_str(),
                int(fraction * 100), format_duration(elapsed).c_str(), format_duration(remaining).c_str());
  return buf;
}

TerminalProgress::TerminalProgress(std::string label)
    : label_(std::move(label)),
      tty_(isatty(STDERR_FILENO) != 0),
      quiet_(log::level() == log::Level::quiet),
      start_(std::chrono::steady_clock::now()) {}

TerminalProgress::~TerminalProgress() { finish(); }

bool TerminalProgress::update(double fraction) {
  if (quiet_) return true;
  std::lock_guard<std::mutex> lock(mutex_);
  if (done_) return true;
  fraction = std::clamp(fraction, 0.0, 1.0);
  auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (fraction < 1.0 && now - last_draw_ < std::chrono::milliseconds(100)) return true;
    last_draw_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    // \033[K clears what a longer previous line left at the end.
    std::fprintf(stderr, "\r%s\033[K", progress_bar_text(label_, fraction, elapsed).c_str());
  } else {
    int step = int(fraction * 10);
    if (step == last_step_) return true;
    last_step_ = step;
    std::fprintf(stderr, "%s: %d%%\n", label_.c_str(), step * 10);
  }
  std::fflush(stderr);
  return true;
}

void TerminalProgress::finish() {
  if (quiet_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (done_) return;
  done_ = true;
  if (tty_ && last_draw_.time_since_epoch().count() != 0) std::fprintf(stderr, "\n");
}

ProgressFn TerminalProgress::fn() {
  return [this](double f, const std::string&) { return update(f); };
}

}  // namespace nytr
