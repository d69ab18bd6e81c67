// core/check.h — programming-error checks, always on (NYTR_CHECK) or debug only (NYTR_DCHECK).
//
// A failed check prints the expression, the source location and the render context of the calling
// thread (pixel, sample, bounce: set by the integrator) and aborts. User errors never use these.
#pragma once

#include <cstdint>

namespace nytr {

// Per-thread context printed when a check fires; the integrator keeps it current.
struct CheckContext {
  int32_t pixel_x = -1, pixel_y = -1;
  int32_t sample = -1, bounce = -1;
};
CheckContext& check_context();

[[noreturn]] void check_failed(const char* expr, const char* file, int line, const char* message);

}  // namespace nytr

#define NYTR_CHECK(cond)                                                   \
  do {                                                                     \
    if (!(cond)) ::nytr::check_failed(#cond, __FILE__, __LINE__, nullptr); \
  } while (0)
#define NYTR_CHECK_MSG(cond, msg)                                      \
  do {                                                                 \
    if (!(cond)) ::nytr::check_failed(#cond, __FILE__, __LINE__, msg); \
  } while (0)
#ifdef NDEBUG
#define NYTR_DCHECK(cond) \
  do {                    \
  } while (0)
#else
#define NYTR_DCHECK(cond) NYTR_CHECK(cond)
#endif
