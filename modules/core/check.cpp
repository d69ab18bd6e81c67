#include "core/check.h"

#include <cstdio>
#include <cstdlib>

namespace nytr {

CheckContext& check_context() {
  thread_local CheckContext ctx;
  return ctx;
}

void check_failed(const char* expr, const char* file, int line, const char* message) {
  const CheckContext& c = check_context();
  std::fprintf(stderr, "nytr: internal check failed: %s at %s:%d%s%s\n", expr, file, line, message ? ": " : "",
               message ? message : "");
  if (c.pixel_x >= 0)
    std::fprintf(stderr, "  while rendering pixel (%d, %d), sample %d, bounce %d\n", c.pixel_x, c.pixel_y, c.sample,
                 c.bounce);
  std::fflush(stderr);
  std::abort();
}

}  // namespace nytr
