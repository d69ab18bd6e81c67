// core/progress.h — progress reporting that can cancel and be scaled for sub-steps
// (after GDAL's GDALProgressFunc / GDALCreateScaledProgress).
#pragma once

#include <chrono>
#include <functional>
#include <mutex>
#include <string>

namespace nytr {

// Called with a fraction in [0, 1] and a short label; returns false to ask for cancellation.
using ProgressFn = std::function<bool(double fraction, const std::string& label)>;

// A progress function that maps [0, 1] of a sub-step onto [begin, end] of its parent.
ProgressFn scaled_progress(ProgressFn parent, double begin, double end);

// "1:05", "1:02:03": a duration in seconds as the progress bar prints it ("--:--" when unknown).
std::string format_duration(double seconds);
// The bar a terminal shows: "label: [####......]  42%  elapsed 0:12  ETA 0:17". The ETA is the
// elapsed time scaled by what remains, shown once a fraction of a percent is done and a second has
// passed (before, "ETA --:--").
std::string progress_bar_text(const std::string& label, double fraction, double elapsed_seconds);

// Reporter for stderr: a redrawn bar with elapsed time and ETA on a terminal, plain "label: 10%"
// lines otherwise (one line per 10%). Silent when the log level is quiet. Thread-safe.
class TerminalProgress {
 public:
  explicit TerminalProgress(std::string label);
  ~TerminalProgress();
  bool update(double fraction);
  void finish();
  ProgressFn fn();

 private:
  std::mutex mutex_;
  std::string label_;
  bool tty_ = false, quiet_ = false, done_ = false;
  int last_step_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace nytr
