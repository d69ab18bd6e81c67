#include "polatsk/interrupt.h"

#include <atomic>
#include <mutex>

#include "core/file.h"

namespace polatsk {

namespace {

std::atomic<int> g_signal{0};  // lock-free, so it may be written from a signal handler
static_assert(std::atomic<int>::is_always_lock_free);
std::mutex g_guard_mutex;
int g_guard_depth = 0;

extern "C" void on_interrupt(int sig) {
  nytr::note_interrupt_signal();  // an output begun before the signal is not completed
  int expected = 0;
  if (!g_signal.compare_exchange_strong(expected, sig)) {
    // Second signal: the user means it. Remove the temporaries and die the default way (all three
    // calls are async-signal-safe).
    nytr::remove_temporaries_now();
    ::signal(sig, SIG_DFL);
    ::raise(sig);
  }
}

}  // namespace

bool interrupt_requested() { return g_signal.load(std::memory_order_relaxed) != 0; }
int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }

InterruptGuard::InterruptGuard() {
  std::lock_guard lock(g_guard_mutex);
  if (g_guard_depth++ == 0) g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &previous_int_);
  sigaction(SIGTERM, &sa, &previous_term_);
}

InterruptGuard::~InterruptGuard() {
  std::lock_guard lock(g_guard_mutex);
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
  if (--g_guard_depth == 0) g_signal.store(0);
}

}  // namespace polatsk
