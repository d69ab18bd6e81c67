#include "core/big_buffer.h"

#include <sys/mman.h>

#include <cstdlib>

namespace nytr {

namespace {
constexpr size_t kHugePage = size_t(2) << 20;
}

void* big_buffer_allocate(size_t bytes) {
  if (bytes < kBigBufferMin) {
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
  }
  const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
  return p;
}

// Both kinds of block come from the C allocator, so one free() releases either.
void big_buffer_free(void* p) noexcept { std::free(p); }

}  // namespace nytr
