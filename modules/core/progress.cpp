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
    const int width = 30, filled = int(fraction * width);
    double elapsed = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r%s: [%s%s] %3d%% %6.1fs", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), int(fraction * 100), elapsed);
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
