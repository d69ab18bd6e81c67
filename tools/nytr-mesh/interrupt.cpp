#include "interrupt.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

#include "core/error.h"

namespace nytr::mesh {
namespace {

constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;
char paths[kSlots][kPathMax];
std::atomic<int> state[kSlots];  // 0 free, 1 being written, 2 listed

extern "C" void on_signal(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (state[i].load() == 2) ::unlink(paths[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void remove_temporaries_on_signal() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&sa.sa_mask, sig);  // one handler run at a time
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

TemporaryGuard::TemporaryGuard(const std::string& path) : slot_(-1) {
  if (path.size() >= kPathMax) throw RuntimeError("temporary path too long: " + path);
  for (int i = 0; i < kSlots && slot_ < 0; ++i) {
    int expected = 0;
    if (state[i].compare_exchange_strong(expected, 1)) slot_ = i;
  }
  if (slot_ < 0) throw RuntimeError("too many temporary files at once");
  std::memcpy(paths[slot_], path.c_str(), path.size() + 1);
  state[slot_].store(2);
}

TemporaryGuard::~TemporaryGuard() { state[slot_].store(0); }

}  // namespace nytr::mesh
