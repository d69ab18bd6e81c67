// polatsk/interrupt.h — SIGINT/SIGTERM as a request to stop (DESIGN.md §7: an interrupted long
// render writes what it has to a partial file).
//
//   polatsk::InterruptGuard guard;             // from now on Ctrl-C only sets a flag
//   auto status = pool.run(tasks, on_result);  // every pool stops scheduling when the flag is set
//   if (status == polatsk::RunStatus::cancelled && guard.requested()) write_partial();
//
// A second signal while the first is pending kills the process the default way (Ctrl-C twice).
#pragma once

#include <signal.h>

namespace polatsk {

// True once SIGINT or SIGTERM arrived while an InterruptGuard was alive. Pools check it before
// starting each task.
bool interrupt_requested();
int interrupt_signal();  // the signal number, 0 if none

class InterruptGuard {
 public:
  InterruptGuard();   // clears the flag and installs the handlers
  ~InterruptGuard();  // restores the previous handlers and clears the flag
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  bool requested() const { return interrupt_requested(); }
  int signal() const { return interrupt_signal(); }

 private:
  struct sigaction previous_int_ {
  }, previous_term_{};
};

}  // namespace polatsk
