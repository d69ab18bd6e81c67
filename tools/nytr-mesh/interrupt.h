// Temporaries removed when nytr-mesh is interrupted (SIGINT, SIGTERM, SIGHUP): AtomicOutput removes
// its temporary when the stack unwinds, but a signal ends the process without unwinding. A
// TemporaryGuard lists a temporary's path while it lives; the handler installed by
// remove_temporaries_on_signal() unlinks every listed path (unlink is async-signal-safe) and then
// ends the process by the same signal, so the caller sees the usual status (130 for Ctrl-C).
#pragma once

#include <string>

namespace nytr::mesh {

void remove_temporaries_on_signal();

class TemporaryGuard {
 public:
  explicit TemporaryGuard(const std::string& path);  // throws RuntimeError when too many are listed
  ~TemporaryGuard();
  TemporaryGuard(const TemporaryGuard&) = delete;
  TemporaryGuard& operator=(const TemporaryGuard&) = delete;

 private:
  int slot_;
};

}  // namespace nytr::mesh
